// A closed loop on the imaging plane projected along the view direction onto the panel's visible layer (the first
// surface the view rays hit: what the designer sees), as a 3D polyline on the mesh that includes every point where
// the loop crosses a mesh edge, so that between two consecutive points it runs inside one (planar) face and lies
// on the surface.
//
// Steps, per loop segment: the faces near it (the visibility index's grid), the segment's crossings with their
// projected edges that are visible there, sorted along it; the 3D points (on the edges, at the ends by the first
// hit); between consecutive points, the midpoint's first hit confirms the segment stays on that layer.
// Supports: any mesh and orthonormal plane, loops of any length and spacing, loops through vertices and along
// edges (a crossing at a vertex is one point).
// Does not support: loops on back faces only (the first hit is what counts, whichever way it faces), projection
// along anything but the plane's forward direction. Misses are reported, never dropped: a loop point or a piece
// of a segment with no surface under it (off the panel, over a hole), and depth jumps between consecutive points
// (the loop passes behind another part, or over a fold's silhouette).
#pragma once

#include "tapeline/geometry/mesh/mesh.hpp"
#include "tapeline/geometry/mesh/visibility_index.hpp"

#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <span>
#include <string>
#include <vector>

namespace tapeline::geometry {

struct LoopProjectionOptions {
  double occlusion_tolerance_mm = 0.01;  // a point between two consecutive loop points whose first hit lies farther
                                         //   than this from the straight 3D segment between them is a depth jump
                                         //   (the on-surface bound), mm
  double edge_merge = 1e-12;             // crossings this close along a segment (fraction of it) are one point
};

struct ProjectionMiss {
  std::size_t segment = 0;  // loop segment (from point `segment` to the next)
  glm::dvec2 uv{0.0};       // where, mm on the plane
  std::string reason;       // "no surface under the loop (off the panel or over a hole)", "passes behind ..."
};

struct ProjectedLoop {
  std::vector<glm::dvec3> points;  // mm on the panel, closed (the first point is not repeated), in loop order
  std::vector<glm::dvec2> uv;      // the same points on the imaging plane, mm
  std::vector<int> faces;          // faces[i]: the face the piece from points[i] to points[i + 1] runs in (-1: a miss)
  std::size_t loop_points = 0;     // points of the input loop
  std::size_t edge_crossings = 0;  // points added where the loop crosses a mesh edge
  std::vector<ProjectionMiss> misses;
  double project_ms = 0.0;
};

// Projects the closed polygon `loop_uv` (mm on index.plane(), last point not repeated, at least 3 points).
// Errors: fewer than three points, non-finite points.
tl::expected<ProjectedLoop, std::string> project_loop(const PanelMesh& mesh, const VisibilityIndex& index,
                                                      std::span<const glm::dvec2> loop_uv,
                                                      const LoopProjectionOptions& options = {});

// The 3D point of the first surface hit through uv, if any.
std::optional<glm::dvec3> surface_point(const PanelMesh& mesh, const VisibilityIndex& index, glm::dvec2 uv);

}  // namespace tapeline::geometry
