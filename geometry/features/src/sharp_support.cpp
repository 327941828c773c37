// Sharp lines the mesh bears out (see sharp_support.hpp).
#include "sharp_support.hpp"

#include "feature_common.hpp"
#include "grid3.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace tapeline::geometry::feature_steps {

namespace {

struct Segment {
  glm::dvec3 a, b;
};

// The interior edges bending by at least `min_deg`, as segments, mm.
std::vector<Segment> bent_edges(const PanelMesh& mesh, const EdgeDihedrals& d, double min_deg) {
  const double max_cos = std::cos(min_deg * kPi / 180.0);
  std::vector<Segment> out;
  for (auto e : mesh.edges()) {
    const std::size_t i = std::size_t(e.idx());
    if (i >= d.cos.size() || d.cos[i] > max_cos) continue;  // cos 1: flat, boundary or not interior
    const auto h = mesh.halfedge_handle(e, 0);
    out.push_back({g(mesh.point(mesh.from_vertex_handle(h))), g(mesh.point(mesh.to_vertex_handle(h)))});
  }
  return out;
}

double distance_to_segment(const glm::dvec3& p, const Segment& s) {
  const glm::dvec3 ab = s.b - s.a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(glm::dot(p - s.a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(s.a + t * ab - p);
}

// The bent edges in a grid, for "is one within reach of p".
class BentEdgeIndex {
 public:
  BentEdgeIndex(std::vector<Segment> segments, double reach) : m_segments(std::move(segments)), m_reach(reach) {
    glm::dvec3 lo(kInf), hi(-kInf);
    for (const auto& s : m_segments) {
      lo = glm::min(lo, glm::min(s.a, s.b));
      hi = glm::max(hi, glm::max(s.a, s.b));
    }
    if (m_segments.empty()) return;
    m_grid.build(m_segments.size(), lo, hi, std::max(reach, 1e-6), [&](std::size_t i, glm::dvec3& a, glm::dvec3& b) {
      a = glm::min(m_segments[i].a, m_segments[i].b);
      b = glm::max(m_segments[i].a, m_segments[i].b);
    });
  }

  [[nodiscard]] bool near(const glm::dvec3& p) const {
    if (m_segments.empty()) return false;
    const glm::ivec3 a = m_grid.at(p - glm::dvec3(m_reach)), b = m_grid.at(p + glm::dvec3(m_reach));
    for (int z = a.z; z <= b.z; ++z)
      for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) {
          const std::size_t c = m_grid.id(x, y, z);
          for (uint32_t k = m_grid.start[c]; k < m_grid.start[c + 1]; ++k)
            if (distance_to_segment(p, m_segments[m_grid.items[k]]) <= m_reach) return true;
        }
    return false;
  }

 private:
  std::vector<Segment> m_segments;
  double m_reach;
  detail::Grid3 m_grid;
};

// The share of the curve's length (by segments, each judged at its midpoint) near a bent edge.
double supported_share(const RawCurve& c, const BentEdgeIndex& index) {
  const std::size_t n = c.points.size(), segments = c.closed ? n : n - 1;
  double total = 0.0, near = 0.0;
  for (std::size_t i = 0; i < segments; ++i) {
    const glm::dvec3 &p = c.points[i], &q = c.points[(i + 1) % n];
    const double len = glm::length(q - p);
    total += len;
    if (index.near(0.5 * (p + q))) near += len;
  }
  assert(near <= total * (1.0 + 1e-12));
  return total > 0 ? near / total : 0.0;
}

}  // namespace

double drop_unsupported_sharps(const PanelMesh& mesh, const EdgeDihedrals& dihedrals, double median_edge_mm,
                               const FeatureOptions& o, std::vector<RawCurve>& curves) {
  if (o.sharp_support_share <= 0.0) return 0.0;
  const auto is_sharp = [](const RawCurve& c) { return c.type == FeatureCurveType::sharp && c.points.size() >= 2; };
  if (std::none_of(curves.begin(), curves.end(), is_sharp)) return 0.0;
  const BentEdgeIndex index(bent_edges(mesh, dihedrals, o.sharp_support_deg), o.sharp_support_edges * median_edge_mm);
  double dropped = 0.0;
  std::erase_if(curves, [&](const RawCurve& c) {
    if (!is_sharp(c) || supported_share(c, index) >= o.sharp_support_share) return false;
    dropped += polyline_length(c.points, c.closed);
    return true;
  });
  return dropped;
}

}  // namespace tapeline::geometry::feature_steps
