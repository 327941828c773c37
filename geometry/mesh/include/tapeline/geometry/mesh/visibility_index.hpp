// "First surface hit along the view direction": which face of the panel a driver sees through a point of the
// imaging plane. Shared by the scissor (the visible layer it cuts) and the sketch (which feature curves are
// visible, where a loop lands on the panel).
#pragma once

#include "tapeline/geometry/core/imaging_plane.hpp"
#include "tapeline/geometry/mesh/mesh.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace tapeline::geometry {

// Acceleration structure for "first surface hit along the view direction": a uniform grid over the faces'
// projections onto the imaging plane. Built once per mesh and view; scissor() and move_region() keep it
// up to date for the faces they create or move.
class VisibilityIndex {
 public:
  VisibilityIndex(const PanelMesh& mesh, const ImagingPlane& plane);
  ~VisibilityIndex();
  VisibilityIndex(VisibilityIndex&&) noexcept;
  VisibilityIndex& operator=(VisibilityIndex&&) noexcept;

  struct Hit {
    PanelMesh::FaceHandle face;  // the first face hit
    double depth = 0.0;          // mm along forward from the plane
  };
  // First non-deleted face hit by the view ray through (u, v), if any.
  [[nodiscard]] std::optional<Hit> first_hit(const PanelMesh& mesh, glm::dvec2 uv) const;
  void insert(const PanelMesh& mesh, PanelMesh::FaceHandle f);
  // Appends to `out` every face whose projection's box may meet the box lo..hi (mm on the plane); a face may be
  // listed more than once (once per grid cell), deleted faces too (the caller skips them).
  void faces_near(glm::dvec2 lo, glm::dvec2 hi, std::vector<uint32_t>& out) const;
  [[nodiscard]] const ImagingPlane& plane() const;
  [[nodiscard]] double build_ms() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> m_impl;
};

}  // namespace tapeline::geometry
