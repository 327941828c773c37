// Triangle soups before they become a PanelMesh: the validation report's counts (degenerate, duplicate and
// non-finite faces and vertices, non-manifold edges and vertices, orientation conflicts) and the repair
// (weld, drop degenerate / duplicate / non-finite faces, orient consistently). Internal to geometry/mesh.
// Supports: any soup whose indices are in range (build_mesh checks). Does not support: repairing holes or
// self-intersections (reported by neither).
#pragma once

#include "tapeline/geometry/mesh/mesh_io.hpp"

namespace tapeline::geometry::mesh_steps {

void analyze_soup(const TriangleSoup& s, MeshReport& r);
// Non-manifold edges and orientation conflicts of the soup's faces.
void analyze_soup_edges(const TriangleSoup& s, MeshReport& r);
void repair_soup(TriangleSoup& s, const LoadOptions& opt, MeshReport& r);
// Counts of the built mesh (components, boundary loops) and the report's warnings.
void finish_report(const PanelMesh& mesh, MeshReport& r);

}  // namespace tapeline::geometry::mesh_steps
