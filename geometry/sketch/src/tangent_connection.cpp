// Tangent connections and biarcs (see tangent_connection.hpp). Steps: find the joints, sample the smoothed
// stroke as (point, direction) knots, join the knots by biarcs, measure.
#include "tapeline/geometry/sketch/tangent_connection.hpp"

#include "tapeline/geometry/sketch/stroke.hpp"

#include "piece_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace tapeline::geometry {

namespace {

constexpr double kPi = std::numbers::pi;
// A turn this small (sine of the angle between chord and tangent) makes an arc a line: its radius would exceed
// the chord by 10^9.
constexpr double kStraightSine = 1e-9;
// The connection's deviation from the stroke is measured every 1 mm, at most at this many points.
constexpr std::size_t kDeviationSamples = 2000;

using sketch_steps::box_gap2;
using sketch_steps::cross2;

// The arc from p leaving along unit t that passes through q (a line where q lies on t's line).
CurvePiece arc_through(glm::dvec2 p, glm::dvec2 t, glm::dvec2 q) {
  const glm::dvec2 w = q - p, n(-t.y, t.x);
  const double chord = glm::length(w);
  const double wn = glm::dot(w, n);
  if (std::abs(wn) <= kStraightSine * chord) return CurvePiece::line(p, q);
  const double r = glm::dot(w, w) / (2.0 * wn);  // signed: + the centre lies left of t
  const glm::dvec2 c = p + r * n;
  const glm::dvec2 a = p - c, b = q - c;
  double sweep = std::atan2(cross2(a, b), glm::dot(a, b));
  if (r > 0 && sweep < 0) sweep += 2 * kPi;
  if (r < 0 && sweep > 0) sweep -= 2 * kPi;
  CurvePiece piece = CurvePiece::arc_of(c, std::abs(r), std::atan2(a.y, a.x), sweep);
  piece.a = p;  // the construction's own end points, bit for bit (chaining compares them)
  piece.b = q;
  return piece;
}

// The smoothed stroke's knots: points every `spacing` along it with unit directions.
struct Knots {
  std::vector<glm::dvec2> points, directions;
};

Knots stroke_knots(std::span<const glm::dvec2> stroke, const ConnectionOptions& o) {
  const Resampled r = resample(stroke, {.spacing_mm = 0.5, .max_points = 20'000});
  const auto smooth = savitzky_golay(r.points, r.spacing_mm, {}, {.window_mm = o.smooth_window_mm, .degree = 2});
  const PlanarCurve path = polyline_curve(smooth, false);
  const double len = path.length();
  Knots k;
  const double inner = len - 2.0 * o.end_margin_mm;
  if (inner > 0) {
    const std::size_t n = std::clamp<std::size_t>(std::size_t(std::ceil(inner / o.knot_spacing_mm)), 1, o.max_knots);
    for (std::size_t i = 0; i <= n; ++i) {
      const double s = o.end_margin_mm + inner * double(i) / double(n);
      k.points.push_back(path.point(s));
      const double h = std::min(2.0, o.end_margin_mm);
      const glm::dvec2 d = path.point(s + h) - path.point(s - h);
      k.directions.push_back(glm::length(d) > 0 ? glm::normalize(d) : path.tangent(s));
    }
  }
  // The ends of the smoothed stroke (pinned to the stroke's own ends), with its directions there.
  k.points.insert(k.points.begin(), path.point(0.0));
  k.directions.insert(k.directions.begin(), path.tangent(0.0));
  k.points.push_back(path.point(len));
  k.directions.push_back(path.tangent(len));
  return k;
}

// The joint of the stroke end `p` (the stroke runs along `dir` there): the nearest curve within the tolerance —
// of `curves` (measured directly; index i) and of `indexed` (their nearest-point indices; index curves.size() + t)
// — its tangent turned the way the stroke runs.
std::optional<Joint> find_joint(glm::dvec2 p, glm::dvec2 dir, std::span<const PlanarCurve> curves,
                                const OffsetTargets* indexed, double tolerance) {
  std::optional<Joint> best;
  auto consider = [&](std::size_t i, const PlanarCurve& curve, double s, glm::dvec2 point, double distance) {
    if (distance > tolerance || (best && distance >= best->gap_mm)) return;
    const glm::dvec2 t = curve.tangent(s);
    const bool along = glm::dot(t, dir) >= 0.0;
    best =
        Joint{.curve = i, .s = s, .point = point, .tangent = along ? t : -t, .along_curve = along, .gap_mm = distance};
  };
  for (std::size_t i = 0; i < curves.size(); ++i) {
    if (curves[i].pieces.empty()) continue;
    const auto c = curves[i].closest(p);
    consider(i, curves[i], c.s, c.point, c.distance);
  }
  if (indexed)
    for (std::size_t t = 0; t < indexed->curves().size(); ++t) {
      const auto [lo, hi] = indexed->box(t);
      if (box_gap2(lo, hi, p, p) > sketch_steps::sq(tolerance)) continue;
      if (const auto c = indexed->index(t).closest(p, tolerance))
        consider(curves.size() + t, indexed->curves()[t], c->s, c->point, c->distance);
    }
  return best;
}

void append(PlanarCurve& out, const PlanarCurve& part) {
  for (const auto& p : part.pieces) {
    CurvePiece q = p;
    if (!out.pieces.empty()) q.a = out.pieces.back().b;  // consecutive bit for bit
    out.pieces.push_back(q);
  }
}

}  // namespace

double angle_deg(glm::dvec2 a, glm::dvec2 b) {
  return std::atan2(std::abs(cross2(a, b)), glm::dot(a, b)) * 180.0 / kPi;
}

tl::expected<PlanarCurve, std::string> biarc(glm::dvec2 p0, glm::dvec2 t0, glm::dvec2 p1, glm::dvec2 t1) {
  const glm::dvec2 v = p1 - p0;
  const double vv = glm::dot(v, v);
  if (!(vv > 0)) return tl::unexpected(std::string("the biarc's end points coincide"));
  const glm::dvec2 t = t0 + t1;
  const double vt = glm::dot(v, t), denom = 2.0 * (1.0 - glm::dot(t0, t1));
  double d = 0.0;
  if (denom < 1e-12) {
    const double vt1 = glm::dot(v, t1);
    if (!(vt1 > 0)) return tl::unexpected(std::string("no biarc: the tangents point away from the other end"));
    d = vv / (4.0 * vt1);
  } else {
    d = (-vt + std::sqrt(vt * vt + denom * vv)) / denom;
  }
  if (!(d > 0) || !std::isfinite(d)) return tl::unexpected(std::string("no biarc between these tangents"));
  const glm::dvec2 m = 0.5 * ((p0 + d * t0) + (p1 - d * t1));
  PlanarCurve out;
  if (glm::length(m - p0) > 0) out.pieces.push_back(arc_through(p0, t0, m));
  if (glm::length(p1 - m) > 0) {
    // The second arc, built backwards from p1 (so that it arrives along t1 exactly), then reversed.
    const CurvePiece back = arc_through(p1, -t1, m).reversed();
    CurvePiece q = back;
    q.a = out.pieces.empty() ? p0 : out.pieces.back().b;
    q.b = p1;
    out.pieces.push_back(q);
  }
  return out;
}

PlanarCurve trim_at_joint(const PlanarCurve& curve, const Joint& joint, bool at_start) {
  const double len = curve.length();
  if (curve.closed) return curve.trimmed(joint.s, joint.s + len);
  const bool keep_before = at_start == joint.along_curve;
  return keep_before ? curve.trimmed(0.0, joint.s) : curve.trimmed(joint.s, len);
}

tl::expected<Connection, std::string> tangent_connection(std::span<const glm::dvec2> stroke,
                                                         std::span<const PlanarCurve> curves,
                                                         const ConnectionOptions& o) {
  return tangent_connection(stroke, curves, nullptr, o);
}

tl::expected<Connection, std::string> tangent_connection(std::span<const glm::dvec2> stroke,
                                                         std::span<const PlanarCurve> curves,
                                                         const OffsetTargets* indexed, const ConnectionOptions& o) {
  for (const auto& p : stroke)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return tl::unexpected(std::string("a stroke point is not finite"));
  const PlanarCurve drawn = polyline_curve(stroke, false);
  if (drawn.length() <= 2.0 * o.end_margin_mm)
    return tl::unexpected(std::string("the stroke is too short to connect curves"));
  Knots k = stroke_knots(stroke, o);
  Connection out;
  out.start = find_joint(k.points.front(), k.directions.front(), curves, indexed, o.joint_tolerance_mm);
  out.end = find_joint(k.points.back(), k.directions.back(), curves, indexed, o.joint_tolerance_mm);
  if (!out.start && !out.end) return tl::unexpected(std::string("neither end of the stroke lies near a curve"));
  if (out.start) {
    k.points.front() = out.start->point;
    k.directions.front() = out.start->tangent;
  }
  if (out.end) {
    k.points.back() = out.end->point;
    k.directions.back() = out.end->tangent;
  }
  for (std::size_t i = 0; i + 1 < k.points.size(); ++i) {
    if (glm::length(k.points[i + 1] - k.points[i]) <= 1e-9) continue;
    auto piece = biarc(k.points[i], k.directions[i], k.points[i + 1], k.directions[i + 1]);
    if (!piece) return tl::unexpected("no connection: " + piece.error());
    append(out.curve, *piece);
  }
  if (out.curve.pieces.empty()) return tl::unexpected(std::string("the connection is empty"));
  if (out.start) out.start_angle_deg = angle_deg(out.curve.tangent(0.0), out.start->tangent);
  if (out.end) out.end_angle_deg = angle_deg(out.curve.tangent(out.curve.length()), out.end->tangent);
  double sum2 = 0.0;
  const auto samples = drawn.sample(std::max(1.0, drawn.length() / double(kDeviationSamples)));
  for (const auto& p : samples) {
    const double d = out.curve.closest(p).distance;
    out.max_deviation_mm = std::max(out.max_deviation_mm, d);
    sum2 += d * d;
  }
  out.rms_deviation_mm = std::sqrt(sum2 / double(samples.size()));
  return out;
}

}  // namespace tapeline::geometry
