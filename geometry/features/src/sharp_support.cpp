// Sharp lines the mesh bears out (see sharp_support.hpp).
#include "sharp_support.hpp"

#include "feature_common.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace tapeline::geometry::feature_steps {

namespace {

// Faces visited from one point at most (a reach of half a median edge meets a few dozen).
constexpr std::size_t kMaxVisited = 512;

double distance_to_segment(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(a + t * ab - p);
}

// Whether an edge bending by at least the support angle lies within reach of a point: a walk through face
// neighbours from the face nearest the point, over the faces whose centroid is within reach plus their longest edge.
class BentEdgeSearch {
 public:
  BentEdgeSearch(const PanelMesh& mesh, const FaceTables& faces, const ScanTables& s, const ClosestPointIndex& closest,
                 double reach_mm, double min_deg)
      : m_mesh(mesh),
        m_faces(faces),
        m_scan(s),
        m_closest(closest),
        m_reach(reach_mm),
        m_max_cos(std::cos(min_deg * kPi / 180.0)) {}

  [[nodiscard]] bool near(const glm::dvec3& p) {
    const int start = m_closest.closest(p).face;
    if (start < 0 || std::size_t(start) >= m_faces.alive.size() || !m_faces.alive[std::size_t(start)]) return false;
    m_visited.assign(1, uint32_t(start));
    for (std::size_t at = 0; at < m_visited.size(); ++at) {
      const uint32_t f = m_visited[at];
      for (const int32_t nb : m_scan.neighbours[f]) {
        if (nb < 0 || !m_faces.alive[std::size_t(nb)]) continue;
        if (bent(f, uint32_t(nb)) && shared_edge_distance(f, uint32_t(nb), p) <= m_reach) return true;
        if (std::find(m_visited.begin(), m_visited.end(), uint32_t(nb)) != m_visited.end()) continue;
        const double span = m_reach + m_scan.longest_edge[std::size_t(nb)];
        if (m_visited.size() < kMaxVisited && glm::length(m_scan.centroid[std::size_t(nb)] - p) <= span)
          m_visited.push_back(uint32_t(nb));
      }
    }
    return false;
  }

 private:
  [[nodiscard]] bool bent(uint32_t f, uint32_t h) const {
    return glm::dot(m_faces.normal[f], m_faces.normal[h]) <= m_max_cos;
  }
  // The distance from p to the edge faces f and h share (their two common vertices).
  [[nodiscard]] double shared_edge_distance(uint32_t f, uint32_t h, const glm::dvec3& p) const {
    const auto &fv = m_faces.vertices[f], &gv = m_faces.vertices[h];
    glm::dvec3 ends[2];
    int n = 0;
    for (const uint32_t v : fv)
      if (n < 2 && std::find(gv.begin(), gv.end(), v) != gv.end())
        ends[n++] = g(m_mesh.point(PanelMesh::VertexHandle(int(v))));
    return n == 2 ? distance_to_segment(p, ends[0], ends[1]) : kInf;
  }

  const PanelMesh& m_mesh;
  const FaceTables& m_faces;
  const ScanTables& m_scan;
  const ClosestPointIndex& m_closest;
  double m_reach, m_max_cos;
  std::vector<uint32_t> m_visited;
};

// The share of the curve's length (by segments, each judged at its midpoint) near a bent edge.
double supported_share(const RawCurve& c, BentEdgeSearch& search) {
  const std::size_t n = c.points.size(), segments = c.closed ? n : n - 1;
  double total = 0.0, near = 0.0;
  for (std::size_t i = 0; i < segments; ++i) {
    const glm::dvec3 &p = c.points[i], &q = c.points[(i + 1) % n];
    const double len = glm::length(q - p);
    total += len;
    if (search.near(0.5 * (p + q))) near += len;
  }
  assert(near <= total * (1.0 + 1e-12));
  return total > 0 ? near / total : 0.0;
}

}  // namespace

void drop_unsupported_sharps(const PanelMesh& mesh, const FaceTables& faces, const ScanTables& s,
                             const ClosestPointIndex& closest, const FeatureOptions& o, std::vector<RawCurve>& curves) {
  if (o.sharp_support_share <= 0.0) return;
  BentEdgeSearch search(mesh, faces, s, closest, o.sharp_support_edges * s.median_edge, o.sharp_support_deg);
  std::erase_if(curves, [&](const RawCurve& c) {
    return c.type == FeatureCurveType::sharp && c.points.size() >= 2 &&
           supported_share(c, search) < o.sharp_support_share;
  });
}

}  // namespace tapeline::geometry::feature_steps
