#include "tapeline/geometry/mesh/mesh.hpp"

#include <algorithm>
#include <cassert>
#include <limits>

namespace tapeline::geometry {

PanelMesh::PanelMesh() {
  add_property(m_region, "tapeline:region");
  add_property(m_feature, "tapeline:feature");
  add_property(m_scratch, "tapeline:scratch");
}

// OpenMesh copies properties with the kernel; the handles are indices into the same property lists.
PanelMesh::PanelMesh(const PanelMesh& other)
    : TriMesh(other),
      axes(other.axes),
      m_region(other.m_region),
      m_feature(other.m_feature),
      m_scratch(other.m_scratch),
      m_next_region(other.m_next_region) {}

PanelMesh& PanelMesh::operator=(const PanelMesh& other) {
  if (this != &other) {
    TriMesh::operator=(other);
    axes = other.axes;
    m_region = other.m_region;
    m_feature = other.m_feature;
    m_scratch = other.m_scratch;
    m_next_region = other.m_next_region;
  }
  return *this;
}

glm::dvec3 to_glm(const OpenMesh::Vec3d& p) { return {p[0], p[1], p[2]}; }
OpenMesh::Vec3d to_om(const glm::dvec3& p) { return {p.x, p.y, p.z}; }

BoundingBox bounding_box(const PanelMesh& mesh) {
  BoundingBox b{glm::dvec3(std::numeric_limits<double>::max()), glm::dvec3(-std::numeric_limits<double>::max())};
  bool any = false;
  for (auto v : mesh.vertices()) {
    if (mesh.status(v).deleted()) continue;
    const glm::dvec3 p = to_glm(mesh.point(v));
    b.min = glm::min(b.min, p);
    b.max = glm::max(b.max, p);
    any = true;
  }
  if (!any) return BoundingBox{};
  return b;
}

double surface_area(const PanelMesh& mesh) {
  double area = 0.0;
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted()) continue;
    auto it = mesh.cfv_iter(f);
    const auto a = mesh.point(*it);
    const auto b = mesh.point(*++it);
    const auto c = mesh.point(*++it);
    area += 0.5 * OpenMesh::cross(b - a, c - a).norm();
  }
  return area;
}

void update_normals(PanelMesh& mesh) {
  // Face by face (circulating every vertex's faces is several times slower on large meshes).
  std::vector<OpenMesh::Vec3d> acc(mesh.n_vertices(), OpenMesh::Vec3d(0, 0, 0));
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted()) continue;
    auto it = mesh.cfv_iter(f);
    const auto va = *it, vb = *++it, vc = *++it;
    const auto n = OpenMesh::cross(mesh.point(vb) - mesh.point(va), mesh.point(vc) - mesh.point(va));  // |n| = 2·area
    acc[size_t(va.idx())] += n;
    acc[size_t(vb.idx())] += n;
    acc[size_t(vc.idx())] += n;
    const double len = n.norm();
    mesh.set_normal(f, len > 0 ? n / len : OpenMesh::Vec3d(0, 0, 0));
  }
  for (auto v : mesh.vertices()) {
    const auto& n = acc[size_t(v.idx())];
    const double len = n.norm();
    mesh.set_normal(v, len > 0 ? n / len : OpenMesh::Vec3d(0, 0, 0));
  }
}

RenderBuffers render_buffers(const PanelMesh& mesh, int only_region) {
  RenderBuffers out;
  const size_t nv = mesh.n_vertices();
  std::vector<uint32_t> remap(nv, std::numeric_limits<uint32_t>::max());
  out.indices.reserve(mesh.n_faces() * 3);
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted()) continue;
    if (only_region >= 0 && mesh.region(f) != only_region) continue;
    for (auto v : mesh.fv_range(f)) {
      auto& r = remap[size_t(v.idx())];
      if (r == std::numeric_limits<uint32_t>::max()) {
        r = static_cast<uint32_t>(out.positions.size() / 3);
        const auto p = mesh.point(v);
        const auto n = mesh.normal(v);
        out.positions.insert(out.positions.end(), {float(p[0]), float(p[1]), float(p[2])});
        out.normals.insert(out.normals.end(), {float(n[0]), float(n[1]), float(n[2])});
      }
      out.indices.push_back(r);
    }
  }
  assert(out.indices.size() % 3 == 0);
  return out;
}

}  // namespace tapeline::geometry
