// Separating the inside of an embedded seam: flood fill from the left of the seam (the loop runs counter-
// clockwise on the plane) into a new region, then halfedge surgery along the seam, O(seam): each seam vertex
// gets a copy for the inside (the same position, bit for bit), each seam edge a new twin for the outside.
// Supports: seams enclosing holes (the sub-panel keeps them). Does not support: seams that are not closed
// chains of existing edges (recover_seam makes them so).
#pragma once

#include "scissor_common.hpp"

#include <unordered_set>

namespace tapeline::geometry::scissor_steps {

struct Separated {
  int region = 0;          // the sub-panel's region id
  std::vector<VH> copies;  // copies[k]: the sub-panel's copy of seam[k]
};

// constrained: the seam's edges (the flood fill stops at them).
Separated separate_region(PanelMesh& mesh, const std::vector<VH>& seam, const std::unordered_set<int>& constrained);

}  // namespace tapeline::geometry::scissor_steps
