// The two extraction paths behind extract_feature_curves (feature_curves.hpp describes both methods). Each
// appends its curves to `set` (already holding the mesh's median dihedral and path choice).
#pragma once

#include "face_tables.hpp"

namespace tapeline::geometry::feature_steps {

// CAD-like meshes: features are chains of mesh edges (bent-vertex rule, fillet sides by turn per width).
void extract_exact(const PanelMesh& mesh, const FaceTables& faces, const EdgeDihedrals& dihedrals,
                   const FeatureOptions& o, FeatureCurveSet& set);

// Noisy, irregular meshes: averaged normals, curved/flat borders, cross-section re-location.
void extract_scan(const PanelMesh& mesh, const FaceTables& faces, const FeatureOptions& o, FeatureCurveSet& set);

}  // namespace tapeline::geometry::feature_steps
