// Planning a cut, read-only: the loop validated (finite, simple, counter-clockwise) and walked across the
// visible layer's faces in projection, every crossing of a mesh edge, corner inside a face and pass through a
// vertex recorded as a Location on the original mesh, with snapping (within snap_fraction of the local edge
// length, never beyond a quarter of the loop's own spacing), fold and occlusion checks. A refused loop never
// reaches the mesh.
// Supports: loops through vertices and along edges, tangential touches, many points inside one face. Does not
// support: loops leaving the panel, crossing holes, folds or passing behind another part (refused, named).
#pragma once

#include "scissor_common.hpp"

#include <tl/expected.hpp>

#include <optional>

namespace tapeline::geometry::scissor_steps {

// Validates and normalises the loop: finite, no repeated points, at least 3, simple, counter-clockwise.
tl::expected<std::vector<glm::dvec2>, ScissorError> prepare_loop(const Loop& loop);

// The planned seam: its locations in loop order, and how far snapping moved it.
struct SeamPlan {
  std::vector<Location> locations;
  double largest_snap_mm = 0.0;
  size_t snapped = 0;  // loop points / crossings moved onto an existing vertex or edge
};

// pts: prepare_loop's points, relative to the index's plane origin.
tl::expected<SeamPlan, ScissorError> plan_seam(const PanelMesh& mesh, const VisibilityIndex& index,
                                               const ScissorOptions& opt, const std::vector<glm::dvec2>& pts);

}  // namespace tapeline::geometry::scissor_steps
