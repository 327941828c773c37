// What the planar-curve steps share (offsets, loop closing): small vector helpers and the crossings of two
// pieces' carriers (their lines or circles). Internal to geometry/sketch.
#pragma once

#include "tapeline/geometry/sketch/planar_curve.hpp"

#include <glm/glm.hpp>

#include <array>
#include <cstddef>

namespace tapeline::geometry::sketch_steps {

inline double cross2(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }
inline glm::dvec2 left_normal(glm::dvec2 t) { return {-t.y, t.x}; }

inline double sq(double x) { return x * x; }

// Squared distance between the boxes a_lo..a_hi and b_lo..b_hi (0 where they meet; a point is a box of its own),
// mm² (squared: the nearest-point searches test it for every piece they visit).
inline double box_gap2(glm::dvec2 a_lo, glm::dvec2 a_hi, glm::dvec2 b_lo, glm::dvec2 b_hi) {
  const glm::dvec2 gap = glm::max(glm::max(a_lo - b_hi, b_lo - a_hi), glm::dvec2(0.0));
  return glm::dot(gap, gap);
}

// Arc-length parameter of point q (known to lie on the piece's line or circle) if it lies on the piece.
bool parameter_on(const CurvePiece& p, glm::dvec2 q, double& s);

// At most two values, kept in place (the crossing searches ask millions of times: no allocation).
template <typename T>
class UpToTwo {
 public:
  void push_back(const T& v) { m_v[m_n++] = v; }
  [[nodiscard]] const T* begin() const { return m_v.data(); }
  [[nodiscard]] const T* end() const { return m_v.data() + m_n; }
  [[nodiscard]] std::size_t size() const { return m_n; }
  [[nodiscard]] bool empty() const { return m_n == 0; }

 private:
  std::array<T, 2> m_v{};
  std::size_t m_n = 0;
};

// Points common to the lines / circles of two pieces (0, 1 or 2).
UpToTwo<glm::dvec2> carrier_crossings(const CurvePiece& p, const CurvePiece& q);

struct PieceCrossing {
  glm::dvec2 point{0.0};
  double s_p = 0.0, s_q = 0.0;  // arc length on each piece, mm
};
// Where two pieces cross (their carriers' common points that lie on both pieces).
UpToTwo<PieceCrossing> piece_crossings(const CurvePiece& p, const CurvePiece& q);

}  // namespace tapeline::geometry::sketch_steps
