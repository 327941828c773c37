// Polygonal mesh scissoring: the steps in order. See scissor.hpp for what is supported.
//
// Two phases, so a refused loop leaves the mesh untouched:
//  1. plan (read-only): validate the loop (finite, simple), find the visible face under its first point,
//     then walk each loop segment across the faces in projection, recording the embedded seam as a list of
//     locations — an existing vertex, a point on an original edge, or a point inside an original face —
//     with snapping, fold and occlusion checks;
//  2. apply: insert the points with OpenMesh's edge/face splits (always conformal), recover every seam
//     edge by flips inside its original triangle (Sloan), flip those triangles to constrained Delaunay,
//     flood-fill the inside and separate it along the seam by halfedge surgery (copies of the seam
//     vertices, a twin for each seam edge): O(seam), plus O(enclosed) to tag the faces.
// The steps, one file each: plan_loop (prepare and walk the loop), embed_loop (insert points, recover the
// seam, constrained Delaunay), refine_embedding (Steiner points), separate_region (flood fill and halfedge
// surgery); visibility_index, loop_file and move_region hold the rest of the public header.
#include "tapeline/geometry/scissor/scissor.hpp"

#include "embed_loop.hpp"
#include "plan_loop.hpp"
#include "separate_region.hpp"

#include <chrono>
#include <cmath>
#include <unordered_set>

namespace tapeline::geometry {

using scissor_steps::Embedding;
using scissor_steps::face_vertices;
using scissor_steps::FH;
using scissor_steps::HH;
using scissor_steps::plan_seam;
using scissor_steps::pos;
using scissor_steps::prepare_loop;
using scissor_steps::separate_region;
using scissor_steps::Separated;
using scissor_steps::VH;

namespace {

// The loop, checked against the options and the index, relative to the index's plane origin, prepared.
tl::expected<std::vector<glm::dvec2>, ScissorError> checked_loop(const VisibilityIndex& index, const Loop& loop,
                                                                 const ScissorOptions& opt) {
  if (opt.snap_fraction < 0 || opt.snap_fraction > 0.3)
    return tl::unexpected(ScissorError{"snap fraction must be within [0, 0.3]", -1});
  if (!(opt.snap_max_mm >= 0)) return tl::unexpected(ScissorError{"snap_max_mm must be a distance >= 0 mm", -1});
  if (!(opt.min_angle_deg >= 0 && opt.min_angle_deg < 30))
    return tl::unexpected(ScissorError{"min_angle_deg must be within [0, 30) degrees", -1});
  const auto& ip = index.plane();  // (the loop's plane is checked by scissor(): a right-handed twin here)
  if (glm::length(ip.forward - loop.plane.forward) > 1e-9 || glm::length(ip.right - loop.plane.right) > 1e-9 ||
      glm::length(ip.up - loop.plane.up) > 1e-9)
    return tl::unexpected(ScissorError{"the visibility index was built for another view than the loop's plane", -1});
  // Loop points relative to the index's plane origin.
  Loop local = loop;
  const glm::dvec2 shift = ip.to_plane(loop.plane.origin);
  for (auto& p : local.points) p += shift;
  return prepare_loop(local);
}

// Areas, counts and the sub-panel's boundary loops, after the cut (not timed).
void report_cut(const PanelMesh& mesh, int region, ScissorResult& R) {
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted()) continue;
    auto vs = face_vertices(mesh, f);
    const double a =
        0.5 * glm::length(glm::cross(pos(mesh, vs[1]) - pos(mesh, vs[0]), pos(mesh, vs[2]) - pos(mesh, vs[0])));
    if (mesh.region(f) == region) {
      R.area_subpanel += a;
      ++R.subpanel_faces;
    } else {
      R.area_panel += a;
      ++R.panel_faces;
    }
  }
  R.area_before = R.area_panel + R.area_subpanel;
  R.average_normal = region_normal(mesh, region);
  {
    std::unordered_set<int> verts, seen_he;
    size_t loops = 0;
    for (auto f : mesh.faces()) {
      if (mesh.status(f).deleted() || mesh.region(f) != region) continue;
      for (auto he : mesh.fh_range(f)) {
        verts.insert(mesh.to_vertex_handle(he).idx());
        const HH op = mesh.opposite_halfedge_handle(he);
        if (!mesh.is_boundary(op) || seen_he.count(op.idx())) continue;
        ++loops;
        HH c = op;
        size_t guard = 0;
        do {
          seen_he.insert(c.idx());
          c = mesh.next_halfedge_handle(c);
        } while (c != op && ++guard < mesh.n_halfedges());
      }
    }
    R.subpanel_vertices = verts.size();
    R.subpanel_boundary_loops = loops;
  }
}

}  // namespace

tl::expected<ScissorResult, ScissorError> scissor(PanelMesh& mesh, VisibilityIndex& index, const Loop& drawn,
                                                  const ScissorOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  auto lap = [last = t0]() mutable {  // milliseconds since the previous lap
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last).count();
    last = now;
    return ms;
  };
  // A left-handed frame cuts as its right-handed twin (the same points), with the index on the twin's plane.
  if (auto ok = check_plane(drawn.plane, {.allow_left_handed = true}); !ok)
    return tl::unexpected(ScissorError{ok.error(), -1});
  const Loop loop = right_handed_twin(drawn);
  if (is_left_handed(drawn.plane) && glm::length(index.plane().up - drawn.plane.up) <= 1e-9)
    index = VisibilityIndex(
        mesh, ImagingPlane{index.plane().origin, index.plane().right, -index.plane().up, index.plane().forward});
  ScissorResult R;
  R.faces_before = mesh.n_faces();
  R.vertices_before = mesh.n_vertices();
  auto pts = checked_loop(index, loop, opt);
  if (!pts) return tl::unexpected(pts.error());
  lap();

  // 1. Plan (read-only).
  auto plan = plan_seam(mesh, index, opt, *pts);
  if (!plan) return tl::unexpected(plan.error());
  R.largest_snap_mm = plan->largest_snap_mm;
  R.snapped_points = plan->snapped;
  R.tight_spots = plan->tight_spots;
  R.step_ms.plan = lap();

  // 2. Apply: points, seam edges, Delaunay, refinement.
  Embedding embedding(mesh, index.plane(), opt);
  std::vector<VH> seam = embedding.insert_points(plan->locations);
  R.new_vertices = mesh.n_vertices() - R.vertices_before;
  R.step_ms.insert = lap();
  if (auto ok = embedding.recover_seam(seam); !ok) return tl::unexpected(ok.error());
  R.step_ms.recover = lap();
  embedding.make_delaunay();
  R.step_ms.delaunay = lap();
  R.steiner_points = embedding.refine(seam);
  const auto angles = embedding.angle_stats(opt.min_angle_deg);
  R.smallest_new_angle_deg = angles.smallest_deg;
  R.faces_under_bound = angles.under_bound;
  if (R.faces_under_bound > 0) R.faces_in_thin_originals = embedding.thin_originals(opt.min_angle_deg, R.tight_spots);
  R.step_ms.refine = lap();

  // 3. Separate the inside, then the index and normals.
  const Separated separated = separate_region(mesh, seam, embedding.constrained());
  R.step_ms.separate = lap();
  embedding.finish(index, seam, separated.copies);
  R.step_ms.finish = lap();
  const int region = separated.region;
  R.subpanel_region = region;
  R.loop_vertices = seam.size();
  R.seam = seam;
  R.cut_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  report_cut(mesh, region, R);
  return R;
}

}  // namespace tapeline::geometry
