// The panel mesh every pipeline step shares: an OpenMesh triangle mesh in double precision,
// millimetres, with vertex/face normals, status (for deletion), a per-face region (sub-panel) id and
// per-edge feature flags, plus the model's declared forward (driving) and up axes.
//
// Include this header only where OpenMesh is needed (it is slow to compile); engine/ never sees it —
// it receives plain spans from render_buffers().
#pragma once

#include <OpenMesh/Core/IO/MeshIO.hh>  // must precede the kernel
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <glm/glm.hpp>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace tapeline::geometry {

struct PanelTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<PanelTraits>;

// Feature flags on edges (bit set).
enum EdgeFeature : uint8_t {
  kEdgeSharp = 1u << 0,           // a sharp (character) line runs along this edge
  kEdgeFilletBoundary = 1u << 1,  // a fillet starts/ends here
  kEdgeOutline = 1u << 2,         // on the panel's boundary
  kEdgeSeam = 1u << 3,            // an embedded scissor loop runs along this edge
};

struct Axes {
  glm::dvec3 forward{0.0, 0.0, -1.0};  // driving direction; the driver looks along it
  glm::dvec3 up{0.0, 1.0, 0.0};
  // Right-handed, as a camera: right × up points back at the viewer (= -forward), so right = forward × up.
  [[nodiscard]] glm::dvec3 right() const { return glm::cross(forward, up); }
};

class PanelMesh : public TriMesh {
 public:
  PanelMesh();
  PanelMesh(const PanelMesh& other);
  PanelMesh& operator=(const PanelMesh& other);

  [[nodiscard]] int region(FaceHandle f) const { return property(m_region, f); }
  void set_region(FaceHandle f, int id) { property(m_region, f) = id; }
  [[nodiscard]] uint8_t feature(EdgeHandle e) const { return property(m_feature, e); }
  void set_feature(EdgeHandle e, uint8_t flags) { property(m_feature, e) = flags; }

  // A region id no face uses yet (regions only ever grow: ids are never reused).
  int allocate_region() { return m_next_region++; }
  void note_region(int id) { m_next_region = std::max(m_next_region, id + 1); }

  // Scratch per-face integer for algorithms that must tag faces without an O(faces) reset (scissor):
  // 0 on every face unless an algorithm is running; algorithms restore 0 on what they touched.
  OpenMesh::FPropHandleT<int> scratch() const { return m_scratch; }

  Axes axes;  // declared model axes (the generator sets them; loaders default to forward -z, up +y)

 private:
  OpenMesh::FPropHandleT<int> m_region;
  OpenMesh::EPropHandleT<uint8_t> m_feature;
  OpenMesh::FPropHandleT<int> m_scratch;
  int m_next_region = 1;
};

struct BoundingBox {
  glm::dvec3 min{0.0};  // mm
  glm::dvec3 max{0.0};  // mm
};

[[nodiscard]] BoundingBox bounding_box(const PanelMesh& mesh);
// Sum of triangle areas of the non-deleted faces (mm²), summed in double precision.
[[nodiscard]] double surface_area(const PanelMesh& mesh);
// Recomputes face normals and area-weighted vertex normals.
void update_normals(PanelMesh& mesh);

// Plain arrays for the renderer: positions and normals 3 floats a vertex, indices 3 a triangle.
// Only faces with `region == only_region` are included when only_region >= 0.
struct RenderBuffers {
  std::vector<float> positions;  // mm
  std::vector<float> normals;    // unit
  std::vector<uint32_t> indices;
};
[[nodiscard]] RenderBuffers render_buffers(const PanelMesh& mesh, int only_region = -1);

glm::dvec3 to_glm(const OpenMesh::Vec3d& p);
OpenMesh::Vec3d to_om(const glm::dvec3& p);

}  // namespace tapeline::geometry
