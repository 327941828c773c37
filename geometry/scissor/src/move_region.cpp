// Regions after a cut: the sub-panel's average normal, moving it out and back bit-exactly, extracting a
// region as a mesh of its own. Supports: any region id (an empty region: zero normal, no moves).
#include "tapeline/geometry/scissor/scissor.hpp"

#include "scissor_common.hpp"

#include <unordered_map>
#include <unordered_set>

namespace tapeline::geometry {

using scissor_steps::face_vertices;
using scissor_steps::FH;
using scissor_steps::orient;
using scissor_steps::pos;
using scissor_steps::VH;

glm::dvec3 region_normal(const PanelMesh& mesh, int region) {
  glm::dvec3 n(0.0);
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted() || mesh.region(f) != region) continue;
    auto vs = face_vertices(mesh, f);
    n += 0.5 * glm::cross(pos(mesh, vs[1]) - pos(mesh, vs[0]), pos(mesh, vs[2]) - pos(mesh, vs[0]));
  }
  const double len = glm::length(n);
  return len > 0 ? n / len : n;
}

double region_projected_area(const PanelMesh& mesh, int region, const ImagingPlane& plane) {
  double area = 0.0;
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted() || mesh.region(f) != region) continue;
    auto vs = face_vertices(mesh, f);
    const glm::dvec2 a = plane.to_plane(pos(mesh, vs[0])), b = plane.to_plane(pos(mesh, vs[1])),
                     c = plane.to_plane(pos(mesh, vs[2]));
    area += 0.5 * std::abs(orient(a, b, c));
  }
  return area;
}

RegionMove move_region(PanelMesh& mesh, VisibilityIndex* index, int region, const glm::dvec3& offset) {
  RegionMove mv;
  mv.region = region;
  std::unordered_set<int> moved;
  std::vector<FH> faces;
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted() || mesh.region(f) != region) continue;
    faces.push_back(f);
    for (auto v : mesh.fv_range(f)) {
      if (!moved.insert(v.idx()).second) continue;
      bool only_region = true;
      for (auto g : mesh.vf_range(v)) only_region &= mesh.region(g) == region;
      if (!only_region) continue;
      mv.original.emplace_back(v, mesh.point(v));
      mesh.set_point(v, mesh.point(v) + to_om(offset));
    }
  }
  if (index)
    for (FH f : faces) index->insert(mesh, f);
  return mv;
}

void move_region_back(PanelMesh& mesh, VisibilityIndex* index, const RegionMove& mv) {
  for (const auto& [v, p] : mv.original) mesh.set_point(v, p);
  if (index)
    for (auto f : mesh.faces())
      if (!mesh.status(f).deleted() && mesh.region(f) == mv.region) index->insert(mesh, f);
}

PanelMesh extract_region(const PanelMesh& mesh, int region, bool invert) {
  PanelMesh out;
  out.axes = mesh.axes;
  std::unordered_map<int, VH> map;
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted() || ((mesh.region(f) == region) == invert)) continue;
    std::array<VH, 3> t;
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      auto [it, fresh] = map.try_emplace(v.idx(), VH());
      if (fresh) it->second = out.add_vertex(mesh.point(v));
      t[size_t(k++)] = it->second;
    }
    const FH g = out.add_face(t[0], t[1], t[2]);
    if (g.is_valid()) {
      out.set_region(g, mesh.region(f));
      out.note_region(mesh.region(f));
    }
  }
  update_normals(out);
  return out;
}

}  // namespace tapeline::geometry
