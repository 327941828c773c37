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

void for_each_crossing(const std::vector<glm::dvec2>& pts, const std::function<bool(size_t, size_t)>& visit) {
  const size_t n = pts.size();
  if (n < 3) return;
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  auto seg_lo = [&](size_t i) { return std::min(pts[i].x, pts[(i + 1) % n].x); };
  auto seg_hi = [&](size_t i) { return std::max(pts[i].x, pts[(i + 1) % n].x); };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return seg_lo(a) < seg_lo(b); });
  for (size_t oi = 0; oi < n; ++oi) {
    const size_t i = order[oi];
    for (size_t oj = oi + 1; oj < n && seg_lo(order[oj]) <= seg_hi(i); ++oj) {
      const size_t j = order[oj];
      bool crossing = false;
      if (j == (i + 1) % n || i == (j + 1) % n) {
        // Neighbours share a point; they cross only if they fold back onto each other (to rounding: two points
        // interpolated on one mesh edge are collinear with its end only to within a few ulps).
        const size_t a = j == (i + 1) % n ? i : j, b = a == i ? j : i;
        const glm::dvec2 p = pts[a], q = pts[b], r = pts[(b + 1) % n];
        const double scale = glm::dot(p - q, p - q) + glm::dot(r - q, r - q);
        crossing = std::abs(orient(p, q, r)) <= kCollinearRelative * scale && glm::dot(p - q, r - q) > 0;
      } else {
        crossing = segments_cross(pts[i], pts[(i + 1) % n], pts[j], pts[(j + 1) % n]);
      }
      if (crossing && !visit(std::min(i, j), std::max(i, j))) return;
    }
  }
}

double distance_to_segment(glm::dvec2 q, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 d = b - a;
  const double len2 = glm::dot(d, d);
  const double t = len2 > 0 ? std::clamp(glm::dot(q - a, d) / len2, 0.0, 1.0) : 0.0;
  return glm::length(q - (a + t * d));
}

HH opposite_halfedge_in(const PanelMesh& m, FH f, VH v) {
  for (auto h : m.fh_range(f))
    if (m.from_vertex_handle(h) != v && m.to_vertex_handle(h) != v) return h;
  return HH();
}

namespace {
// The sine and cosine parts of f's smallest angle, the one opposite the shortest edge: |u × w| and u · w for the
// edges u, w from that corner.
std::pair<double, double> smallest_corner(const PanelMesh& m, FH f) {
  const auto vs = face_vertices(m, f);
  const glm::dvec3 p[3] = {pos(m, vs[0]), pos(m, vs[1]), pos(m, vs[2])};
  size_t k = 0;  // the corner opposite the shortest edge
  double shortest = 1e300;
  for (size_t i = 0; i < 3; ++i) {
    const glm::dvec3 d = p[(i + 2) % 3] - p[(i + 1) % 3];
    if (const double len2 = glm::dot(d, d); len2 < shortest) {
      shortest = len2;
      k = i;
    }
  }
  const glm::dvec3 u = p[(k + 1) % 3] - p[k], w = p[(k + 2) % 3] - p[k];
  return {glm::length(glm::cross(u, w)), glm::dot(u, w)};
}
}  // namespace

// One atan2, not three (this runs for every face the refinement reports on).
double min_angle_deg(const PanelMesh& m, FH f) {
  const auto [s, c] = smallest_corner(m, f);
  return std::atan2(s, c) * 180.0 / kPi;
}

// The smallest angle is at most 60°, so its cosine part is positive unless the face has no area.
double min_angle_tan(const PanelMesh& m, FH f) {
  const auto [s, c] = smallest_corner(m, f);
  return c > 0 ? s / c : 0.0;
}

}  // namespace tapeline::geometry::scissor_steps
