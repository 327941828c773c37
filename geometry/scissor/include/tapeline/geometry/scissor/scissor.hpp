// Polygonal mesh scissoring (Song & Shimada 2009, §4): embed a closed loop drawn on the imaging plane into
// the visible layer of the panel, cut out the faces inside it as a sub-panel, move it out.
//
// Supports: any loop that is a simple polygon on the imaging plane and lies on one connected, front-facing
// visible layer: crossings of mesh edges (edge splits), corners inside faces (face splits), loops through
// existing vertices and along existing edges, tangential touches, many loop points inside one triangle.
// Crossings within `snap_fraction` of the local edge length of an existing vertex, and corners that close to an
// edge or vertex, snap to it, never further than `snap_max_mm` from the drawn loop nor a quarter of the loop's own
// point spacing; so does a crossing where the loop meets a mesh edge at under `min_angle_deg` and an end of that
// edge is within the cap. Original vertices never move; seam vertices are otherwise exactly on the loop. Where that
// cannot help (a loop crossing an edge at a very shallow angle far from its ends, a loop corner sharper than the
// bound), the seam stays exact and the result names the spot (tight_spots) and counts the faces under the bound
// (faces_under_bound): never a silent sliver, never a silent detour. Seam edges are recovered by flips, re-triangulated
// faces are made constrained-Delaunay and refined (Steiner points inside original faces, on their planes, or at
// midpoints of seam/original edges), so the surface is unchanged. The refinement does not yet reach min_angle_deg
// everywhere the loop would allow (faces_under_bound counts what it leaves). Separation is halfedge surgery along the
// seam: cost follows the seam and the enclosed faces, not the mesh. Refuses, leaving the mesh exactly as it was:
// self-intersecting loops, loops leaving the panel or crossing a hole or the outline, loops crossing a fold or passing
// behind another part of the panel. Does not support: clipping a loop at the panel boundary (refused instead), loops
// over back-facing faces, loops touching the outline or a hole.
#pragma once

#include "tapeline/geometry/core/imaging_plane.hpp"
#include "tapeline/geometry/mesh/mesh.hpp"
#include "tapeline/geometry/mesh/visibility_index.hpp"

#include <tl/expected.hpp>

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace tapeline::geometry {

struct Loop {
  ImagingPlane plane;              // the view the loop was drawn in
  std::vector<glm::dvec2> points;  // mm on the plane, closed polygon (last point not repeated), any orientation
};

// The same loop in a right-handed frame: a left-handed plane (right × up = +forward) with up negated and every
// point's v negated (origin + u·right + v·up is unchanged); a right-handed loop as it is.
[[nodiscard]] Loop right_handed_twin(const Loop& loop);

// Reads the loop file: { "units": "mm", "plane": { origin, right, up, forward }, "points": [[u, v], ...] }. A
// left-handed frame is accepted and read as its right-handed twin (right_handed_twin); frames that are not
// orthonormal are refused.
tl::expected<Loop, std::string> read_loop_json(const std::string& path);
tl::expected<Loop, std::string> parse_loop_json(const std::string& text, const std::string& name = "<loop>");
// The loop file's text (doubles written so that they read back bit for bit).
std::string loop_to_json(const Loop& loop);

struct ScissorOptions {
  double min_angle_deg = 1.0;   // no face created or changed under this angle where the loop allows, degrees
  double snap_fraction = 0.05;  // snap to a vertex/edge closer than this × the local edge length (0.0202: only
                                // where a piece's opposite angle would be under 1° in a regular triangle — the seam
                                // then needs ~9× the Steiner points on the 1M bench, for at most 0.05 mm)
  double snap_max_mm = 0.05;    // and never further than this from the drawn loop (on the plane), mm; 0 = never
                                // snap, infinity = no cap (the rule before issue 18)
  double occlusion_tolerance_mm = 0.05;  // the walked surface may be this far behind the first hit (mm)
  bool make_delaunay = true;             // flip re-triangulated faces to constrained Delaunay
  // Refine (Steiner points) triangles with a smaller angle, degrees; 0 = off. 7 (7× the quality bound above), not
  // the 10 before: on the 60k glove-box bench 10 needs 173 points (1.6 ms), 7 needs 102 (1.36 ms); most of them
  // split original edges in graded shells around grid vertices the exact seam passes within a few tenths of a mm.
  double refine_min_angle_deg = 7.0;
  size_t max_steiner_per_seam_vertex = 8;  // refinement budget, relative to the seam length
};

struct ScissorResult {
  int subpanel_region = 0;  // region id given to the cut-out faces
  size_t faces_before = 0, vertices_before = 0;
  size_t panel_faces = 0, subpanel_faces = 0;  // non-deleted, after the cut
  size_t panel_vertices = 0, subpanel_vertices = 0;
  double area_before = 0.0, area_panel = 0.0, area_subpanel = 0.0;  // mm²
  glm::dvec3 average_normal{0.0};                                   // area-weighted, unit, of the sub-panel
  double smallest_new_angle_deg = 180.0;                            // over every face created or changed
  size_t faces_under_bound = 0;  // faces created or changed under min_angle_deg: kept, their causes in tight_spots
  size_t faces_in_thin_originals = 0;  // of those, pieces of mesh faces that were already under min_angle_deg
  // Where the drawn loop meets a mesh edge (or turns) at under min_angle_deg and snapping within snap_max_mm could
  // not avoid it, or where a face the cut changed was already under the bound in the mesh: a face under the bound
  // may form there.
  struct TightSpot {
    glm::dvec2 uv{0.0};      // mm on the loop's plane (a thin original face: its centroid)
    double angle_deg = 0.0;  // the angle between the loop and the edge, the loop's corner angle, or the face's own
    int loop_point = 0;      // the loop segment it is on; -1 for a thin original face
  };
  std::vector<TightSpot> tight_spots;
  double largest_snap_mm = 0.0;  // how far the embedded loop strays from the drawn one (≤ snap_max_mm)
  size_t snapped_points = 0;     // crossings / loop points moved onto an existing vertex
  size_t loop_vertices = 0;      // vertices of the embedded seam
  size_t new_vertices = 0;       // on the seam (loop crossings and corners)
  size_t steiner_points = 0;     // quality points: inside original faces, or seam midpoints
  size_t subpanel_boundary_loops = 0;
  double cut_ms = 0.0;  // time in scissor(), milliseconds
  struct StepTimes {    // cut_ms by step, milliseconds (the rest: checks, the frame)
    double plan = 0, insert = 0, recover = 0, delaunay = 0, refine = 0, separate = 0, finish = 0;
  } step_ms;
  std::vector<PanelMesh::VertexHandle> seam;  // the panel-side seam vertices, in loop order
};

struct ScissorError {
  std::string message;  // one line a person can act on
  int loop_point = -1;  // first offending loop point (or segment start), -1 if none
};

// Embeds `loop` into the visible layer of `mesh` and separates the faces inside it into a new region on
// their own copies of the seam vertices (same positions, bit for bit). On error the mesh is unchanged. A loop in a
// left-handed frame cuts as its right-handed twin: an index built on the loop's own (left-handed) plane is rebuilt
// on the twin's (one index build), so it cuts exactly the faces the twin cuts.
tl::expected<ScissorResult, ScissorError> scissor(PanelMesh& mesh, VisibilityIndex& index, const Loop& loop,
                                                  const ScissorOptions& options = {});

// Adds `offset` (mm) to every vertex used only by faces of `region`; returns how many moved. Applying
// -offset afterwards restores the positions exactly when the offsets are exactly representable sums;
// use move_region_back() for a bit-exact return.
struct RegionMove {
  int region = 0;
  std::vector<std::pair<PanelMesh::VertexHandle, OpenMesh::Vec3d>> original;  // to undo bit-exactly
};
RegionMove move_region(PanelMesh& mesh, VisibilityIndex* index, int region, const glm::dvec3& offset);
void move_region_back(PanelMesh& mesh, VisibilityIndex* index, const RegionMove& move);

// Area of the faces of `region` projected onto the plane (their shadow along the view), mm² — for a sub-panel on
// one visible layer, the area its loop encloses.
double region_projected_area(const PanelMesh& mesh, int region, const ImagingPlane& plane);

// Area-weighted average unit normal of the faces of `region`.
glm::dvec3 region_normal(const PanelMesh& mesh, int region);
// Faces of one region (or all other regions) as a separate mesh, vertices copied.
PanelMesh extract_region(const PanelMesh& mesh, int region, bool invert = false);

}  // namespace tapeline::geometry
