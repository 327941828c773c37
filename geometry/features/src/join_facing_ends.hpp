// Curve pieces whose ends face each other across a short gap, joined (the exact path's fillet boundaries): the
// bent-vertex rule decides edge by edge, and along a boundary between two curved surfaces, or where a facet's
// vertex bends a little on the flat side, it misses an edge or two of a boundary (CGAL's fandisk: 64 pieces, median
// 38 mm, most gaps one to three of its ~20 mm edges).
// Supports: open pieces in any order and direction, joins into longer pieces or closed loops, several pieces ending
// near one point (the nearest facing pair joins first, each end at most once). Does not support: gaps that turn
// (the two ends must point at each other within kFacingDeg): a gap across a corner stays.
#pragma once

#include "finish_curves.hpp"

#include <vector>

namespace tapeline::geometry::feature_steps {

// Joins the open curves of `pieces` (all of one type) whose ends lie within max_gap_mm and point at each other:
// each end's direction over span_mm of its piece. Closed pieces and unjoined ones are returned as they were.
std::vector<RawCurve> join_facing_ends(std::vector<RawCurve> pieces, double max_gap_mm, double span_mm);

}  // namespace tapeline::geometry::feature_steps
