// Feature curves of a panel: sharp lines, fillet boundaries and the outline (hole rims included), extracted
// from a mesh, or imported from CAD; and their projection onto the imaging plane.
//
// Creases, on both paths and any tessellation (not on a noisy scan: most edges bending a little, next to none
// exactly flat): an edge whose dihedral angle exceeds crease_angle_deg is a crease, whatever its neighbours; chains
// continue through edges over crease_continue_deg and across one weaker edge (hysteresis), go straight through
// junctions (the least-turning edge, within crease_turn_deg; the others start their own chains), and are the
// mesh's own edges (never smoothed). They are typed sharp and merged before the path's own curves; pieces of a
// crease network are kept however short (a zig-zag crease's side edges). On the scan path, where the crease step
// ran, the section fit's sharp lines are dropped (on a coarse CAD export they are averaged facets); where it did not
// (a noisy mesh), those with too few edges bending by sharp_support_deg beside them (a coarse remeshed surface's
// fillets and saddles a few facets across read as sharp lines; a crease bends the faces it cuts through).
// Extraction of the scan path (scale-aware, so a noisy flat scan does not produce features):
//   1. face normals averaged over `normal_radius_mm` (geodesic, through neighbouring faces);
//   2. curvature across every edge from those normals; faces bending tighter than `max_radius_mm` are
//      "curved"; the borders between curved and flat faces, and the mesh boundary, are chained;
//   3. every border point is re-located on the surface's cross-section: the profile of sin θ (θ the face
//      normal's angle from the flat side's, which grows as r sin θ = s across a circular fillet) across
//      the border is fitted by flat–ramp–flat (least squares, binned), whose breakpoints are the
//      fillet's two boundaries. The section is taken across the feature's axis (flat normal × far-side
//      normal), not across the border's zig-zag; a narrow ramp is checked for a crease by fitting the two
//      sides' lines in positions (their intersection is the sharp line); ramps of a fillet wider than
//      `max_fillet_radius_mm` are dropped; the ramp's far end, re-fitted from its own side, gives the
//      fillet's other boundary even where no border runs there (a narrow wall or flat between fillets);
//      from there the fit looks on across the flat beyond (`cross_plateaus`) for the next fillet's start,
//      which no border marks where the curved class covers a whole plateau. The breakpoint on the
//      border's side is sought up to two of the local faces in (a steep wall's long faces start the
//      curved class early). This puts curves between mesh vertices on irregular, noisy scans. Steps 1
//      and 3 run on `threads` threads; the result does not depend on their number;
//   4. chains are split at corners and junctions, fragments shorter than `min_length_mm` dropped, gaps up
//      to `bridge_gap_mm` bridged, duplicates (both borders of a sharp line) merged; points are smoothed
//      along the curve and projected back onto the mesh.
// Exact path (CAD-like meshes, where flat is exactly flat and features run along mesh edges; the crease step's
// edges are taken before it): a vertex is
// bent when a face normal around it leaves its mean by bend_angle_deg; an edge kinked by that angle whose
// own vertices bend by half of it (a tangent vertex sees half the first strip's turn) is a crease when
// neither opposite vertex is bent, a fillet boundary when one is (and the other is flat; where the other
// bends by half the angle, a tangent vertex itself, only if the jump below holds). When both are (a fillet
// meeting a wall that curves along it, as a cone does in a rounded corner, or a wall one face wide), the
// side whose normals turn more across the edge, per width of its face, is the fillet if it turns
// `curvature_jump` times more than the other (or per face width, where the other side's face is flat
// beside itself: a straight wall one face wide). A crease's kink must stand out from its surroundings and bend
// by kink_min_deg, and a
// fillet side bend tighter than `max_fillet_radius_mm` (a finely faceted cone's ray edges kink by a degree).
// Spurs shorter than min_length_mm are pruned before chaining; fillet boundary pieces whose ends face each other
// across a gap of bridge_gap_mm or bridge_gap_edges median edges join. Where the fillet boundary chains zig-zag (median
// turn per vertex 15° or more: a tessellation without rows along the fillets, as a remeshed export), they are
// re-located across the fillets by the scan path's section fit (step 3 above; its sharp readings dropped). The
// per-face and per-edge passes run on `threads` threads; the result does not depend on their number.
// Supports: any triangle mesh (non-manifold parts, holes, several components); no features at all (an
// empty set); single triangles.
// Does not support: classification of convex vs concave (not needed for snapping); on the exact path, fillets
// whose strips turn less than twice bend_angle_deg (1 degree: an R 25 fillet in strips under 0.44 mm; lower
// bend_angle_deg for such exports); on the scan path, fillets
// only one or two faces across (a 60k-face panel's R 4-12 mm fillets at 5.7 mm edges: the mesh's chords
// leave a fifth of the true boundaries farther than 0.5 mm from any mesh point), the far boundary of a
// fillet whose far flat is under 1 mm wide, and two fillets in one cross-section window (their plateau
// seen from a border: one flat-ramp-flat fits them badly).
#pragma once

#include "tapeline/geometry/core/imaging_plane.hpp"
#include "tapeline/geometry/mesh/mesh.hpp"

#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <memory>
#include <string>
#include <vector>

namespace tapeline::geometry {

enum class FeatureCurveType { sharp, fillet_boundary, outline, imported };
const char* to_string(FeatureCurveType t);

struct FeatureCurve {
  int id = 0;
  FeatureCurveType type = FeatureCurveType::sharp;
  bool closed = false;
  std::vector<glm::dvec3> points;  // mm, on the mesh; closed curves do not repeat the first point
  double length_mm = 0.0;
  double fillet_radius_mm = 0.0;  // fillet boundaries: the radius the cross-section fit found, mm
};

struct FeatureCurveSet {
  std::vector<FeatureCurve> curves;
  bool exact_mesh = false;           // the CAD-like path ran (features on mesh edges)
  double median_dihedral_deg = 0.0;  // of the interior edges (an even sample of 4,096), degrees: ~0 on CAD
                                     //   meshes, the noise level on scans
  double extract_ms = 0.0;           // time taken
  double normal_radius_mm = 0.0;     // the scan path's averaging radius, mm (0: the exact path averages nothing)
};

enum class FeatureMode {
  automatic,  // exact when the median dihedral angle is below exact_median_dihedral_deg, else scan
  exact,      // CAD-like mesh: flat is exactly flat, features are chains of mesh edges
  scan,       // noisy/irregular mesh: scale-aware normals and cross-section re-location
};

struct FeatureOptions {
  FeatureMode mode = FeatureMode::automatic;
  double exact_median_dihedral_deg = 0.5;  // median dihedral below this: a CAD-like mesh, degrees
  double bend_angle_deg = 0.5;         // exact path: a face normal this far from its vertex's mean bends it, degrees
  double curvature_jump = 8.0;         // exact path: where both sides of an edge bend, a fillet side turns across
                                       //   the edge at least this many times more than the other side; a crease's
                                       //   kink is this many times its surroundings' bending
  double normal_radius_mm = 4.0;       // scan path: normal averaging radius, mm — the smallest fillet radius of
                                       //   interest (averaging wider blurs it, much narrower keeps the noise);
                                       //   0 = 1.2 × the median edge length
  double max_radius_mm = 80.0;         // surfaces bending tighter than this radius are features, mm
  double max_fillet_radius_mm = 30.0;  // a bend gentler than a fillet of this radius (a scan's cross-section
                                       //   ramp wider than it; a CAD mesh's facets turning less per width) is a
                                       //   design surface's (a cone wall in a rounded corner), not a feature, mm
                                       //   — the largest fillet of interest (the bundled design's is 25 mm)
  double far_agreement_mm = 1.0;       // scan path: a fillet's far boundary found from across the fillet counts
                                       //   when a fit from its own side lands within this of it, mm
  bool cross_plateaus = true;          // scan path: from a fillet's far boundary, look on across the flat beyond it
                                       //   for the next fillet's boundary (a plateau the curved class covers)
  double tangent_span_factor = 2.0;    // scan path: a border's direction is taken over ± this many normal
                                       //   radii of it (its mesh edges zig-zag)
  double spike_mm = 0.5;               // scan path: a refined point farther than this off the line through its
                                       //   neighbours (2 points either side) is dropped, mm — the match
                                       //   tolerance: a point that far off is not on the curve
  double min_region_mm2 = 100.0;       // scan path: curved patches (and flat holes in them) smaller than this
                                       //   are noise (a 90° band of a 4 mm fillet along 2 × min_length), mm²
  double crease_angle_deg = 30.0;      // both paths: an edge whose faces meet at a dihedral angle above this is a
                                       //   crease, whatever its neighbours (seed of a sharp curve), degrees; 180: off
  double crease_continue_deg = 25.0;   // a crease chain continues through edges bending at least this much
                                       //   (hysteresis), and across one edge that bends less where the chain
                                       //   goes on beyond it (one weaker edge does not break it), degrees
  double crease_turn_deg = 60.0;       // ... and turning at most this much from the chain's direction, degrees
  double kink_min_deg = 15.0;          // exact path: a kink standing out from flat surroundings is a crease when
                                       //   it bends at least this much (the bundled design's knee: 25°); gentler
                                       //   kinks are the facets of a coarsely tessellated curved surface, degrees
  double sharp_width_mm = 0.6;         // a cross-section ramp narrower than this is a sharp line, mm
  double sharp_support_deg = 15.0;     // scan path, noisy meshes: an edge bending at least this bears out a sharp
                                       //   line near it (a crease bends the faces it cuts through; a coarse
                                       //   sphere's facets bend by 12), degrees
  double sharp_support_edges = 0.5;    // ... within this many median edge lengths of the line (relative to the
                                       //   mesh: the line cuts through faces, their edges lie about that far off)
  double sharp_support_share = 0.5;    // a sharp line with less of its length borne out is dropped (a coarse
                                       //   fillet or saddle a few facets across, read as sharp); 0: keep all
  double profile_half_width_mm = 0.0;  // cross-section window each side, mm; 0 = 4 × normal_radius_mm
  double profile_bin_mm = 0.25;        // cross-section profile bin, mm
  double min_length_mm = 8.0;          // shorter curves are dropped, mm
  double bridge_gap_mm = 3.0;          // chain ends closer than this (and pointing at each other) join: the scan
                                       //   path's far boundaries and plateau crossings, the exact path's fillet
                                       //   boundary pieces, mm
  double bridge_gap_edges = 2.0;       // exact path: ... or this many median edge lengths (relative to the mesh),
                                       //   whichever is more
  double merge_distance_mm = 0.5;      // curves running within this of each other are one curve, mm
  double corner_angle_deg = 50.0;      // chains split where they turn more than this within `corner_span_mm`
  double corner_span_mm = 3.0;         // mm
  double point_spacing_mm = 1.0;       // output point spacing, mm
  int fit_stride = 4;                  // scan path: every this many border points (rounded down to a power of two)
                                       //   are fitted first; the points between are halved down to single steps,
                                       //   each taken midway between its two neighbours where they and the next
                                       //   ones out run straight (within 0.25 mm) and agree in kind, else fitted
                                       //   too. 1: every point fitted
  int smoothing_iterations = 2;        // along-curve smoothing passes (points re-projected onto the mesh)
  bool refine = true;                  // step 3 (off: curves follow mesh edges, for comparison)
  int threads = 0;                     // threads for the per-face and per-edge passes and the scan fits; 0 = one per
                                       //   hardware thread (the result is the same for any number)
};

// Errors: a mesh with no faces, or non-finite vertices.
tl::expected<FeatureCurveSet, std::string> extract_feature_curves(const PanelMesh& mesh,
                                                                  const FeatureOptions& options = {});

// Curves file (the schema `tapeline features` writes and the import reads):
// { "units": "mm", "curves": [ { "id": n, "type": "sharp" | "fillet_boundary" | "outline" | "imported",
//   "closed": bool, "points": [[x, y, z], ...] } ] }
std::string feature_curves_json(const FeatureCurveSet& set);

struct ImportOptions {
  double snap_tolerance_mm = 1.0;  // points farther than this from the mesh are reported, mm
};

struct ImportReport {
  FeatureCurveSet set;  // the curves, snapped onto the mesh (type imported unless the file says)
  std::size_t points = 0;
  std::size_t far_points = 0;         // points farther than snap_tolerance_mm from the mesh
  double max_distance_mm = 0.0;       // largest snap distance
  std::vector<std::string> warnings;  // one per curve with far points: "curve 3: 12 of 200 points farther than ..."
};

// Imports curves exported from CAD: the JSON schema above, or an OBJ file's polylines (`l` elements over
// its `v` vertices). Points are snapped to the closest point of the mesh. Errors name the file and line.
tl::expected<ImportReport, std::string> import_feature_curves(const std::string& path, const PanelMesh& mesh,
                                                              const ImportOptions& options = {});

// Reads a curves file (the JSON schema above, or OBJ polylines) as it is, without a mesh to snap to. Curve ids are
// the file's "id" fields (JSON; the index where absent) or the polyline's index (OBJ).
tl::expected<FeatureCurveSet, std::string> read_feature_curves(const std::string& path);

// Closest point of the mesh (brute force over a face grid built once); for import and tests.
class ClosestPointIndex {
 public:
  explicit ClosestPointIndex(const PanelMesh& mesh);
  ~ClosestPointIndex();
  ClosestPointIndex(ClosestPointIndex&&) noexcept;
  ClosestPointIndex& operator=(ClosestPointIndex&&) noexcept;
  struct Hit {
    glm::dvec3 point{0.0};
    double distance_mm = 0.0;
    int face = -1;
  };
  [[nodiscard]] Hit closest(const glm::dvec3& p) const;
  struct Impl;

 private:
  std::unique_ptr<Impl> m_impl;
};

// A curve on the imaging plane, with the way back to the surface: uv[i] is points3d[i] projected.
struct ProjectedCurve {
  int id = 0;
  FeatureCurveType type = FeatureCurveType::sharp;
  bool closed = false;
  std::vector<glm::dvec2> uv;        // mm on the plane
  std::vector<glm::dvec3> points3d;  // mm, the curve's own points
  std::vector<double> depth_mm;      // along the view direction, for occlusion decisions
  // The 3D point at arc-length parameter t in [0, 1] of the 2D curve (linear between samples).
  [[nodiscard]] glm::dvec3 lift(double t) const;
  // The 3D point of the 2D curve nearest to uv (what a snapped stroke point maps back to).
  [[nodiscard]] glm::dvec3 lift_nearest(glm::dvec2 uv) const;
};

std::vector<ProjectedCurve> project_curves(const FeatureCurveSet& set, const ImagingPlane& plane);

}  // namespace tapeline::geometry
