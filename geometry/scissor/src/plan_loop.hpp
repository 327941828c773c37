// Planning a cut, read-only: the loop validated (finite, simple, counter-clockwise) and walked across the
// visible layer's faces in projection, every crossing of a mesh edge, corner inside a face and pass through a
// vertex recorded as a Location on the original mesh, with snapping (within snap_fraction of the local edge
// length, never beyond snap_max_mm from the drawn loop nor a quarter of the loop's own spacing; within rounding,
// kRoundingSnapRelative, a point is on the vertex or edge anyway), fold and occlusion checks; then the tight
// spots (tight_spots.cpp). The seam must come out a simple polygon: where snapping made it cross or touch itself
// (a thin band, an acute corner beside a crossing, a loop point snapped onto an edge the loop crosses again), the
// segments there are planned again unsnapped. A refused loop never reaches the mesh.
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
  size_t snapped = 0;                                 // loop points / crossings moved onto an existing vertex or edge
  std::vector<ScissorResult::TightSpot> tight_spots;  // left tight after snapping
};

// pts: prepare_loop's points, relative to the index's plane origin.
// Where the seam meets a mesh edge it crosses or passes through, or turns, at under opt.min_angle_deg: crossings
// there move onto an end of their edge within opt.snap_max_mm (and a quarter of the seam's spacing there) when
// that widens the angle; the spots left tight are returned. `loop`: the prepared loop (n points); `exact`: n flags,
// one per loop segment, set where nothing may snap; `seam`: a closed seam plan on it, in loop order.
std::vector<ScissorResult::TightSpot> settle_tight_spots(const PanelMesh& mesh, const ImagingPlane& plane,
                                                         const ScissorOptions& opt, const std::vector<glm::dvec2>& loop,
                                                         const std::vector<char>& exact, std::vector<Location>& seam,
                                                         double& largest_snap, size_t& snapped);

tl::expected<SeamPlan, ScissorError> plan_seam(const PanelMesh& mesh, const VisibilityIndex& index,
                                               const ScissorOptions& opt, const std::vector<glm::dvec2>& pts);

}  // namespace tapeline::geometry::scissor_steps
