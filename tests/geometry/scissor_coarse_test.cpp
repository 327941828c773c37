// Scissoring on coarse meshes this project did not make (issue 18): CGAL's fandisk, elephant and anchor_dense
// (Debian libcgal-demo), each scaled to 300 mm across, and the bundled panel, cut along circles, rounded
// rectangles and long winding loops placed at random (fixed seed) on faces facing views from 14 directions. Every
// loop the scissor accepts must keep the seam on the drawn loop (within max(1e-5 × perimeter, snap_max_mm)), never
// snap further than snap_max_mm, keep the invariants of every cut (cut_checks.hpp), and leave no face under 1° that
// is neither at a tight spot the result names nor inside a face the mesh already had under 1° (issue 18: "no face
// under 1° unless reported as unavoidable").
#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/geometry/scissor/scissor.hpp"

#include "cut_checks.hpp"
#include "rounded_rectangle.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

namespace tapeline::geometry {
namespace {

namespace fs = std::filesystem;
using namespace cut_checks;

constexpr double kAcrossMm = 300.0;         // CGAL meshes scaled to an instrument-panel part's size
constexpr double kSeamOnLoopShare = 1e-5;   // the bound: seam-to-loop ≤ max(this × perimeter, snap_max_mm)
constexpr int kLoopsPerMesh = 60;           // loops tried per mesh (refused ones are counted, not checked)
constexpr int kMinAcceptedPerMesh = 25;     // enough accepted cuts that the figures mean something
constexpr double kFacingCos = 0.5;          // a loop is centred on a face turned at most 60° from the view
constexpr int kAttempts = 4;                // a refused loop is halved about its centre up to 3 times
constexpr double kTightSpotMatchMm = 1e-9;  // a face corner at a tight spot's uv (the spot is a seam vertex: rounding)

ImagingPlane view_from(glm::dvec3 forward, glm::dvec3 centre, double across) {
  forward = glm::normalize(forward);
  const glm::dvec3 up0 = std::abs(forward.y) > 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, up0));
  const glm::dvec3 up = glm::cross(right, forward);
  return ImagingPlane{centre - across * forward, right, up, forward};
}

std::vector<glm::dvec3> view_directions() {
  std::vector<glm::dvec3> d{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) d.push_back({sx * 0.6, sy * 0.7, sz * 0.39});
  return d;
}

// One loop of the three families, centred at c (mm on the plane), sized for a part `across` mm.
std::vector<glm::dvec2> make_loop(int family, glm::dvec2 c, double across, std::mt19937& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double s = across / 300.0;
  if (family == 0) {  // circle
    const double r = s * (6 + 30 * u01(rng)), phase = 6.28 * u01(rng);
    const int n = 40 + int(60 * u01(rng));
    return circle(c, r, n, phase).points;
  }
  if (family == 1) {  // rounded rectangle, a point every 1–3 mm
    const double w = s * (15 + 60 * u01(rng)), h = s * (10 + 40 * u01(rng));
    const double r = std::min(w, h) * (0.1 + 0.3 * u01(rng));
    return test::rounded_rectangle(c - 0.5 * glm::dvec2(w, h), c + 0.5 * glm::dvec2(w, h), r, s * (1 + 2 * u01(rng)));
  }
  // long winding loop: a band 2–4 mm wide around a sine, 60–120 mm long
  const double len = s * (60 + 60 * u01(rng)), amp = s * (4 + 8 * u01(rng)), half = s * (1 + u01(rng));
  const double wave = len / (1.5 + 2 * u01(rng));
  std::vector<glm::dvec2> out;
  const int n = 160;
  for (int k = 0; k <= n; ++k) {
    const double x = -0.5 * len + len * k / n;
    out.push_back(c + glm::dvec2(x, amp * std::sin(6.283 * x / wave) + half));
  }
  for (int k = n; k >= 0; --k) {
    const double x = -0.5 * len + len * k / n;
    out.push_back(c + glm::dvec2(x, amp * std::sin(6.283 * x / wave) - half));
  }
  return out;
}

struct Figures {
  int tried = 0, accepted = 0, reported = 0;
  int internal = 0;     // refusals that are the scissor's own failure (seam recovery), not the loop's
  int unexplained = 0;  // faces under the bound neither at a named tight spot nor inside a face the mesh had under it
  int reported_faces = 0;         // faces under the bound, all cuts
  double worst_seam_share = 0.0;  // seam-to-loop / perimeter, largest
  double worst_seam_mm = 0.0;
  double smallest_angle = 180.0;     // over cuts without a reported unavoidable face
  double smallest_reported = 180.0;  // over cuts with one
  size_t snapped = 0, steiner = 0;
};

// Faces of the cut mesh under the bound that the result does not explain: not unchanged original faces, without a
// corner at a tight spot the result names, and not inside an original face (the visible one under their centroid)
// that already had an angle under the bound.
int unexplained_faces(const PanelMesh& original, const VisibilityIndex& original_index, const PanelMesh& cut,
                      const ScissorResult& r, double bound_deg) {
  const auto& plane = original_index.plane();
  int unexplained = 0;
  for (auto f : cut.faces()) {
    if (cut.status(f).deleted()) continue;
    std::array<glm::dvec3, 3> p;
    int k = 0;
    for (auto v : cut.fv_range(f)) p[size_t(k++)] = to_glm(cut.point(v));
    if (smallest_angle_deg(p) >= bound_deg) continue;
    if (size_t(f.idx()) < original.n_faces()) {  // the same corners as before: the mesh's own face
      int same = 0, j = 0;
      for (auto v : original.fv_range(PanelMesh::FaceHandle(f.idx())))
        same += to_glm(original.point(v)) == p[size_t(j++)];
      if (same == 3) continue;
    }
    const bool at_spot =
        std::any_of(r.tight_spots.begin(), r.tight_spots.end(), [&](const ScissorResult::TightSpot& t) {
          return t.loop_point >= 0 && std::any_of(p.begin(), p.end(), [&](glm::dvec3 q) {
                   return glm::length(plane.to_plane(q) - t.uv) <= kTightSpotMatchMm;
                 });
        });
    if (at_spot) continue;
    const auto hit = original_index.first_hit(original, plane.to_plane((p[0] + p[1] + p[2]) / 3.0));
    if (hit) {
      std::array<glm::dvec3, 3> o;
      int j = 0;
      for (auto v : original.fv_range(hit->face)) o[size_t(j++)] = to_glm(original.point(v));
      if (smallest_angle_deg(o) < bound_deg) continue;
    }
    ++unexplained;
  }
  return unexplained;
}

double perimeter_of(const std::vector<glm::dvec2>& p) {
  double len = 0;
  for (size_t i = 0; i < p.size(); ++i) len += glm::length(p[(i + 1) % p.size()] - p[i]);
  return len;
}

// Cuts kLoopsPerMesh loops on `mesh`, viewed from `dirs` in turn, sized for a part `loop_across` mm across.
Figures cut_many(const PanelMesh& mesh, const std::string& name, const ScissorOptions& opt, unsigned seed,
                 const std::vector<glm::dvec3>& dirs, double loop_across, int loops = kLoopsPerMesh) {
  Figures F;
  std::mt19937 rng(seed);
  const auto bb = bounding_box(mesh);
  const double across = glm::length(bb.max - bb.min);
  const glm::dvec3 centre = 0.5 * (bb.min + bb.max);
  std::vector<PanelMesh::FaceHandle> faces(mesh.faces_begin(), mesh.faces_end());
  const double area_before = surface_area(mesh);
  const Snapshot before = snapshot(mesh);
  const size_t loops_before = boundary_loops(mesh);
  const int64_t chi = euler(mesh);
  for (int trial = 0; trial < loops; ++trial) {
    const ImagingPlane plane = view_from(dirs[size_t(trial) % dirs.size()], centre, across);
    const VisibilityIndex view_index(mesh, plane);
    // A face facing this view, as the loop's centre.
    glm::dvec2 c{0.0};
    for (int pick = 0; pick < 200; ++pick) {
      const auto f = faces[std::uniform_int_distribution<size_t>(0, faces.size() - 1)(rng)];
      const auto n = mesh.calc_face_normal(f);
      if (-glm::dot(glm::dvec3(n[0], n[1], n[2]), plane.forward) < kFacingCos) continue;
      const auto g = mesh.calc_face_centroid(f);
      const glm::dvec2 q = plane.to_plane(glm::dvec3(g[0], g[1], g[2]));
      const auto hit = view_index.first_hit(mesh, q);
      if (!hit || hit->face != f) continue;  // hidden behind another part
      c = q;
      break;
    }
    // The loop, halved about its centre until it fits on one visible layer (a fold or the outline refuses it).
    const auto shape = make_loop(trial % 3, c, loop_across, rng);
    ++F.tried;
    PanelMesh m;
    Loop loop{plane, {}};
    tl::expected<ScissorResult, ScissorError> r = tl::unexpected(ScissorError{"not tried", -1});
    for (int attempt = 0; attempt < kAttempts && !r; ++attempt) {
      loop.points = shape;
      for (auto& p : loop.points) p = c + (p - c) * std::pow(0.5, attempt);
      m = mesh;
      VisibilityIndex index(m, plane);
      r = scissor(m, index, loop, opt);
      if (!r && r.error().message.rfind("internal error", 0) == 0) ++F.internal;
      if (!r && std::getenv("TAPELINE_CUT_VERBOSE"))
        std::printf("  %s loop %d refused: %s\n", name.c_str(), trial, r.error().message.c_str());
    }
    if (!r) continue;
    ++F.accepted;
    check_cut(before, area_before, loops_before, chi, m, *r, loop);
    double worst = 0;
    for (auto v : r->seam)
      worst = std::max(worst, distance_to_polygon(plane.to_plane(to_glm(m.point(v))), loop.points));

    const double perimeter = perimeter_of(loop.points);
    EXPECT_LE(worst, std::max(kSeamOnLoopShare * perimeter, opt.snap_max_mm) * (1 + 1e-9))
        << name << " loop " << trial << ": the seam strays " << worst << " mm from the drawn loop";
    EXPECT_LE(r->largest_snap_mm, opt.snap_max_mm * (1 + 1e-9)) << name << " loop " << trial;
    F.worst_seam_share = std::max(F.worst_seam_share, worst / perimeter);
    F.worst_seam_mm = std::max(F.worst_seam_mm, worst);
    F.snapped += r->snapped_points;
    F.steiner += r->steiner_points;
    if (r->faces_under_bound > 0) {
      ++F.reported;
      F.reported_faces += int(r->faces_under_bound);
      F.smallest_reported = std::min(F.smallest_reported, r->smallest_new_angle_deg);
      const int unexplained = unexplained_faces(mesh, view_index, m, *r, opt.min_angle_deg);
      F.unexplained += unexplained;
      EXPECT_EQ(unexplained, 0) << name << " loop " << trial << ": faces under " << opt.min_angle_deg
                                << "° at no tight spot, in no face the mesh had under it";
    } else {
      F.smallest_angle = std::min(F.smallest_angle, r->smallest_new_angle_deg);
    }
  }
  std::printf(
      "%-14s %2d/%2d cuts  seam off loop %.2e of perimeter (%.4f mm)  smallest angle %.2f deg  "
      "%d with faces under it (%d faces, %d at no tight spot nor in a thin original; smallest %.2f)  %zu snapped  %zu "
      "Steiner\n",
      name.c_str(), F.accepted, F.tried, F.worst_seam_share, F.worst_seam_mm, F.smallest_angle, F.reported,
      F.reported_faces, F.unexplained, F.smallest_reported, F.snapped, F.steiner);
  EXPECT_GE(F.accepted, kMinAcceptedPerMesh * loops / kLoopsPerMesh) << name;
  return F;
}

// Two settings: the default (snap within 5 % of the local edge, never beyond 0.05 mm from the loop) and the rule before
// issue 18 (kFormerRule: within 5 % of the local edge, no cap in mm).

PanelMesh scaled_cgal(const std::string& name) {
  auto loaded = load_mesh((fs::path(test::kCgalMeshes) / (name + ".off")).string());
  EXPECT_TRUE(loaded.has_value()) << (loaded ? "" : loaded.error());
  if (!loaded) return {};
  auto& mesh = loaded->mesh;
  const auto bb = bounding_box(mesh);
  const double scale = kAcrossMm / glm::length(bb.max - bb.min);
  for (auto v : mesh.vertices()) mesh.set_point(v, mesh.point(v) * scale);
  return std::move(mesh);
}

}  // namespace

TEST(ScissorCoarse, SeamStaysOnTheLoopOnCgalMeshes) {
  ASSERT_TRUE(fs::exists(fs::path(test::kCgalMeshes) / "fandisk.off"))
      << test::kCgalMeshes << ": CGAL's data meshes are missing (Debian package libcgal-demo)";
#ifdef TAPELINE_SANITIZED
  // A quarter of the loops under the sanitizers (the full run takes six minutes there), every check the same.
  constexpr int kLoops = kLoopsPerMesh / 4;
#else
  constexpr int kLoops = kLoopsPerMesh;
#endif
  unsigned seed = 18;
  for (const char* name : {"fandisk", "elephant", "anchor_dense"}) {
    const PanelMesh mesh = scaled_cgal(name);
    const Figures D = cut_many(mesh, name + std::string(" (default)"), {}, seed, view_directions(), kAcrossMm, kLoops);
    EXPECT_EQ(D.internal, 0) << name;
    const Figures C =
        cut_many(mesh, name + std::string(" (former)"), kFormerRule, seed, view_directions(), kAcrossMm, kLoops);
    EXPECT_EQ(C.internal, 0) << name;
    EXPECT_LE(D.worst_seam_mm, ScissorOptions{}.snap_max_mm * (1 + 1e-9)) << name;
    ++seed;
  }
}

TEST(ScissorCoarse, SeamStaysOnTheLoopOnTheBundledPanel) {
  auto loaded = load_mesh((fs::path(test::kSourceDir) / "assets/panel/panel.ply").string());
  ASSERT_TRUE(loaded.has_value()) << loaded.error();
  // The driver's view and two beside it; loops sized as on a 300 mm part (the panel is 1.4 m across).
  const std::vector<glm::dvec3> driver{{0, 0, -1}, {0.3, 0, -1}, {-0.3, 0.2, -1}};
#ifdef TAPELINE_SANITIZED
  // Each cut copies the 60k-face panel and builds its index: a quarter of the loops under the sanitizers, every
  // check the same.
  constexpr int kLoops = kLoopsPerMesh / 4;
#else
  constexpr int kLoops = kLoopsPerMesh;
#endif
  const Figures D = cut_many(loaded->mesh, "panel (default)", {}, 7, driver, kAcrossMm, kLoops);
  const Figures C = cut_many(loaded->mesh, "panel (former)", kFormerRule, 7, driver, kAcrossMm, kLoops);
  // Found by this test: two winding bands (loops 2 and 38, under the former rule) planned seams no flips could recover
  // ("internal error: could not recover seam edge"): one folded over itself where a snapped corner passed the other
  // side of the band, one crossed an edge at its end and put a second vertex at that end's position. Neither may
  // come back.
  EXPECT_EQ(D.internal, 0);
  EXPECT_EQ(C.internal, 0);
  EXPECT_LE(D.worst_seam_mm, ScissorOptions{}.snap_max_mm * (1 + 1e-9));
}

}  // namespace tapeline::geometry
