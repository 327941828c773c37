// Closest point of a mesh: a face grid built once, rings of cells searched outwards until nothing nearer
// can remain. Supports: any triangle mesh (deleted faces skipped), points outside the mesh's box. Does not
// support: meshes changed after the index was built.
#include "tapeline/geometry/features/feature_curves.hpp"

#include "feature_common.hpp"
#include "grid3.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace tapeline::geometry {

using detail::Grid3;
using feature_steps::g;
using feature_steps::kInf;

namespace {

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
glm::dvec3 closest_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace

struct ClosestPointIndex::Impl {
  std::vector<std::array<glm::dvec3, 3>> tris;
  std::vector<int> face_ids;
  Grid3 grid;
};

ClosestPointIndex::ClosestPointIndex(const PanelMesh& mesh) : m_impl(std::make_unique<Impl>()) {
  glm::dvec3 lo(kInf), hi(-kInf);
  double edge_sum = 0.0;
  m_impl->tris.reserve(mesh.n_faces());
  m_impl->face_ids.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted()) continue;
    std::array<glm::dvec3, 3> t;
    int k = 0;
    for (auto v : mesh.fv_range(f)) t[std::size_t(k++)] = g(mesh.point(v));
    for (const auto& p : t) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    edge_sum += glm::length(t[1] - t[0]);
    m_impl->tris.push_back(t);
    m_impl->face_ids.push_back(f.idx());
  }
  if (m_impl->tris.empty()) return;
  const double mean_edge = edge_sum / double(m_impl->tris.size());
  m_impl->grid.build(m_impl->tris.size(), lo, hi, std::max(2.0 * mean_edge, 1e-6),
                     [&](std::size_t i, glm::dvec3& a, glm::dvec3& b) {
                       const auto& t = m_impl->tris[i];
                       a = glm::min(glm::min(t[0], t[1]), t[2]);
                       b = glm::max(glm::max(t[0], t[1]), t[2]);
                     });
}
ClosestPointIndex::~ClosestPointIndex() = default;
ClosestPointIndex::ClosestPointIndex(ClosestPointIndex&&) noexcept = default;
ClosestPointIndex& ClosestPointIndex::operator=(ClosestPointIndex&&) noexcept = default;

ClosestPointIndex::Hit ClosestPointIndex::closest(const glm::dvec3& p) const {
  Hit best{.point = p, .distance_mm = kInf, .face = -1};
  const auto& gr = m_impl->grid;
  if (m_impl->tris.empty()) return best;
  const glm::ivec3 c = gr.at(p);
  // Distance from p to the grid box (p may be outside).
  const glm::dvec3 hi = gr.lo + gr.cell * glm::dvec3(double(gr.nx), double(gr.ny), double(gr.nz));
  const double outside = glm::length(glm::max(glm::dvec3(0.0), glm::max(gr.lo - p, p - hi)));
  const int max_ring = std::max({gr.nx, gr.ny, gr.nz});
  // How far p lies inside its own cell from the cell's nearest side (0 when p is outside the grid): the
  // cells not yet visited after ring r lie at least r cells plus this away. A triangle nearer than that
  // touches a visited cell (it is listed in every cell its box meets), so the search may stop.
  const glm::dvec3 in_cell = (p - gr.lo) / gr.cell - glm::dvec3(c);
  double inset = 0.0;
  if (outside == 0.0) {
    inset = kInf;
    for (int a = 0; a < 3; ++a) inset = std::min({inset, in_cell[a], 1.0 - in_cell[a]});
    inset = std::clamp(inset, 0.0, 1.0) * gr.cell;
  }
  for (int r = 0; r <= max_ring; ++r) {
    for (int z = c.z - r; z <= c.z + r; ++z) {
      if (z < 0 || z >= gr.nz) continue;
      for (int y = c.y - r; y <= c.y + r; ++y) {
        if (y < 0 || y >= gr.ny) continue;
        for (int x = c.x - r; x <= c.x + r; ++x) {
          if (x < 0 || x >= gr.nx) continue;
          if (std::max({std::abs(x - c.x), std::abs(y - c.y), std::abs(z - c.z)}) != r) continue;
          const std::size_t k = gr.id(x, y, z);
          for (auto i = gr.start[k]; i < gr.start[k + 1]; ++i) {
            const auto& t = m_impl->tris[gr.items[i]];
            const glm::dvec3 q = closest_on_triangle(p, t[0], t[1], t[2]);
            const double d = glm::length(q - p);
            if (d < best.distance_mm) best = {.point = q, .distance_mm = d, .face = m_impl->face_ids[gr.items[i]]};
          }
        }
      }
    }
    // Everything not yet visited lies in cells at least r + 1 rings out: at least r cells (plus the gap to
    // the grid when p is outside it) away.
    if (best.distance_mm <= double(r) * gr.cell + std::max(outside, inset)) break;
  }
  return best;
}

}  // namespace tapeline::geometry
