// Sharp lines the mesh bears out (scan path on a noisy mesh): the cross-section fit reads a turn narrower than a
// few edges as a sharp line, and on a coarse remeshed free-form surface a fillet or a saddle three facets across
// reads so too, with no edge near the line bent like a crease (CGAL's ALSTOM_TEST4: 96 mm of such lines, none
// within 0.9 mm of an edge bending 10 degrees; a 320-face sphere: 453 mm). A sharp line is kept where, along enough
// of its length, an edge within reach of it bends by sharp_support_deg: a crease on a scan, however noisy, bends the
// faces it cuts through. Chosen on CGAL's whole folder (off-crease sharp length against crease recall; of its 28 CAD
// meshes only ALSTOM_TEST4 and mech-holes-shark are taken for noisy, the rest run the crease step instead) and
// checked on the generator's scans.
// The search is local: from the face nearest each segment's midpoint, through face neighbours, the faces that can
// have an edge within reach.
// Supports: any tessellation, boundary and non-manifold edges (no neighbour across: never support), closed curves.
// Does not support: a crease the section fit found where the mesh is smoothed flat (a scan denoised across its
// creases): its line goes.
#pragma once

#include "finish_curves.hpp"
#include "scan_tables.hpp"

#include <vector>

namespace tapeline::geometry::feature_steps {

// Drops the sharp curves of `curves` that less than o.sharp_support_share of whose length lies within
// o.sharp_support_edges × s.median_edge of an edge between two live faces bending by o.sharp_support_deg or more;
// other types are left as they are.
void drop_unsupported_sharps(const PanelMesh& mesh, const FaceTables& faces, const ScanTables& s,
                             const ClosestPointIndex& closest, const FeatureOptions& o, std::vector<RawCurve>& curves);

}  // namespace tapeline::geometry::feature_steps
