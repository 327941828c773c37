// Creases by dihedral angle, on any tessellation: an edge whose faces meet at a large dihedral angle is a
// crease, whatever its neighbours look like (the exact path's bent-vertex rule needs rows of flat faces beside a
// feature; a crease between two curved surfaces, at a polyhedral corner or on a coarse CAD export has none).
//   1. seeds: interior edges bending by at least crease_angle_deg (not on a noisy scan: noisy_scan below);
//   2. hysteresis: from each end of the seed set a chain continues, edge by edge, through the edge that turns
//      least from its direction (at most crease_turn_deg) among those bending by crease_continue_deg or more,
//      until it meets the set again or finds none — then across one edge bending less, where the set goes on
//      beyond it: a crease is not broken by an edge under the seed angle (nor by one under the continuation
//      angle), and a crease that fades out keeps its fading end;
//   3. chains split at junctions (a vertex with other than two crease edges: a polyhedral corner where three
//      creases meet, a T), never lost; spurs shorter than min_length_mm are pruned as on the exact path.
// The chains are the mesh's own vertices and edges (exact: never smoothed). Run by both paths; their curves come
// before the path's own ones when duplicates are merged, so a crease is typed sharp.
// Supports: non-manifold parts and deleted faces (their edges have no dihedral), holes, several components.
// Does not support: creases that do not run along mesh edges (a scan's crease zig-zags around the true line:
// the chain follows the mesh's edges within their length of it).
#pragma once

#include "face_tables.hpp"
#include "finish_curves.hpp"

#include <vector>

namespace tapeline::geometry::feature_steps {

struct CreaseEdges {
  std::vector<char> crease;  // per edge: 1 where a crease chain runs
  bool on = false;           // the step ran (not on a noisy scan, not switched off)
};

// A mesh whose dihedrals are noise: next to no interior edge flat to rounding (under kCadFlatShare of them; a
// CAD export, however coarse and curved, has its planes and triangulated quads), and most edges bending less than
// a crease (a polyhedron's edges are all creases, and none is flat).
constexpr double kCadFlatShare = 0.05;
bool noisy_scan(const EdgeDihedrals& dihedrals, const FeatureOptions& o);

// Steps 1 and 2: the crease edges; none on a noisy scan (there the section fit finds sharp lines between the
// vertices; a dihedral rule would follow the noise).
CreaseEdges crease_edges(const PanelMesh& mesh, const EdgeDihedrals& dihedrals, const FeatureOptions& o, bool noisy);

// Step 3: the chains of those edges, typed sharp, as raw curves (exact: no smoothing, merged first).
std::vector<RawCurve> crease_curves(const PanelMesh& mesh, const CreaseEdges& creases, const FeatureOptions& o);

}  // namespace tapeline::geometry::feature_steps
