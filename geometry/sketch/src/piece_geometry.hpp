// What the planar-curve steps share (offsets, loop closing): small vector helpers and the crossings of two
// pieces' carriers (their lines or circles). Internal to geometry/sketch.
#pragma once

#include "tapeline/geometry/sketch/planar_curve.hpp"

#include <glm/glm.hpp>

#include <vector>

namespace tapeline::geometry::sketch_steps {

inline double cross2(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }
inline glm::dvec2 left_normal(glm::dvec2 t) { return {-t.y, t.x}; }

// Arc-length parameter of point q (known to lie on the piece's line or circle) if it lies on the piece.
bool parameter_on(const CurvePiece& p, glm::dvec2 q, double& s);

// Points common to the lines / circles of two pieces (0, 1 or 2).
std::vector<glm::dvec2> carrier_crossings(const CurvePiece& p, const CurvePiece& q);

struct PieceCrossing {
  glm::dvec2 point{0.0};
  double s_p = 0.0, s_q = 0.0;  // arc length on each piece, mm
};
// Where two pieces cross (their carriers' common points that lie on both pieces).
std::vector<PieceCrossing> piece_crossings(const CurvePiece& p, const CurvePiece& q);

}  // namespace tapeline::geometry::sketch_steps
