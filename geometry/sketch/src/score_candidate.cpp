// Scoring a candidate against the drawing (see beautify_steps.hpp).
#include "beautify_steps.hpp"

namespace tapeline::geometry::beautify_steps {

namespace {

// One exact piece of a line, arc, circle or composite candidate, read back from its parameters, so that
// scoring measures distances to the exact geometry (cheaply) instead of to its sampled polyline.
struct Element {
  bool arc = false;
  glm::dvec2 a{0.0}, b{0.0};    // end points (line: from a to b; arc: start and end)
  glm::dvec2 c{0.0};            // arc centre
  double r = 0.0;               // arc radius
  glm::dvec2 d0{0.0}, d1{0.0};  // arc: unit directions from the centre to its start and end
  double sign = 1.0;            // arc: +1 counter-clockwise
  bool full = false;            // arc: the whole circle
  bool big = false;             // arc: sweeps more than half a turn
};

void add_elements(const Candidate& c, std::vector<Element>& out, bool& exact) {
  const double to_rad = kPi / 180.0;
  switch (c.kind) {
    case CandidateKind::line:
      out.push_back({.a = {c.param("x0_mm"), c.param("y0_mm")}, .b = {c.param("x1_mm"), c.param("y1_mm")}});
      break;
    case CandidateKind::circle:
    case CandidateKind::arc: {
      Element e{.arc = true, .c = {c.param("cx_mm"), c.param("cy_mm")}, .r = c.param("radius_mm")};
      if (c.kind == CandidateKind::circle) {
        e.full = true;
      } else {
        const double s0 = c.param("start_deg") * to_rad, sw = c.param("sweep_deg") * to_rad;
        e.d0 = {std::cos(s0), std::sin(s0)};
        e.d1 = {std::cos(s0 + sw), std::sin(s0 + sw)};
        e.a = e.c + e.r * e.d0;
        e.b = e.c + e.r * e.d1;
        e.sign = sw >= 0 ? 1.0 : -1.0;
        e.big = std::abs(sw) > kPi;
        e.full = std::abs(sw) >= 2.0 * kPi;
      }
      out.push_back(e);
      break;
    }
    case CandidateKind::composite:
      for (const auto& s : c.segments) add_elements(s, out, exact);
      break;
    default: exact = false;
  }
}

double element_distance(const Element& e, glm::dvec2 p) {
  if (!e.arc) return point_segment_distance(p, e.a, e.b);
  const glm::dvec2 v = p - e.c;
  bool inside = e.full;
  if (!inside) {
    // Within the swept wedge: between d0 and d1 turning with `sign` (or outside the complementary wedge).
    const bool in_small = e.sign * cross(e.d0, v) >= 0.0 && e.sign * cross(v, e.d1) >= 0.0;
    const bool in_rest = e.sign * cross(e.d1, v) > 0.0 && e.sign * cross(v, e.d0) > 0.0;
    inside = e.big ? !in_rest : in_small;
  }
  if (inside) return std::abs(glm::length(v) - e.r);
  return std::min(glm::length(p - e.a), glm::length(p - e.b));
}

// Two composites of the same pieces whose every piece starts and ends within `tolerance` (mm) of the

}  // namespace

bool same_shape(const Candidate& a, const Candidate& b, double tolerance) {
  if (a.kind != CandidateKind::composite || b.kind != CandidateKind::composite) return false;
  if (a.closed != b.closed || a.segments.size() != b.segments.size()) return false;
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    const auto& p = a.segments[i].points;
    const auto& q = b.segments[i].points;
    if (a.segments[i].kind != b.segments[i].kind || p.empty() || q.empty()) return false;
    if (glm::length(p.front() - q.front()) > tolerance || glm::length(p.back() - q.back()) > tolerance) return false;
  }
  return true;
}

// Fills quality and score. `complexity` is the simplicity penalty of the candidate's kind.
void score(Candidate& c, double complexity, const Context& cx) {
  const auto& poly = c.points;
  std::vector<Element> elements;
  bool exact = true;
  add_elements(c, elements, exact);
  const SegmentGrid grid = exact ? SegmentGrid() : SegmentGrid(poly, cx.size / 24.0);
  double sum2 = 0.0, maxd = 0.0;
  std::size_t on = 0;
  // Beyond a quarter of the size a candidate is hopeless anyway: its distances are capped there.
  const double cap = kScoreDistanceCap * cx.size;
  for (const auto& p : cx.scoring) {
    double d = cap;
    if (exact) {
      for (const auto& e : elements) d = std::min(d, element_distance(e, p));
    } else {
      d = grid.nearest(p, cap);
    }
    sum2 += d * d;
    maxd = std::max(maxd, d);
    if (d <= cx.fit.coverage_tolerance_mm) ++on;
  }
  c.quality = {.rms_mm = std::sqrt(sum2 / double(cx.scoring.size())),
               .max_mm = maxd,
               .coverage = double(on) / double(cx.scoring.size())};
  // Fraction of the candidate's length that is far from anything drawn.
  // (Long candidate polylines are probed on at most kUncoveredProbes of their segments.)
  double total = 0.0, far = 0.0;
  const std::size_t stride = std::max<std::size_t>(1, poly.size() / kUncoveredProbes);
  for (std::size_t i = 0; i + 1 < poly.size(); i += stride) {
    const std::size_t j = std::min(i + stride, poly.size() - 1);
    double l = 0.0;
    for (std::size_t k = i; k < j; ++k) l += glm::length(poly[k + 1] - poly[k]);
    total += l;
    if (!cx.scoring_grid.within(0.5 * (poly[i] + poly[i + 1]), cx.uncovered_tolerance_mm)) far += l;
  }
  const double uncovered = total > 0.0 ? far / total : 0.0;
  c.score = cx.o.error_weight * c.quality.rms_mm / cx.size + complexity + cx.o.uncovered_weight * uncovered +
            cx.o.max_deviation_weight * std::max(0.0, c.quality.max_mm / cx.size - cx.o.corner_max_deviation_fraction);
}

}  // namespace tapeline::geometry::beautify_steps
