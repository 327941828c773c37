// Helpers of the scissor's steps (see scissor_common.hpp).
#include "scissor_common.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tapeline::geometry::scissor_steps {

std::string fmt_uv(glm::dvec2 p) {
  std::ostringstream os;
  os.precision(6);
  os << "(" << p.x << ", " << p.y << ")";
  return os.str();
}

bool same_location(const PanelMesh& m, const Location& a, const Location& b) {
  if (a.kind != b.kind) return false;
  if (a.kind == Location::kVertex) return a.v == b.v;
  if (a.kind == Location::kEdge)
    return m.edge_handle(a.h) == m.edge_handle(b.h) &&
           std::abs((a.h == b.h ? b.lambda : 1.0 - b.lambda) - a.lambda) < 1e-15;
  return a.f == b.f && a.uv == b.uv;
}

bool segments_cross(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 d) {
  const double d1 = orient(a, b, c), d2 = orient(a, b, d), d3 = orient(c, d, a), d4 = orient(c, d, b);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on = [](glm::dvec2 p, glm::dvec2 q, glm::dvec2 r) {  // r on segment pq (collinear assumed)
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y &&
           r.y <= std::max(p.y, q.y);
  };
  return (d1 == 0 && on(a, b, c)) || (d2 == 0 && on(a, b, d)) || (d3 == 0 && on(c, d, a)) || (d4 == 0 && on(c, d, b));
}

HH opposite_halfedge_in(const PanelMesh& m, FH f, VH v) {
  for (auto h : m.fh_range(f))
    if (m.from_vertex_handle(h) != v && m.to_vertex_handle(h) != v) return h;
  return HH();
}

double min_angle_deg(const PanelMesh& m, FH f) {
  const auto vs = face_vertices(m, f);
  double best = 180;
  for (int k = 0; k < 3; ++k) {
    const glm::dvec3 p = pos(m, vs[size_t(k)]), a = pos(m, vs[size_t((k + 1) % 3)]),
                     b = pos(m, vs[size_t((k + 2) % 3)]);
    const glm::dvec3 u = a - p, w = b - p;
    const double ang = std::atan2(glm::length(glm::cross(u, w)), glm::dot(u, w)) * 180.0 / kPi;
    best = std::min(best, ang);
  }
  return best;
}

}  // namespace tapeline::geometry::scissor_steps
