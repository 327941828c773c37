// Any candidate's exact geometry as a planar curve (see sketch.hpp): constrained candidates carry theirs; lines,
// arcs, circles and composites are read back from their parameters; ellipses and free-form curves are their
// sampled points (not exact: loop closing may rotate and scale them).
#include "tapeline/geometry/sketch/sketch.hpp"

#include <cmath>
#include <numbers>

namespace tapeline::geometry {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// Consecutive composite segments whose ends are farther apart than this get a short line between them, mm.
constexpr double kJoinGapMm = 1e-9;

void append_pieces(const Candidate& c, PlanarCurve& out) {
  auto push = [&](CurvePiece p) {
    if (!out.pieces.empty()) {
      const glm::dvec2 end = out.pieces.back().b;
      if (glm::length(p.a - end) > kJoinGapMm)
        out.pieces.push_back(CurvePiece::line(end, p.a));
      else
        p.a = end;
    }
    if (p.length() > 0) out.pieces.push_back(p);
  };
  switch (c.kind) {
    case CandidateKind::line:
      push(CurvePiece::line({c.param("x0_mm"), c.param("y0_mm")}, {c.param("x1_mm"), c.param("y1_mm")}));
      return;
    case CandidateKind::circle:
      push(CurvePiece::arc_of({c.param("cx_mm"), c.param("cy_mm")}, c.param("radius_mm"), 0.0, 2 * std::numbers::pi));
      return;
    case CandidateKind::arc:
      push(CurvePiece::arc_of({c.param("cx_mm"), c.param("cy_mm")}, c.param("radius_mm"), c.param("start_deg") * kDeg,
                              c.param("sweep_deg") * kDeg));
      return;
    case CandidateKind::composite:
      for (const auto& s : c.segments) append_pieces(s, out);
      return;
    default: {
      if (c.exact) {
        for (const auto& p : c.exact->pieces) push(p);
        return;
      }
      std::vector<glm::dvec2> pts = c.points;
      if (c.closed && pts.size() > 1 && pts.front() == pts.back()) pts.pop_back();
      for (const auto& p : polyline_curve(pts, c.closed).pieces) push(p);
    }
  }
}

}  // namespace

bool candidate_is_exact(const Candidate& c) {
  return c.kind != CandidateKind::freeform && c.kind != CandidateKind::ellipse && c.kind != CandidateKind::elliptic_arc;
}

PlanarCurve candidate_curve(const Candidate& c) {
  if (c.exact) return *c.exact;
  PlanarCurve out;
  append_pieces(c, out);
  out.closed = c.closed;
  if (out.closed && !out.pieces.empty()) {
    const glm::dvec2 start = out.pieces.front().a, end = out.pieces.back().b;
    if (glm::length(start - end) > kJoinGapMm)
      out.pieces.push_back(CurvePiece::line(end, start));
    else
      out.pieces.back().b = start;
  }
  return out;
}

}  // namespace tapeline::geometry
