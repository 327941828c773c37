// Fillet boundaries on an exact mesh whose tessellation does not follow its features (the exact path,
// feature_curves.hpp): a CAD export remeshed, or tessellated without rows along its fillets. The bent-vertex rule
// still tells the fillet's faces from the flat ones, but the boundary between them zig-zags across the faces the
// tangent line cuts (up to an edge off the line: 5.7 mm on the generator's 60k-face panel). There each chain point
// is re-located by the scan path's cross-section fit (cross_section.hpp): the fillet's tangent point from its
// section, its far boundary from the far side, the next fillet's start across a plateau.
// Supports: any tessellation, exact or slightly noisy positions. Does not support: creases the crease step misses
// (under crease_angle_deg, or bevelled by the faces across them: the generator's 25° knee on its irregular panel);
// fillets two facets across, which the crease step reads as creases.
#pragma once

#include "chains.hpp"
#include "face_tables.hpp"
#include "finish_curves.hpp"

#include <vector>

namespace tapeline::geometry::feature_steps {

// Whether the exact path's fillet boundary chains zig-zag (their median turn per vertex is kZigZagDeg or more over
// at least kZigZagVertices chain vertices): the tessellation does not follow the fillets.
bool chains_zig_zag(const std::vector<Chain>& chains);

// The chains (with frames: into_curved and normal per point) re-located on the surface's cross-sections, as raw
// curves: fillet boundaries, the far boundaries and plateau crossings (the section fit's sharp readings dropped).
std::vector<RawCurve> refine_exact_fillet_boundaries(const PanelMesh& mesh, const FaceTables& faces,
                                                     const std::vector<Chain>& chains, const FeatureOptions& o);

}  // namespace tapeline::geometry::feature_steps
