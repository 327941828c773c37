// Offset and overlap candidates (see offset_candidates.hpp). Steps per target: measure the stroke against it
// (proximity and similarity), decide overlap or offset, build the exact offset trimmed to the stroke, score.
#include "tapeline/geometry/sketch/offset_candidates.hpp"

#include "piece_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace tapeline::geometry {

namespace {

// The stroke every `spacing` mm along its length (both ends kept), with its unit direction there.
struct StrokeSamples {
  std::vector<glm::dvec2> points, directions;
  double length = 0.0;          // mm
  glm::dvec2 lo{0.0}, hi{0.0};  // bounding box, mm
};

StrokeSamples sample_stroke(std::span<const glm::dvec2> stroke, const OffsetCandidateOptions& o) {
  StrokeSamples out;
  const PlanarCurve c = polyline_curve(stroke, false);
  out.length = c.length();
  const double spacing =
      std::max(o.sample_spacing_mm, out.length / double(std::max<std::size_t>(o.max_samples, 2) - 1));
  if (c.pieces.empty()) return out;  // (refused by the caller: fewer than two distinct points)
  // Evenly by arc length (not at the stroke's own vertices: a pen's samples are dense and uneven).
  const std::size_t count = out.length > 0 ? std::size_t(std::ceil(out.length / spacing)) + 1 : 2;
  for (std::size_t i = 0; i < count; ++i) out.points.push_back(c.point(out.length * double(i) / double(count - 1)));
  out.lo = out.hi = stroke.empty() ? glm::dvec2(0.0) : stroke.front();
  for (const auto& p : stroke) {
    out.lo = glm::min(out.lo, p);
    out.hi = glm::max(out.hi, p);
  }
  const std::size_t n = out.points.size();
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec2 d = out.points[std::min(i + 1, n - 1)] - out.points[i > 0 ? i - 1 : 0];
    const double l = glm::length(d);
    out.directions.push_back(l > 0 ? d / l : glm::dvec2(1.0, 0.0));
  }
  return out;
}

// How the stroke lies against one target: the feet of its samples, their distances and sides, the directions.
struct Proximity {
  bool near = false;                      // every sample has a foot within twice T_p
  double mean = 0.0;                      // d_avg, mm
  double spread = 0.0;                    // standard deviation of the distances, mm
  double direction_cos = 0.0;             // mean cosine of the stroke's direction against the target's tangent
  int side = 0;                           // the majority side beyond T_o (+1 left)
  double signed_mean = 0.0;               // the mean of the distances signed by side (+ left), mm
  double side_share = 0.0;                // its share of those samples (1 when none is beyond T_o)
  std::vector<glm::dvec2> feet, normals;  // per sample: its foot on the target, the target's left normal there
};

Proximity measure(const StrokeSamples& s, const PlanarCurveIndex& index, const OffsetCandidateOptions& o) {
  Proximity p;
  double sum = 0.0, sum2 = 0.0, cos_sum = 0.0, signed_sum = 0.0;
  int left = 0, right = 0;
  const double n_all = double(s.points.size());
  std::size_t seed = PlanarCurveIndex::kNoPiece;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    // Consecutive samples lie a spacing apart: the foot is usually near the previous one.
    const auto foot = index.closest(s.points[i], 2.0 * o.parallel_tolerance_mm, seed);
    if (!foot) return p;
    seed = foot->piece;
    // Exact early exits: distances are >= 0 and |cos| <= 1, so these bounds already decide the outcome.
    const double rest = n_all - double(i + 1);
    if (sum + foot->distance > o.parallel_tolerance_mm * n_all) return p;  // d_avg > T_p whatever follows
    const double c = glm::dot(s.directions[i], index.tangent(*foot));
    if (std::abs(cos_sum + c) + rest < o.min_direction_cos * n_all) return p;  // never parallel enough
    sum += foot->distance;
    sum2 += foot->distance * foot->distance;
    signed_sum += foot->side > 0 ? foot->distance : -foot->distance;
    cos_sum += c;
    const glm::dvec2 t = index.tangent(*foot);
    p.feet.push_back(foot->point);
    p.normals.push_back({-t.y, t.x});
    if (foot->distance > o.overlap_tolerance_mm) (foot->side > 0 ? left : right) += 1;
  }
  const double n = double(s.points.size());
  p.near = true;
  p.mean = sum / n;
  p.signed_mean = signed_sum / n;
  p.spread = std::sqrt(std::max(0.0, sum2 / n - p.mean * p.mean));
  p.direction_cos = cos_sum / n;
  p.side = left >= right ? 1 : -1;
  p.side_share = left + right > 0 ? double(std::max(left, right)) / double(left + right) : 1.0;
  return p;
}

// How far from the stroke's box its offset reading may run: the stroke's own spread about it (three standard
// deviations) and a typed distance's change from the measured one, plus this, mm.
constexpr double kWindowMarginMm = 2.0;
// A stroke at least this share of a closed offset's length, whose ends are closer than kWholeLoopGapShare of its
// length, was drawn all round the curve: its reading is the whole closed offset (a stroke round the centre stack).
constexpr double kWholeLoopShare = 0.85;
constexpr double kWholeLoopGapShare = 0.1;

// The target's exact offset at signed distance d (0: the target), the chain nearest the anchor, oriented as
// drawn, trimmed from the anchor's foot for `length` mm. Only the target near the stroke is offset (the offset
// there follows the stroke: it lies within `reach` of the stroke's box).
tl::expected<PlanarCurve, std::string> trimmed_offset(const PlanarCurve& target, double d, const OffsetCandidate& c,
                                                      double reach) {
  const OffsetOptions window{.window_lo = c.stroke_lo - glm::dvec2(reach + std::abs(d)),
                             .window_hi = c.stroke_hi + glm::dvec2(reach + std::abs(d))};
  auto chains = d == 0.0 ? tl::expected<std::vector<PlanarCurve>, std::string>(std::vector<PlanarCurve>{target})
                         : offset_curve(target, d, window);
  if (!chains) return tl::unexpected(chains.error());
  if (chains->empty()) return tl::unexpected(std::string("nothing of the curve's offset is left at that distance"));
  std::size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < chains->size(); ++k)
    if (const double dk = (*chains)[k].closest(c.anchor).distance; dk < best_d) {
      best_d = dk;
      best = k;
    }
  PlanarCurve chain = c.against ? (*chains)[best].reversed() : (*chains)[best];
  if (chain.closed && c.length_mm >= kWholeLoopShare * chain.length() &&
      glm::length(c.stroke_end - c.anchor) <= kWholeLoopGapShare * c.length_mm)
    return chain;  // a stroke drawn all round a closed curve (and closing): its whole offset
  const double s0 = chain.closest(c.anchor).s;
  PlanarCurve out = chain.trimmed(s0, s0 + c.length_mm);
  if (out.pieces.empty()) return tl::unexpected(std::string("the trimmed offset is empty"));
  return out;
}

double reach_of(const OffsetCandidate& c, double d) {
  return 3.0 * c.spread_mm + std::abs(std::abs(d) - c.mean_distance_mm) + kWindowMarginMm;
}

double snapped(double mm, double step) { return step > 0 ? std::max(step, step * std::round(mm / step)) : mm; }

}  // namespace

OffsetTargets::OffsetTargets(std::vector<PlanarCurve> curves, double cell_mm) : m_curves(std::move(curves)) {
  m_indices.reserve(m_curves.size());
  for (const auto& c : m_curves) {
    m_indices.emplace_back(c, cell_mm);
    glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const auto& p : c.pieces) {
      const auto [a, b] = p.bounds();
      lo = glm::min(lo, a);
      hi = glm::max(hi, b);
    }
    m_boxes.emplace_back(lo, hi);
  }
}

tl::expected<std::vector<OffsetCandidate>, std::string> offset_candidates(std::span<const glm::dvec2> stroke,
                                                                          std::span<const PlanarCurve> targets,
                                                                          const OffsetCandidateOptions& o) {
  const OffsetTargets indexed(std::vector<PlanarCurve>(targets.begin(), targets.end()), 0.5 * o.parallel_tolerance_mm);
  return offset_candidates(stroke, indexed, o);
}

tl::expected<std::vector<OffsetCandidate>, std::string> offset_candidates(std::span<const glm::dvec2> stroke,
                                                                          const OffsetTargets& indexed,
                                                                          const OffsetCandidateOptions& o) {
  const auto& targets = indexed.curves();
  for (const auto& p : stroke)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return tl::unexpected(std::string("a stroke point is not finite"));
  const StrokeSamples s = sample_stroke(stroke, o);
  if (!(s.length > 0) || s.points.size() < 2)
    return tl::unexpected(std::string("the stroke needs at least two distinct points"));
  // 1. Proximity and similarity per target; the readings that qualify, best first.
  struct Reading {
    OffsetCandidate c;
    std::vector<glm::dvec2> predicted;  // where the offset runs beside each sample: foot + d * normal
  };
  std::vector<Reading> readings;
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (targets[t].pieces.empty()) continue;
    // A target whose box lies farther than the search radius from the stroke's has no foot for any sample.
    const auto [tlo, thi] = indexed.box(t);
    if (sketch_steps::box_gap2(tlo, thi, s.lo, s.hi) > sketch_steps::sq(2.0 * o.parallel_tolerance_mm)) continue;
    // Each sample's distance to the target's box is at most its foot distance: their mean bounds d_avg from below.
    double box_sum = 0.0;
    for (const auto& q : s.points) box_sum += std::sqrt(sketch_steps::box_gap2(tlo, thi, q, q));
    if (box_sum > o.parallel_tolerance_mm * double(s.points.size())) continue;
    const Proximity p = measure(s, indexed.index(t), o);
    if (!p.near || p.mean > o.parallel_tolerance_mm || std::abs(p.direction_cos) < o.min_direction_cos) continue;
    const bool overlap = p.mean < o.overlap_tolerance_mm;
    if (!overlap && p.side_share < o.side_share) continue;
    OffsetCandidate c{.target = t,
                      .overlap = overlap,
                      .side = overlap ? 0 : p.side,
                      .offset_mm = overlap ? 0.0 : snapped(p.mean, o.offset_step_mm),
                      .mean_distance_mm = p.mean,
                      .spread_mm = p.spread,
                      .direction_cos = p.direction_cos,
                      .curve = {},
                      .anchor = s.points.front(),
                      .stroke_end = s.points.back(),
                      .length_mm = s.length,
                      .stroke_lo = s.lo,
                      .stroke_hi = s.hi,
                      .against = p.direction_cos < 0,
                      .lean = p.signed_mean < 0 ? -1 : 1};
    c.score = p.spread / o.hand_spread_mm + o.direction_weight * (1.0 - std::abs(p.direction_cos)) +
              p.mean / o.parallel_tolerance_mm;
    Reading r{std::move(c), {}};
    // Where the stroke runs: beside an offset, at its distance on its side; beside an overlap, at the signed mean (a
    // stroke within T_o may lie on either side or cross the curve; no side is counted there, and the unsigned mean
    // on the default side put it on the wrong side of the feature half the time).
    const double d = r.c.side * r.c.offset_mm, beside = overlap ? p.signed_mean : p.side * p.mean;
    for (std::size_t i = 0; i < p.feet.size(); ++i) {
      r.predicted.push_back(p.feet[i] + d * p.normals[i]);
      r.c.beside.push_back(p.feet[i] + beside * p.normals[i]);
    }
    readings.push_back(std::move(r));
  }
  std::stable_sort(readings.begin(), readings.end(),
                   [](const Reading& a, const Reading& b) { return a.c.score < b.c.score; });
  // 2. The exact offsets, best first; a reading whose offset would run within duplicate_mm of one already made
  // (a parallel feature's, at its own distance) is that one's alternative reference, not a candidate of its own.
  std::vector<OffsetCandidate> out;
  out.reserve(readings.size());  // the indices below refer to the kept curves: no reallocation
  std::vector<std::unique_ptr<PlanarCurveIndex>> kept_index;  // of the readings that are no other's same curve
  std::vector<std::size_t> kept_at;                           // their places in out
  for (auto& r : readings) {
    std::size_t same = 0;
    for (; same < kept_index.size(); ++same) {
      const auto& index = *kept_index[same];
      if (std::all_of(r.predicted.begin(), r.predicted.end(),
                      [&](glm::dvec2 q) { return index.closest(q, o.duplicate_mm).has_value(); }))
        break;
    }
    const bool same_curve = same < kept_index.size();
    if (same_curve) out[kept_at[same]].same_as.push_back(r.c.target);
    // Beside an overlap (the stroke is that curve) a parallel feature's reading is that overlap, not a curve of
    // its own: named only; and a curve is offered from at most max_alternatives other references (the best).
    if (same_curve &&
        (out[kept_at[same]].overlap || r.c.overlap || out[kept_at[same]].same_as.size() > o.max_alternatives))
      continue;
    const double d = r.c.side * r.c.offset_mm;
    auto curve = trimmed_offset(targets[r.c.target], d, r.c, reach_of(r.c, d));
    if (!curve) continue;
    r.c.curve = std::move(*curve);
    if (same_curve) {
      // The same curve as a better reading's offset, measured from another curve: offered too, after it (a typed
      // distance is a distance from this curve), as that one's alternative reference.
      r.c.same_curve_as = kept_at[same];
      out.push_back(std::move(r.c));
      continue;
    }
    out.push_back(std::move(r.c));
    kept_index.push_back(std::make_unique<PlanarCurveIndex>(out.back().curve));
    kept_at.push_back(out.size() - 1);
  }
  return out;
}

tl::expected<OffsetCandidate, std::string> set_offset(const OffsetCandidate& candidate, const PlanarCurve& target,
                                                      double distance_mm) {
  if (!std::isfinite(distance_mm)) return tl::unexpected(std::string("the offset distance is not finite"));
  OffsetCandidate c = candidate;
  // An overlap has no side: a distance typed on it goes to the side its stroke leans to (a stroke drawn on a feature,
  // a little to its right, then given 5 mm: 5 mm to the right).
  const int side = candidate.side != 0 ? candidate.side : candidate.lean;
  const double signed_mm = side * distance_mm;
  auto curve = trimmed_offset(target, signed_mm, c, reach_of(c, signed_mm));
  if (!curve) return tl::unexpected(curve.error());
  c.curve = std::move(*curve);
  c.overlap = distance_mm == 0.0;
  c.side = c.overlap ? 0 : (signed_mm > 0 ? 1 : -1);
  c.offset_mm = std::abs(distance_mm);
  return c;
}

}  // namespace tapeline::geometry
