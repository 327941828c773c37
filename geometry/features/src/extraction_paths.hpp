// The two extraction paths behind extract_feature_curves (feature_curves.hpp describes both methods). Each
// appends its curves to `set` (already holding the mesh's median dihedral and path choice).
#pragma once

#include "crease_chains.hpp"
#include "face_tables.hpp"

namespace tapeline::geometry::feature_steps {

// CAD-like meshes: features are chains of mesh edges (bent-vertex rule, fillet sides by turn per width).
// Edges in `creases` are the crease step's (crease_chains.hpp): no fillet boundaries.
void extract_exact(const PanelMesh& mesh, const FaceTables& faces, const EdgeDihedrals& dihedrals,
                   const CreaseEdges& creases, const FeatureOptions& o, FeatureCurveSet& set);

// Noisy, irregular meshes: averaged normals, curved/flat borders, cross-section re-location.
// The crease step's curves join the clean-up (merged first: a crease is typed sharp).
// Where the crease step ran (creases.on), the sharp lines are its own: the section fit's are dropped; where it did
// not, the section fit's sharp lines no bent edge bears out are (sharp_support.hpp).
void extract_scan(const PanelMesh& mesh, const FaceTables& faces, const CreaseEdges& creases, const FeatureOptions& o,
                  FeatureCurveSet& set);

}  // namespace tapeline::geometry::feature_steps
