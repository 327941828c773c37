// Template beautification: preparation, corner segmentation (dynamic programming over line/arc pieces),
// exact primitives and composites with corner/tangent joins, ranked candidates.
#include "tapeline/geometry/sketch/beautify.hpp"

#include "tapeline/geometry/core/format.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>

#include "beautify_steps.hpp"

namespace tapeline::geometry {

using detail::fmt;
using namespace beautify_steps;  // NOLINT(google-build-using-namespace): the steps' own vocabulary

namespace {

// Index (into p) of the point closest to q among p[lo, hi).
std::pair<std::size_t, double> closest_in(std::span<const glm::dvec2> p, glm::dvec2 q, std::size_t lo, std::size_t hi) {
  std::size_t best = lo;
  double d = kInf;
  for (std::size_t i = lo; i < hi; ++i) {
    const double di = glm::length(p[i] - q);
    if (di < d) {
      d = di;
      best = i;
    }
  }
  return {best, d};
}

}  // namespace

std::string_view to_string(CandidateKind kind) {
  switch (kind) {
    case CandidateKind::line: return "line";
    case CandidateKind::circle: return "circle";
    case CandidateKind::arc: return "arc";
    case CandidateKind::ellipse: return "ellipse";
    case CandidateKind::elliptic_arc: return "elliptic_arc";
    case CandidateKind::composite: return "composite";
    case CandidateKind::freeform: return "freeform";
    case CandidateKind::offset: return "offset";
    case CandidateKind::overlap: return "overlap";
    case CandidateKind::connection: return "connection";
  }
  return "?";
}

std::string CurveRef::name() const {
  switch (kind) {
    case Kind::feature: return "feature " + std::to_string(id);
    case Kind::stroke: return "stroke " + std::to_string(id);
    case Kind::none: break;
  }
  return "";
}

double Candidate::param(std::string_view name) const {
  for (const auto& p : params)
    if (p.name == name) return p.value;
  return std::numeric_limits<double>::quiet_NaN();
}

const Candidate& cycle_next(CandidateList& list) {
  assert(!list.candidates.empty());
  list.current = (list.current + 1) % list.candidates.size();
  return list.candidates[list.current];
}

const Candidate& cycle_prev(CandidateList& list) {
  assert(!list.candidates.empty());
  list.current = (list.current + list.candidates.size() - 1) % list.candidates.size();
  return list.candidates[list.current];
}

namespace {

// Closed? The end comes back near the start (allowing a small overshoot either way); then the prepared
// points [first, last] are the outline without its overshoot.
struct Closure {
  bool closed = false;
  std::size_t first = 0, last = 0;
};

Closure detect_closure(const Resampled& fine, const Context& cx) {
  const auto& o = cx.o;
  const auto& P = fine.points;
  const std::size_t n = P.size();
  const std::size_t tail = std::max<std::size_t>(1, n * 35 / 100);
  const double gap = glm::length(P.back() - P.front());
  const auto [end_hit, end_d] = closest_in(P, P.back(), 0, tail);           // end near an early point
  const auto [start_hit, start_d] = closest_in(P, P.front(), n - tail, n);  // start near a late point
  const double close_tol = o.closed_gap_fraction * cx.size;
  // A closed outline is at least ~2 diagonals long (a circle: 2.2); a hooked line is not.
  const bool closed =
      n >= 8 && fine.length_mm > kClosedMinLengthRatio * cx.size && std::min({gap, end_d, start_d}) <= close_tol;
  std::size_t first = 0, last = n - 1;
  if (closed && start_d < gap && start_d <= end_d) last = start_hit;
  if (closed && end_d < gap && end_d < start_d) first = end_hit;
  return {closed, first, last};
}

// Coarse copy of a work sequence (indices into the prepared points): every stride-th prepared sample (they
// are evenly spaced), with its index in the work sequence.
struct Coarse {
  std::vector<glm::dvec2> points;
  std::vector<std::size_t> work_index;
};

Coarse coarse_of(const std::vector<glm::dvec2>& P, const std::vector<std::size_t>& idx, std::size_t stride) {
  Coarse c;
  for (std::size_t i = 0; i < idx.size(); i += stride) c.work_index.push_back(i);
  if (c.work_index.back() + stride / 2 >= idx.size() - 1 && c.work_index.size() > 1) c.work_index.pop_back();
  c.work_index.push_back(idx.size() - 1);
  for (auto i : c.work_index) c.points.push_back(P[idx[i]]);
  return c;
}

// A closed outline's hooks where the pen came down or lifted: as for open strokes (segment_stroke), a short
// end piece of its corner split turning sharply; they are left out of everything that follows. Returns
// whether any were trimmed from widx.
bool trim_closed_hooks(const std::vector<glm::dvec2>& P, std::size_t stride, glm::dvec2 centre, const Context& cx,
                       std::vector<std::size_t>& widx) {
  const auto& o = cx.o;
  bool closed_hooks = false;
  for (int pass = 0; pass < 3 && o.closed_hooks && widx.size() >= 16; ++pass) {
    bool trimmed = false;
    const auto c = coarse_of(P, widx, stride);
    std::vector<glm::dvec2> q(c.points.size());
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = (c.points[i] - centre) / cx.size;
    const auto split = segment_all(q, o.max_segments, o);
    // (Off a straight side: a short turn between arcs is the drawing's own shape.)
    if (const std::size_t k = best_split(split, q.size(), o); k >= 3) {
      const auto [b0, b1] = hook_ends(c.points, *split[k], o, true);
      const std::size_t f0 = c.work_index[b0], f1 = c.work_index[b1];
      if ((f0 > 0 || f1 < widx.size() - 1) && f1 >= f0 + 16) {
        widx = std::vector<std::size_t>(widx.begin() + std::ptrdiff_t(f0), widx.begin() + std::ptrdiff_t(f1) + 1);
        closed_hooks = trimmed = true;
      }
    }
    if (!trimmed) break;  // (a hook out and back is two pieces: the next pass takes the second)
  }
  return closed_hooks;
}

// A closed work sequence rotated to start at its sharpest turn and closed by repeating its first point.
void rotate_to_sharpest(const std::vector<glm::dvec2>& P, std::size_t stride, std::vector<std::size_t>& widx) {
  const auto c = coarse_of(P, widx, stride);
  const std::size_t m = c.points.size();
  std::size_t best = 0;
  double best_turn = -1.0;
  for (std::size_t i = 0; i + 1 < m; ++i) {  // the last coarse point is (nearly) the first
    const std::size_t mm = m - 1;
    const glm::dvec2 a = c.points[(i + mm - 2) % mm], q = c.points[i], d = c.points[(i + 2) % mm];
    const double turn = std::acos(std::clamp(glm::dot(unit(q - a), unit(d - q)), -1.0, 1.0));
    if (turn > best_turn) {
      best_turn = turn;
      best = i;
    }
  }
  const std::size_t rot = c.work_index[best];
  std::vector<std::size_t> r(widx.begin() + std::ptrdiff_t(rot), widx.end());
  r.insert(r.end(), widx.begin(), widx.begin() + std::ptrdiff_t(rot));
  r.push_back(r.front());
  widx = std::move(r);
}

// Corner segmentation on a coarse copy (normalised by size), hooks at open ends dropped from widx.
struct SegmentedStroke {
  std::vector<std::optional<Segmentation>> segs;  // per piece count
  Coarse coarse;
  std::size_t best_k = 1;
  std::vector<glm::dvec2> norm;  // the coarse points, normalised
};

SegmentedStroke segment_stroke(const std::vector<glm::dvec2>& P, std::size_t stride, glm::dvec2 centre, bool closed,
                               const Context& cx, std::vector<std::size_t>& widx) {
  const auto& o = cx.o;
  SegmentedStroke s;
  for (int pass = 0; pass < 3; ++pass) {
    s.coarse = coarse_of(P, widx, stride);
    s.norm.assign(s.coarse.points.size(), glm::dvec2(0.0));
    for (std::size_t i = 0; i < s.norm.size(); ++i) s.norm[i] = (s.coarse.points[i] - centre) / cx.size;
    s.segs = s.norm.size() >= 3 ? segment_all(s.norm, o.max_segments, o) : std::vector<std::optional<Segmentation>>{};
    s.best_k = std::max<std::size_t>(1, best_split(s.segs, s.norm.size(), o));
    if (closed || s.best_k < 2 || pass == 2) break;
    // Hooks: a short end piece turning sharply.
    const auto [b0, b1] = hook_ends(s.coarse.points, *s.segs[s.best_k], o, false);
    const std::size_t f0 = s.coarse.work_index[b0], f1 = s.coarse.work_index[b1];
    if (f0 == 0 && f1 == widx.size() - 1) break;
    if (f1 < f0 + 8) break;
    widx = std::vector<std::size_t>(widx.begin() + std::ptrdiff_t(f0), widx.begin() + std::ptrdiff_t(f1) + 1);
  }
  return s;
}

// The prepared points smoothed once, pinned at the chosen corners, evaluated on demand; [keep_lo, keep_hi]
// is what candidates are fitted to and measured against.
class SmoothedStroke {
 public:
  SmoothedStroke(const std::vector<glm::dvec2>& P, double h, std::span<const std::size_t> pins,
                 const SmoothOptions& smooth, std::size_t keep_lo, std::size_t keep_hi)
      : m_smoother(P, h, pins, smooth),
        m_cache(P.size()),
        m_done(P.size(), 0),
        m_keep_lo(keep_lo),
        m_keep_hi(keep_hi),
        m_kept(keep_hi - keep_lo + 1) {}

  glm::dvec2 operator()(std::size_t i) {
    if (!m_done[i]) {
      m_cache[i] = m_smoother(i);
      m_done[i] = 1;
    }
    return m_cache[i];
  }
  // `count` evenly spaced smoothed samples of the kept range (all of them when fewer).
  std::vector<glm::dvec2> subsample(std::size_t count) {
    std::vector<glm::dvec2> out;
    if (m_kept <= count) {
      for (std::size_t i = m_keep_lo; i <= m_keep_hi; ++i) out.push_back((*this)(i));
    } else {
      for (std::size_t i = 0; i < count; ++i) out.push_back((*this)(m_keep_lo + i * (m_kept - 1) / (count - 1)));
    }
    return out;
  }
  [[nodiscard]] std::size_t keep_lo() const { return m_keep_lo; }
  [[nodiscard]] std::size_t kept() const { return m_kept; }

 private:
  SavitzkyGolaySmoother m_smoother;
  std::vector<glm::dvec2> m_cache;
  std::vector<char> m_done;
  std::size_t m_keep_lo, m_keep_hi, m_kept;
};

// "Shallow" by sweep (or, for any arc, elliptic or not, by its own total turning): the penalty a line
// drawn with a sag earns its arc reading.
double shallow_penalty(double sweep_rad, const BeautifyOptions& o) {
  const double sweep = std::abs(deg(sweep_rad));
  if (sweep >= o.shallow_arc_deg) return 0.0;
  if (sweep <= o.shallow_arc_full_deg) return o.shallow_arc_penalty;
  return o.shallow_arc_penalty * (o.shallow_arc_deg - sweep) / (o.shallow_arc_deg - o.shallow_arc_full_deg);
}

// The line, circle / arc and ellipse / elliptic arc readings (each with its alternative where it has one).
void add_primitives(const std::vector<glm::dvec2>& fit_pts, SmoothedStroke& smoothed, bool closed, const Context& cx,
                    CandidateList& list) {
  const auto& o = cx.o;
  const std::size_t ns = o.curve_samples;
  auto shallow = [&](double sweep_rad) { return shallow_penalty(sweep_rad, o); };
  if (auto l = fit_line(fit_pts, cx.fit)) {
    // The segment covers the whole drawing (a line gone over twice, out and back, is still the line),
    // in the direction it was drawn.
    const glm::dvec2 dir = l->direction;
    double lo_t = kInf, hi_t = -kInf;
    for (const auto& p : fit_pts) {
      const double t = glm::dot(p - l->start, dir);
      lo_t = std::min(lo_t, t);
      hi_t = std::max(hi_t, t);
    }
    Candidate c = line_candidate(l->start + lo_t * dir, l->start + hi_t * dir, ns);
    score(c, o.segment_penalty, cx);
    list.candidates.push_back(std::move(c));
  }
  if (auto c = fit_circle(fit_pts, cx.fit); c && c->radius_mm < o.arc_max_radius_fraction * cx.size) {
    const bool full = c->closed || closed;
    const ExactArc a{.center = c->center, .radius = c->radius_mm, .start = c->start_rad, .sweep = c->sweep_rad};
    Candidate best = arc_candidate(a, full, ns);
    score(best, o.segment_penalty + o.circle_penalty + (full ? 0.0 : shallow(c->sweep_rad)), cx);
    list.candidates.push_back(std::move(best));
    // The other reading: the arc as drawn, or the whole circle of a generous arc.
    if (full ? std::abs(c->sweep_rad) < 2.0 * kPi : std::abs(c->sweep_rad) >= kPi) {
      Candidate other = arc_candidate(a, !full, ns);
      score(other, o.segment_penalty + o.circle_penalty + o.alternative_penalty + (full ? shallow(c->sweep_rad) : 0.0),
            cx);
      list.candidates.push_back(std::move(other));
    }
  }
  FitOptions ellipse_fit = cx.fit;
  ellipse_fit.max_iterations = o.ellipse_iterations;
  if (auto e = fit_ellipse(smoothed.subsample(o.ellipse_fit_points), ellipse_fit);
      e && e->semi_major_mm < o.arc_max_radius_fraction * cx.size) {
    const bool full = e->closed || closed;
    const double flat = e->semi_minor_mm < o.flat_ellipse_ratio * e->semi_major_mm ? o.flat_ellipse_penalty : 0.0;
    Candidate best = ellipse_candidate(*e, full, ns);
    // A shallow elliptic arc is, like a shallow circular arc, a line drawn with a sag.
    score(best,
          o.segment_penalty + o.circle_penalty + o.ellipse_penalty + flat +
              (full ? 0.0 : shallow(turning(best.points, false))),
          cx);
    list.candidates.push_back(std::move(best));
    if (full ? std::abs(e->sweep_param) < 2.0 * kPi : std::abs(e->sweep_param) >= kPi) {
      Candidate other = ellipse_candidate(*e, !full, ns);
      score(other,
            o.segment_penalty + o.circle_penalty + o.ellipse_penalty + o.alternative_penalty + flat +
                (full ? shallow(turning(other.points, false)) : 0.0),
            cx);
      list.candidates.push_back(std::move(other));
    }
  }
}

// Builds, scores and adds the composite of one segmentation (breaks index the coarse sequence), once per
// split; the same shape found twice keeps the better score.
class CompositeAdder {
 public:
  CompositeAdder(const PiecePoints& piece_points, const Coarse& coarse, bool closed, const Context& cx,
                 CandidateList& list)
      : m_piece_points(piece_points), m_coarse(coarse), m_closed(closed), m_cx(cx), m_list(list) {}

  void add(const std::vector<std::size_t>& coarse_breaks, const std::vector<bool>& arcs, double extra = 0.0) {
    const auto& o = m_cx.o;
    std::vector<std::size_t> breaks;
    for (auto b : coarse_breaks) breaks.push_back(m_coarse.work_index[b]);
    if (std::adjacent_find(breaks.begin(), breaks.end(), [](auto a, auto b) { return b <= a + 2; }) != breaks.end())
      return;
    // The same split read the same way twice is one candidate.
    for (const auto& [b, a] : m_built)
      if (b == coarse_breaks && a == arcs) return;
    m_built.emplace_back(coarse_breaks, arcs);
    auto c = build_composite(m_piece_points, breaks, arcs, m_closed, m_cx);
    if (!c) return;
    const double k = double(arcs.size());
    const double fillets = c->param("fillet_count");
    double shallow_arcs = 0.0;
    for (const auto& seg : c->segments)
      if (seg.kind == CandidateKind::arc) shallow_arcs += shallow_penalty(seg.param("sweep_deg") * kPi / 180.0, o);
    score(*c,
          o.segment_penalty * (k - fillets) + o.arc_segment_penalty * (c->param("arc_count") - fillets) +
              o.fillet_penalty * fillets + o.weak_corner_penalty * c->param("weak_corners") +
              o.composite_shallow_weight * shallow_arcs + extra,
          m_cx);
    // The same composite twice (corners found again a sample or two away) is one candidate: the better.
    for (auto& other : m_list.candidates)
      if (same_shape(other, *c, o.duplicate_tolerance_fraction * m_cx.size)) {
        if (c->score < other.score) other = std::move(*c);
        return;
      }
    m_list.candidates.push_back(std::move(*c));
  }

 private:
  const PiecePoints& m_piece_points;
  const Coarse& m_coarse;
  bool m_closed;
  const Context& m_cx;
  CandidateList& m_list;
  std::vector<std::pair<std::vector<std::size_t>, std::vector<bool>>> m_built;
};

// Polygon readings: the best split into lines only (hand-drawn sides bulge, so its corners may sit elsewhere
// than the line-and-arc split's), and that polygon with its weak corners straightened (a bend in a
// hand-drawn side is a slip, not a corner).
void add_polygons(const SegmentedStroke& s, bool closed, const Context& cx, CompositeAdder& add) {
  const auto& o = cx.o;
  const auto& norm = s.norm;
  const std::size_t best_k = s.best_k;
  auto add_composite = [&](const std::vector<std::size_t>& b, const std::vector<bool>& a, double extra) {
    add.add(b, a, extra);
  };
  if (norm.size() >= 3 && (o.polygon || o.simplified_polygon)) {
    const auto lines = segment_all(norm, o.max_segments, o, false);
    const std::size_t best_kl = best_split(lines, norm.size(), o, 2);
    // The best lines-only split itself: for closed strokes, and for open ones where it has no more pieces
    // than the line-and-arc split (more straight pieces than that is a curve drawn in lines).
    if (o.polygon && best_kl >= 2 && lines[best_kl] && (closed || best_kl <= best_k))
      add_composite(lines[best_kl]->breaks, std::vector<bool>(best_kl, false), o.polygon_penalty);
    if (o.simplified_polygon && best_kl >= 3 && lines[best_kl]) {
      std::vector<std::size_t> b = lines[best_kl]->breaks;
      bool merged = false;
      // Corners turning less than weak_corner_deg straightened, weakest first.
      for (bool again = true; again && b.size() >= 4;) {
        again = false;
        std::size_t pick = 0;
        double weakest = o.weak_corner_deg;
        for (std::size_t i = 1; i + 1 < b.size(); ++i) {
          const double turn = turn_deg(norm[b[i]] - norm[b[i - 1]], norm[b[i + 1]] - norm[b[i]]);
          if (turn < weakest) {
            weakest = turn;
            pick = i;
          }
        }
        if (pick) {
          b.erase(b.begin() + std::ptrdiff_t(pick));
          merged = again = true;
        }
      }
      if (merged && b.size() >= 3)
        add_composite(b, std::vector<bool>(b.size() - 1, false), o.simplified_polygon_penalty);
    }
  }
}

// The rounded reading of the best lines-only composite.
void add_rounded(const Context& cx, CandidateList& list) {
  const auto& o = cx.o;
  const Candidate* best_lines = nullptr;
  for (const auto& c : list.candidates)
    if (c.kind == CandidateKind::composite && c.param("arc_count") == 0.0 &&
        (!best_lines || c.score < best_lines->score))
      best_lines = &c;
  if (best_lines)
    if (auto f = filleted(*best_lines, cx)) {
      const double k = f->param("line_count"), fillets = f->param("fillet_count");
      score(*f,
            o.segment_penalty * k + o.fillet_penalty * fillets +
                o.weak_corner_penalty * best_lines->param("weak_corners"),
            cx);
      list.candidates.push_back(std::move(*f));
    }
}

// The free-form fallback, always offered (loop: the stroke closes or turns round once).
void add_freeform(const std::vector<glm::dvec2>& P, SmoothedStroke& smoothed, bool loop, const Context& cx,
                  CandidateList& list) {
  const auto& o = cx.o;
  const std::size_t ns = o.curve_samples;
  const std::size_t kept = smoothed.kept(), keep_lo = smoothed.keep_lo();
  const auto spline_pts = smoothed.subsample(o.freeform_fit_points);
  // Hand jitter the smoothing removed: the spline need not follow it.
  double jitter2 = 0.0;
  const std::size_t probes = std::min<std::size_t>(kept, o.scoring_points);
  for (std::size_t i = 0; i < probes; ++i) {
    const std::size_t at = keep_lo + (probes > 1 ? i * (kept - 1) / (probes - 1) : 0);
    const glm::dvec2 d = P[at] - smoothed(at);
    jitter2 += glm::dot(d, d);
  }
  const double jitter = std::sqrt(jitter2 / double(probes));
  const double tolerance = std::max({o.freeform_tolerance_fraction * cx.size, o.freeform_jitter_factor * jitter, 1e-6});
  auto bs = fit_bspline(spline_pts, {.tolerance_mm = tolerance});
  Candidate c;
  c.kind = CandidateKind::freeform;
  c.closed = false;
  c.label = fmt("free-form B-spline, %zu control points", bs.spline.control.size());
  c.params = {{"degree", double(bs.spline.degree)},
              {"control_points", double(bs.spline.control.size())},
              {"max_deviation_mm", bs.max_deviation_mm}};
  c.points = bs.spline.sample(std::max<std::size_t>(ns, 4 * bs.spline.control.size()));
  c.spline = std::move(bs.spline);
  score(c,
        o.freeform_penalty + o.freeform_control_penalty * double(c.spline->control.size()) +
            (loop ? o.closed_freeform_penalty : 0.0),
        cx);
  list.candidates.push_back(std::move(c));
}

// Best first; the simpler relative of a best conic comes next: ellipse -> circle, elliptic arc -> arc.
void rank(const BeautifyOptions& o, CandidateList& list) {
  std::stable_sort(list.candidates.begin(), list.candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
  if (list.candidates.size() > 2) {
    const auto best = list.candidates.front().kind;
    const auto relative = best == CandidateKind::ellipse        ? CandidateKind::circle
                          : best == CandidateKind::elliptic_arc ? CandidateKind::arc
                                                                : best;
    if (relative != best) {
      auto it = std::find_if(list.candidates.begin() + 1, list.candidates.end(),
                             [&](const Candidate& c) { return c.kind == relative; });
      if (it != list.candidates.end() && it->score <= list.candidates.front().score + o.relative_window)
        std::rotate(list.candidates.begin() + 1, it, it + 1);
    }
  }
}

// Composites: the chosen segment count and its neighbours, the polygon readings, the rounded reading.
void add_composites(const SegmentedStroke& s, const PiecePoints& piece_points, bool closed, const Context& cx,
                    CandidateList& list) {
  const auto& o = cx.o;
  const auto& segs = s.segs;
  const std::size_t best_k = s.best_k;
  // Composites: the chosen segment count and its neighbours.
  // ... and the fewest pieces that follow the drawing within corner_max_deviation (a deliberate fillet).
  std::size_t dev_k = 0;
  for (std::size_t k = 2; k < segs.size() && dev_k == 0; ++k)
    if (segs[k] && segs[k]->max_deviation <= o.corner_max_deviation_fraction) dev_k = k;
  std::vector<std::size_t> ks{best_k, best_k + 1, best_k - 1};
  if (std::find(ks.begin(), ks.end(), dev_k) == ks.end()) ks.push_back(dev_k);
  CompositeAdder add(piece_points, s.coarse, closed, cx, list);
  for (std::size_t k : ks) {
    if (k < 2 || k >= segs.size() || !segs[k]) continue;
    // The segmentation as found, and for the chosen count (when it has arcs) its all-lines reading: the
    // same corners, straight sides — a hand-drawn side bulges.
    add.add(segs[k]->breaks, segs[k]->arc);
    const bool has_arcs =
        k == best_k && std::find(segs[k]->arc.begin(), segs[k]->arc.end(), true) != segs[k]->arc.end();
    if (has_arcs) add.add(segs[k]->breaks, std::vector<bool>(segs[k]->arc.size(), false));
  }
  add_polygons(s, closed, cx, add);
  add_rounded(cx, list);
}

}  // namespace

tl::expected<CandidateList, std::string> beautify(const Stroke& stroke, const BeautifyOptions& o,
                                                  std::span<const ExtraCandidate> extra) {
  if (auto ok = check_stroke(stroke); !ok) return tl::unexpected(ok.error());
  std::vector<glm::dvec2> raw;
  raw.reserve(stroke.samples.size());
  for (const auto& s : stroke.samples) raw.push_back(s.position);

  // Preparation: even re-sampling, size.
  ResampleOptions prep = o.resample;
  prep.max_points = std::min(prep.max_points, std::max<std::size_t>(o.prepared_max_points, 16));
  const Resampled fine = resample(raw, prep);
  glm::dvec2 lo(kInf), hi(-kInf);
  for (const auto& p : fine.points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  Context cx{.o = o, .size = std::max(glm::length(hi - lo), 1e-9), .fit = {}, .scoring = {}};
  cx.fit.coverage_tolerance_mm = o.coverage_tolerance_fraction * cx.size;
  cx.fit.closed_sweep_turns = o.closed_sweep_turns;
  cx.uncovered_tolerance_mm = o.uncovered_tolerance_fraction * cx.size;
  const double h = fine.spacing_mm;
  SmoothOptions smooth = o.smooth;
  smooth.window_mm = std::max(smooth.window_mm, o.smooth_window_fraction * cx.size);

  const Closure closure = detect_closure(fine, cx);
  const bool closed = closure.closed;
  const auto& P = fine.points;
  const std::size_t n = P.size();
  // The sequence composites are built on, as indices into P: trimmed, for closed strokes rotated to start
  // at the sharpest turn and closed by repeating its first point.
  std::vector<std::size_t> widx;
  for (std::size_t i = closure.first; i <= closure.last; ++i) widx.push_back(i);
  const double coarse_spacing =
      std::max({o.segmentation_spacing_fraction * cx.size, h,
                fine.length_mm / double(std::max<std::size_t>(o.segmentation_max_points, 8) - 1)});
  const auto stride = std::max<std::size_t>(1, std::size_t(std::llround(coarse_spacing / h)));
  const glm::dvec2 centre = 0.5 * (lo + hi);
  const bool closed_hooks = closed && trim_closed_hooks(P, stride, centre, cx, widx);
  // What the candidates are fitted to and measured against: all of the prepared stroke, or without the
  // hooks of a closed outline.
  const std::size_t keep_lo = closed_hooks ? widx.front() : 0, keep_hi = closed_hooks ? widx.back() : n - 1;
  if (closed && widx.size() >= 8) rotate_to_sharpest(P, stride, widx);
  const SegmentedStroke seg = segment_stroke(P, stride, centre, closed, cx, widx);

  // Smoothing, once, pinned at the chosen corners; then the fits.
  std::vector<std::size_t> pins;
  if (seg.best_k >= 2 && seg.segs[seg.best_k])
    for (auto b : seg.segs[seg.best_k]->breaks) pins.push_back(widx[seg.coarse.work_index[b]]);
  SmoothedStroke smoothed(P, h, pins, smooth, keep_lo, keep_hi);
  cx.scoring = smoothed.subsample(o.scoring_points);
  cx.scoring_grid = SegmentGrid(cx.scoring, cx.uncovered_tolerance_mm);
  const auto fit_pts = smoothed.subsample(o.fit_points);
  cx.stroke_grid = SegmentGrid(fit_pts, cx.size / 32.0);
  cx.fit_points = fit_pts;
  // Composite pieces take evenly spaced smoothed samples of their own span of the work sequence.
  const PiecePoints piece_points = [&](std::size_t from, std::size_t to) {
    std::vector<glm::dvec2> out;
    const std::size_t count = std::min(to - from + 1, o.piece_fit_points);
    for (std::size_t i = 0; i < count; ++i)
      out.push_back(smoothed(widx[from + (count > 1 ? i * (to - from) / (count - 1) : 0)]));
    return out;
  };

  CandidateList list;
  add_primitives(fit_pts, smoothed, closed, cx, list);
  // A loop: the stroke closes, or turns (signed, so waves cancel) round once — not several times, as
  // spirals and looped scribbles do.
  const double signed_turn = turning(fit_pts, true);
  const bool loop = closed || (std::abs(signed_turn) >= o.closed_sweep_turns * 2.0 * kPi &&
                               std::abs(signed_turn) <= o.loop_max_turns * 2.0 * kPi);
  add_composites(seg, piece_points, closed, cx, list);
  add_freeform(P, smoothed, loop, cx, list);
  for (const auto& e : extra) {
    Candidate c = e.candidate;
    if (!e.scoring_points.empty()) c.points = e.scoring_points;
    score(c, e.complexity, cx);
    if (!e.scoring_points.empty()) c.points = e.candidate.points;
    list.candidates.push_back(std::move(c));
  }
  rank(o, list);
  return list;
}

}  // namespace tapeline::geometry
