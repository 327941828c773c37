// The visibility index: a uniform grid over the faces' projections onto the imaging plane, answering "first
// surface hit along the view ray through (u, v)". Supports: any mesh and orthonormal plane, faces inserted
// after the build (scissor, move_region). Does not support: removing faces (deleted ones are skipped).
#include "tapeline/geometry/mesh/visibility_index.hpp"

#include <array>
#include <unordered_map>
#include <vector>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace tapeline::geometry {

namespace {

using FH = PanelMesh::FaceHandle;
using VH = PanelMesh::VertexHandle;

// Barycentric slack when deciding that a point is inside a triangle (the scissor's kInsideSlack).
constexpr double kInsideSlack = 1e-12;

double orient(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}
glm::dvec3 pos(const PanelMesh& m, VH v) { return to_glm(m.point(v)); }
std::array<VH, 3> face_vertices(const PanelMesh& m, FH f) {
  std::array<VH, 3> out;
  int k = 0;
  for (auto v : m.fv_range(f)) out[size_t(k++)] = v;
  return out;
}

}  // namespace

struct VisibilityIndex::Impl {
  ImagingPlane plane;
  glm::dvec2 lo{0.0}, cell{1.0};
  int nx = 1, ny = 1;
  std::vector<uint32_t> start;  // CSR over cells
  std::vector<uint32_t> faces;
  std::unordered_map<uint32_t, std::vector<uint32_t>> extra;  // faces inserted after the build
  double build_ms = 0.0;

  int cx(double u) const { return std::clamp(int((u - lo.x) / cell.x), 0, nx - 1); }
  int cy(double v) const { return std::clamp(int((v - lo.y) / cell.y), 0, ny - 1); }
  template <class F>
  void cells_of(const PanelMesh& m, FH f, F&& fn) const {
    glm::dvec2 a(1e300), b(-1e300);
    for (auto v : m.fv_range(f)) {
      const glm::dvec2 p = plane.to_plane(pos(m, v));
      a = glm::min(a, p);
      b = glm::max(b, p);
    }
    for (int j = cy(a.y); j <= cy(b.y); ++j)
      for (int i = cx(a.x); i <= cx(b.x); ++i) fn(uint32_t(j * nx + i));
  }
};

VisibilityIndex::VisibilityIndex(const PanelMesh& mesh, const ImagingPlane& plane) : m_impl(std::make_unique<Impl>()) {
  const auto t0 = std::chrono::steady_clock::now();
  auto& I = *m_impl;
  I.plane = plane;
  glm::dvec2 lo(1e300), hi(-1e300);
  for (auto v : mesh.vertices()) {
    const glm::dvec2 p = plane.to_plane(pos(mesh, v));
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const size_t nf = std::max<size_t>(mesh.n_faces(), 1);
  const glm::dvec2 ext = glm::max(hi - lo, glm::dvec2(1e-9));
  // About one face per cell.
  const double cell = std::sqrt(ext.x * ext.y / double(nf)) * 1.5;
  I.lo = lo;
  I.nx = std::clamp(int(ext.x / cell) + 1, 1, 1 << 14);
  I.ny = std::clamp(int(ext.y / cell) + 1, 1, 1 << 14);
  I.cell = glm::dvec2(ext.x / I.nx, ext.y / I.ny) * (1.0 + 1e-9);
  I.start.assign(size_t(I.nx) * size_t(I.ny) + 1, 0);
  for (auto f : mesh.faces())
    if (!mesh.status(f).deleted()) I.cells_of(mesh, f, [&](uint32_t c) { ++I.start[c + 1]; });
  for (size_t c = 1; c < I.start.size(); ++c) I.start[c] += I.start[c - 1];
  I.faces.resize(I.start.back());
  std::vector<uint32_t> fill(I.start.begin(), I.start.end() - 1);
  for (auto f : mesh.faces())
    if (!mesh.status(f).deleted()) I.cells_of(mesh, f, [&](uint32_t c) { I.faces[fill[c]++] = uint32_t(f.idx()); });
  I.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
VisibilityIndex::~VisibilityIndex() = default;
VisibilityIndex::VisibilityIndex(VisibilityIndex&&) noexcept = default;
VisibilityIndex& VisibilityIndex::operator=(VisibilityIndex&&) noexcept = default;
const ImagingPlane& VisibilityIndex::plane() const { return m_impl->plane; }
double VisibilityIndex::build_ms() const { return m_impl->build_ms; }

void VisibilityIndex::insert(const PanelMesh& mesh, FH f) {
  m_impl->cells_of(mesh, f, [&](uint32_t c) { m_impl->extra[c].push_back(uint32_t(f.idx())); });
}

void VisibilityIndex::faces_near(glm::dvec2 lo, glm::dvec2 hi, std::vector<uint32_t>& out) const {
  const auto& I = *m_impl;
  if (hi.x < I.lo.x || hi.y < I.lo.y || lo.x > I.lo.x + I.cell.x * I.nx || lo.y > I.lo.y + I.cell.y * I.ny) return;
  for (int j = I.cy(lo.y); j <= I.cy(hi.y); ++j)
    for (int i = I.cx(lo.x); i <= I.cx(hi.x); ++i) {
      const uint32_t c = uint32_t(j * I.nx + i);
      out.insert(out.end(), I.faces.begin() + I.start[c], I.faces.begin() + I.start[c + 1]);
      if (auto it = I.extra.find(c); it != I.extra.end()) out.insert(out.end(), it->second.begin(), it->second.end());
    }
}

std::optional<VisibilityIndex::Hit> VisibilityIndex::first_hit(const PanelMesh& mesh, glm::dvec2 uv) const {
  const auto& I = *m_impl;
  if (uv.x < I.lo.x || uv.y < I.lo.y || uv.x > I.lo.x + I.cell.x * I.nx || uv.y > I.lo.y + I.cell.y * I.ny)
    return std::nullopt;
  const uint32_t c = uint32_t(I.cy(uv.y) * I.nx + I.cx(uv.x));
  std::optional<Hit> best;
  auto test = [&](uint32_t fi) {
    const FH f{static_cast<int>(fi)};
    if (size_t(fi) >= mesh.n_faces() || mesh.status(f).deleted()) return;
    const auto vs = face_vertices(mesh, f);
    const glm::dvec3 P[3] = {pos(mesh, vs[0]), pos(mesh, vs[1]), pos(mesh, vs[2])};
    const glm::dvec2 a = I.plane.to_plane(P[0]), b = I.plane.to_plane(P[1]), cc = I.plane.to_plane(P[2]);
    const double area = orient(a, b, cc);
    if (area == 0.0) return;
    const double w0 = orient(b, cc, uv) / area, w1 = orient(cc, a, uv) / area, w2 = 1.0 - w0 - w1;
    if (w0 < -kInsideSlack || w1 < -kInsideSlack || w2 < -kInsideSlack) return;
    const double d = I.plane.depth(w0 * P[0] + w1 * P[1] + w2 * P[2]);
    if (!best || d < best->depth) best = Hit{f, d};
  };
  for (uint32_t k = I.start[c]; k < I.start[c + 1]; ++k) test(I.faces[k]);
  if (auto it = I.extra.find(c); it != I.extra.end())
    for (uint32_t fi : it->second) test(fi);
  return best;
}

}  // namespace tapeline::geometry
