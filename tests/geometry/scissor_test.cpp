#include "tapeline/geometry/scissor/scissor.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"

#include "cut_checks.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <unordered_set>

using namespace tapeline::geometry;
using namespace tapeline::geometry::cut_checks;
namespace fs = std::filesystem;

TEST(Scissor, CircleOnAGrid) {
  CutCase c(flat_grid(100, 20));
  const auto r = c.cut(circle({50.3, 49.1}, 31.7, 90));
  EXPECT_GT(r.subpanel_faces, 100u);
  EXPECT_NEAR(r.average_normal.z, 1.0, 1e-12);
}

TEST(Scissor, LoopThroughVerticesAndAlongEdges) {
  CutCase c(flat_grid(100, 10));
  Loop square;
  square.points = {{20, 20}, {60, 20}, {60, 60}, {20, 60}};  // grid lines: the seam is existing edges
  const auto r = c.cut(square);
  EXPECT_EQ(r.new_vertices, 0u);
  EXPECT_EQ(r.subpanel_faces, 32u);
  EXPECT_DOUBLE_EQ(r.area_subpanel, 1600.0);
  CutCase d(flat_grid(100, 10));
  Loop diamond;  // corners on vertices, sides cross cells diagonally through vertices
  diamond.points = {{50, 10}, {90, 50}, {50, 90}, {10, 50}};
  d.cut(diamond);
}

TEST(Scissor, TangentialTouchAndNearVertexSnapping) {
  CutCase c(flat_grid(100, 10));
  Loop l;  // bottom side runs 0.01 mm above the grid line y = 30 and touches it at x = 50
  l.points = {{25.3, 30.01}, {50, 30}, {74.7, 30.01}, {74.7, 70.2}, {25.3, 70.2}};
  const auto r = c.cut(l);
  EXPECT_GT(r.snapped_points, 0u);
  EXPECT_LE(r.largest_snap_mm, 0.05 * 10 * 1.001);
}

TEST(Scissor, LongThinWindingLoop) {
  CutCase c(flat_grid(100, 25));
  Loop l;
  const int n = 200;
  for (int k = 0; k <= n; ++k) {  // upper edge
    const double x = 10 + 80.0 * k / n;
    l.points.push_back({x, 50 + 20 * std::sin(x / 8) + 1.2});
  }
  for (int k = n; k >= 0; --k) {  // lower edge back
    const double x = 10 + 80.0 * k / n;
    l.points.push_back({x, 50 + 20 * std::sin(x / 8) - 1.2});
  }
  c.cut(l);
}

TEST(Scissor, ThousandsOfPointsInsideTwoTriangles) {
  TriangleSoup s{{{0, 0, 0}, {100, 0, 0}, {100, 100, 0}, {0, 100, 0}}, {{0, 1, 2}, {0, 2, 3}}};
  CutCase c(std::move(build_mesh(s)->mesh));
  const auto r = c.cut(circle({48, 51}, 30, 3000));
  EXPECT_GE(r.loop_vertices, 3000u);  // every drawn point is on the seam (plus seam midpoints from refinement)
  EXPECT_GE(r.smallest_new_angle_deg, kMinNewAngleDeg);
}

TEST(Scissor, BundledPanelGloveBox) {
  auto loaded = load_mesh((fs::path(tapeline::test::kSourceDir) / "assets/panel/panel.ply").string());
  ASSERT_TRUE(loaded.has_value());
  auto loop = read_loop_json((fs::path(tapeline::test::kSourceDir) / "assets/loops/glovebox.json").string());
  ASSERT_TRUE(loop.has_value()) << loop.error();
  CutCase c(std::move(loaded->mesh));
  const auto r = c.cut(*loop);
  EXPECT_GT(r.subpanel_faces, 500u);
  EXPECT_NEAR(r.average_normal.z, 1.0, 1e-9);  // the passenger face is flat, facing the driver
}

// A left-handed loop frame (right × up = +forward: up and every v negated) cuts exactly the faces its right-handed
// twin cuts, through the API (index built on the left-handed plane) and through the loop file.
TEST(Scissor, LeftHandedFrameCutsTheSameFacesAsItsTwin) {
  auto loaded = load_mesh((fs::path(tapeline::test::kSourceDir) / "assets/panel/panel.ply").string());
  ASSERT_TRUE(loaded.has_value());
  auto right = read_loop_json((fs::path(tapeline::test::kSourceDir) / "assets/loops/glovebox.json").string());
  ASSERT_TRUE(right.has_value()) << right.error();
  Loop left = *right;
  left.plane.up = -right->plane.up;
  for (auto& p : left.points) p.y = -p.y;
  ASSERT_TRUE(is_left_handed(left.plane));
  ASSERT_FALSE(check_plane(left.plane).has_value());  // refused where only right-handed frames are meant
  EXPECT_TRUE(check_plane(left.plane, {.allow_left_handed = true}).has_value());

  PanelMesh a = loaded->mesh, b = loaded->mesh;
  VisibilityIndex ia(a, right->plane), ib(b, left.plane);
  const auto ra = scissor(a, ia, *right);
  const auto rb = scissor(b, ib, left);
  ASSERT_TRUE(ra && rb) << (ra ? rb.error().message : ra.error().message);
  EXPECT_EQ(ra->subpanel_faces, rb->subpanel_faces);
  EXPECT_EQ(ra->area_subpanel, rb->area_subpanel);  // bit for bit: the same computation
  ASSERT_EQ(a.n_faces(), b.n_faces());
  ASSERT_EQ(a.n_vertices(), b.n_vertices());
  for (auto f : a.faces()) {
    const PanelMesh::FaceHandle g(f.idx());
    ASSERT_EQ(a.status(f).deleted(), b.status(g).deleted());
    if (a.status(f).deleted()) continue;
    EXPECT_EQ(a.region(f), b.region(g));
    auto va = a.fv_range(f).begin(), vb = b.fv_range(g).begin();
    for (int k = 0; k < 3; ++k, ++va, ++vb) EXPECT_EQ(a.point(*va), b.point(*vb));
  }

  // The loop file: read as its right-handed twin, bit for bit.
  const auto text = loop_to_json(*right);
  auto left_text = loop_to_json(left);
  const auto reread = parse_loop_json(left_text, "left.json");
  ASSERT_TRUE(reread.has_value()) << reread.error();
  EXPECT_EQ(loop_to_json(*reread), text);
}

TEST(Scissor, ClosedMeshKeepsItsBackSide) {
  // A UV sphere of radius 50 (closed): the driver view sees its +z half.
  TriangleSoup s;
  const int nu = 48, nv = 24;
  s.points.push_back({0, 0, -50});
  for (int j = 1; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double th = kPi * j / nv - kPi / 2, ph = 2 * kPi * i / nu;
      s.points.push_back({50 * std::cos(th) * std::cos(ph), 50 * std::cos(th) * std::sin(ph), 50 * std::sin(th)});
    }
  s.points.push_back({0, 0, 50});
  auto ring = [&](int j, int i) { return uint32_t(1 + (j - 1) * nu + (i % nu)); };
  for (int i = 0; i < nu; ++i) s.triangles.push_back({0, ring(1, i + 1), ring(1, i)});
  for (int j = 1; j + 1 < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      s.triangles.push_back({ring(j, i), ring(j, i + 1), ring(j + 1, i + 1)});
      s.triangles.push_back({ring(j, i), ring(j + 1, i + 1), ring(j + 1, i)});
    }
  const uint32_t top = uint32_t(s.points.size() - 1);
  for (int i = 0; i < nu; ++i) s.triangles.push_back({ring(nv - 1, i), ring(nv - 1, i + 1), top});
  auto built = build_mesh(std::move(s));
  ASSERT_TRUE(built.has_value());
  ASSERT_EQ(built->report.boundary_loops, 0u);
  CutCase c(std::move(built->mesh));
  const auto r = c.cut(circle({3, -2}, 25, 64));
  for (auto f : c.mesh.faces()) {
    if (c.mesh.status(f).deleted() || c.mesh.region(f) != r.subpanel_region) continue;
    for (auto v : c.mesh.fv_range(f)) EXPECT_GT(c.mesh.point(v)[2], 0.0) << "the back side was cut";
  }
}

namespace {
// A sheet with a brow: cluster face (z = 0, y 0..40), the brow's underside (hidden, seen from behind),
// its lip and top (z ≈ 32) overhanging the cluster face between y = 30 and 40. x in [0, 100].
PanelMesh brow_sheet() {
  const std::vector<glm::dvec2> profile{{0, 0}, {40, 0}, {30, 30}, {35, 32}, {80, 32}, {100, 20}};  // (y, z)
  TriangleSoup s;
  std::vector<glm::dvec2> pts;
  for (size_t k = 0; k + 1 < profile.size(); ++k)
    for (int t = 0; t < 10; ++t) pts.push_back(profile[k] + (profile[k + 1] - profile[k]) * (t / 10.0));
  pts.push_back(profile.back());
  const int nx = 20;
  for (const auto& p : pts)
    for (int i = 0; i <= nx; ++i) s.points.push_back({100.0 * i / nx, p.x, p.y});
  auto id = [&](size_t j, int i) { return uint32_t(j * (nx + 1) + size_t(i)); };
  for (size_t j = 0; j + 1 < pts.size(); ++j)
    for (int i = 0; i < nx; ++i) {
      s.triangles.push_back({id(j, i), id(j, i + 1), id(j + 1, i + 1)});
      s.triangles.push_back({id(j, i), id(j + 1, i + 1), id(j + 1, i)});
    }
  auto m = build_mesh(std::move(s));
  EXPECT_TRUE(m.has_value());
  return std::move(m->mesh);
}
}  // namespace

TEST(Scissor, LoopOverAnOverhangCutsOnlyTheVisibleLayer) {
  CutCase c(brow_sheet());
  Loop l;  // on the brow, over the part that overhangs the cluster face (y 33..36 is above it)
  l.points = {{20, 33}, {80, 33}, {80, 70}, {20, 70}};
  const auto r = c.cut(l);
  for (auto f : c.mesh.faces()) {
    if (c.mesh.status(f).deleted() || c.mesh.region(f) != r.subpanel_region) continue;
    for (auto v : c.mesh.fv_range(f)) EXPECT_GT(c.mesh.point(v)[2], 25.0) << "cut below the overhang";
  }
}

TEST(Scissor, SequentialAndNestedCuts) {
  PanelMesh mesh = flat_grid(200, 30);
  const double area0 = surface_area(mesh);
  const Loop a = circle({60, 60}, 35, 80), b = circle({150, 140}, 30, 70), inner = circle({62, 58}, 12, 40);
  VisibilityIndex index(mesh, a.plane);
  auto ra = scissor(mesh, index, a);
  ASSERT_TRUE(ra.has_value()) << ra.error().message;
  auto rb = scissor(mesh, index, b);
  ASSERT_TRUE(rb.has_value()) << rb.error().message;
  EXPECT_NE(ra->subpanel_region, rb->subpanel_region);
  // Move the first sub-panel out, then cut a vent inside it.
  const auto n = ra->average_normal;
  auto mv = move_region(mesh, &index, ra->subpanel_region, 15.0 * n);
  EXPECT_GT(mv.original.size(), 0u);
  Loop moved_inner = inner;  // the sub-panel moved along +z only: same (u, v)
  auto rc = scissor(mesh, index, moved_inner);
  ASSERT_TRUE(rc.has_value()) << rc.error().message;
  double total = 0;
  for (int region : {0, ra->subpanel_region, rb->subpanel_region, rc->subpanel_region})
    total += surface_area(extract_region(mesh, region));
  EXPECT_NEAR(total, area0, kAreaRelative * area0);
  // The vent came out of the moved sub-panel (z = 15), not the panel behind it.
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted() || mesh.region(f) != rc->subpanel_region) continue;
    for (auto v : mesh.fv_range(f)) EXPECT_DOUBLE_EQ(mesh.point(v)[2], 15.0);
  }
  EXPECT_EQ(boundary_loops(extract_region(mesh, ra->subpanel_region)), 2u);  // its rim and the vent's hole
}

TEST(Scissor, MoveOutAndBackIsExact) {
  CutCase c(flat_grid(100, 16));
  const auto r = c.cut(circle({50, 50}, 30, 50));
  const auto before = snapshot(c.mesh);
  auto mv = move_region(c.mesh, nullptr, r.subpanel_region, glm::dvec3(0.1, 0.2, 0.3) * 33.3);
  EXPECT_NE(snapshot(c.mesh).points, before.points);
  move_region_back(c.mesh, nullptr, mv);
  expect_identical(before, snapshot(c.mesh));
}

TEST(Scissor, RefusedLoopsLeaveTheMeshIdentical) {
  auto expect_refused = [](PanelMesh mesh, const Loop& loop, const std::string& needle, int point = -2) {
    const auto before = snapshot(mesh);
    VisibilityIndex index(mesh, loop.plane);
    auto r = scissor(mesh, index, loop);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
    if (point != -2) {
      EXPECT_EQ(r.error().loop_point, point) << r.error().message;
    }
    expect_identical(before, snapshot(mesh));
  };
  Loop figure8;
  figure8.points = {{20, 20}, {80, 80}, {80, 20}, {20, 80}};
  expect_refused(flat_grid(100, 10), figure8, "intersects itself", 0);
  expect_refused(flat_grid(100, 10), circle({90, 50}, 20, 40, kPi), "leaves the panel");
  Loop off;
  off.points = {{150, 150}, {160, 150}, {160, 160}};
  expect_refused(flat_grid(100, 10), off, "off the panel", 0);
  // A grid with a hole punched in the middle: a loop across the hole's rim.
  {
    PanelMesh holed = flat_grid(100, 10);
    for (auto f : holed.faces()) {
      auto c = holed.calc_face_centroid(f);
      if (std::abs(c[0] - 50) < 10 && std::abs(c[1] - 50) < 10) holed.delete_face(f, true);
    }
    holed.garbage_collection();
    expect_refused(holed, circle({35, 50}, 12, 40, kPi), "leaves the panel");
  }
  // Over the brow's silhouette: the loop passes from the cluster face under the brow.
  Loop under;
  under.points = {{20, 10}, {80, 10}, {80, 60}, {20, 60}};
  expect_refused(brow_sheet(), under, "behind another part");
  // A shelf over two big triangles: one big triangle of floor at z = 0 and a small roof at z = 20 in front of
  // part of it. A loop on the floor whose side runs under the roof between two seam points is refused.
  {
    TriangleSoup shelf{{{0, 0, 0},
                        {100, 0, 0},
                        {100, 100, 0},
                        {0, 100, 0},  // floor (two triangles)
                        {60, 40, 20},
                        {80, 40, 20},
                        {80, 60, 20},
                        {60, 60, 20}},  // roof, separate component
                       {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}}};
    // The bottom side's seam points are (45, 45) on the floor's diagonal and the corner (90, 45): neither is
    // under the roof, only the piece between them is.
    Loop across;
    across.points = {{10, 45}, {90, 45}, {90, 80}, {10, 80}};
    expect_refused(std::move(build_mesh(shelf)->mesh), across, "behind another part");
  }
  Loop tiny;
  tiny.points = {{1, 1}, {2, 2}, {3, 3}};
  expect_refused(flat_grid(100, 10), tiny, "intersects itself");  // it folds back onto itself
}

TEST(Scissor, LoopFile) {
  auto ok = parse_loop_json(R"({"units": "mm", "plane": {"origin": [0,0,0], "right": [1,0,0], "up": [0,1,0],
                                "forward": [0,0,-1]}, "points": [[0,0],[1,0],[0,1]]})");
  ASSERT_TRUE(ok.has_value()) << ok.error();
  EXPECT_EQ(ok->points.size(), 3u);
  auto skew = parse_loop_json(R"({"plane": {"origin": [0,0,0], "right": [1,0,0], "up": [0.5,1,0],
                                  "forward": [0,0,-1]}, "points": [[0,0],[1,0],[0,1]]})");
  ASSERT_FALSE(skew.has_value());
  EXPECT_NE(skew.error().find("unit"), std::string::npos) << skew.error();
  EXPECT_FALSE(parse_loop_json("{").has_value());
  EXPECT_FALSE(parse_loop_json(R"({"plane": {}, "points": []})").has_value());
  EXPECT_FALSE(read_loop_json("/nonexistent/loop.json").has_value());
}

// A loop side crossing a mesh edge at 0.3°, 4.6 mm from the edge's nearer end: no triangulation keeps 1° inside
// that wedge and no vertex is within snap_max_mm, so the seam stays on the loop, the spot is named with its angle
// and the faces under the bound are counted (never a silent sliver, never a silent detour).
TEST(Scissor, ShallowCrossingIsReportedNotHidden) {
  CutCase c(flat_grid(100, 10));
  Loop l;  // the bottom side rises 0.47 mm over 90 mm and crosses the grid line y = 30 at x ≈ 14.57
  l.points = {{5, 29.95}, {95, 30.42}, {95, 70.2}, {5, 70.2}};
  // No snapping by share of the edge (the side also passes 0.024 mm from the vertex (10, 30), where the default
  // would put the seam through that vertex and run it along y = 30): only the tight-spot rule may snap.
  const ScissorOptions opt{.snap_fraction = 0.0, .snap_max_mm = 0.05};
  const auto r = c.cut(l, opt);
  EXPECT_LE(r.largest_snap_mm, opt.snap_max_mm);
  const glm::dvec2 crossing{5 + 0.05 * 90 / 0.47, 30.0};
  const auto t = std::find_if(r.tight_spots.begin(), r.tight_spots.end(),
                              [&](const ScissorResult::TightSpot& s) { return glm::length(s.uv - crossing) < 1e-6; });
  ASSERT_NE(t, r.tight_spots.end()) << r.tight_spots.size() << " tight spots, none at the crossing";
  EXPECT_NEAR(t->angle_deg, std::atan(0.47 / 90) * 180 / kPi, 1e-6);
  EXPECT_EQ(t->loop_point, 0);
  EXPECT_GT(r.faces_under_bound, 0u);  // the wedge forces one
  EXPECT_LT(r.smallest_new_angle_deg, opt.min_angle_deg);
}

// snap_max_mm = 0: nothing snaps, every seam vertex is on the drawn loop to rounding, even on a coarse mesh.
TEST(Scissor, SnapMaxZeroKeepsTheSeamExact) {
  const Loop l = circle({50.01, 49.99}, 25, 120);  // passes 0.014 mm from the grid vertex (75, 50)
  CutCase d(flat_grid(100, 4));
  EXPECT_GT(d.cut(l).snapped_points, 0u);  // the default snaps there
  CutCase c(flat_grid(100, 4));
  const auto r = c.cut(l, {.snap_max_mm = 0.0});
  EXPECT_EQ(r.snapped_points, 0u);
  EXPECT_EQ(r.largest_snap_mm, 0.0);
  if (r.faces_under_bound > 0) {
    EXPECT_LT(r.smallest_new_angle_deg, 1.0);
  } else {
    EXPECT_GE(r.smallest_new_angle_deg, 1.0);
  }
}

// A band 0.02 mm wide around the grid line x = 50: both sides cross each horizontal grid edge 0.01 mm from its
// vertex (50, y), within the default snap (5 % of 10 mm, at most 0.05 mm). Snapped, both sides would pass through the
// same vertex and the seam would fold onto itself; the planner plans those segments again unsnapped, so the cut is made
// and no seam vertex lies on the line between the sides.
TEST(Scissor, ThinBandIsPlannedAgainUnsnappedWhereSnapsWouldMeet) {
  CutCase c(flat_grid(100, 10));
  Loop l;
  l.points = {{49.99, 25.3}, {50.01, 25.3}, {50.01, 74.7}, {49.99, 74.7}};
  const auto r = c.cut(l);
  ASSERT_GT(r.seam.size(), 4u);
  for (auto v : r.seam) {
    const double x = c.mesh.point(v)[0], y = c.mesh.point(v)[1];
    if (y < 26 || y > 74) continue;  // the band's ends cross the grid line x = 50
    EXPECT_GT(std::abs(x - 50.0), 0.005) << "seam vertex " << v.idx() << " at x = " << x << " between the sides";
  }
  EXPECT_LE(r.largest_snap_mm, 0.0);  // every segment of the band crosses next to a vertex: all planned exact
}

namespace {

// A (0,0), B (100,0), C (101,2) — an obtuse angle at B — and a frame [-50, 150] × [-50, 50] around them.
PanelMesh obtuse_fan() {
  TriangleSoup s{{{0, 0, 0}, {100, 0, 0}, {101, 2, 0}, {-50, -50, 0}, {150, -50, 0}, {150, 50, 0}, {-50, 50, 0}},
                 {{0, 1, 2}, {3, 4, 1}, {3, 1, 0}, {4, 5, 2}, {4, 2, 1}, {2, 5, 6}, {0, 2, 6}, {3, 0, 6}}};
  auto built = build_mesh(std::move(s));
  EXPECT_TRUE(built.has_value()) << built.error();
  return built ? std::move(built->mesh) : PanelMesh();
}

}  // namespace

// Under the former rule (5 % of the edge, no cap in mm): a loop corner inside triangle ABC 0.51 mm from B and 0.5 mm
// from the long edge AB (within 5 % of its 100 mm) but beyond B along it: the nearest point of that edge (the nearest
// edge: CA is 1.5 mm away) is B itself. The seam goes through the vertex B — never through a second vertex at B's
// position, which would leave pieces without area (and a seam edge no flip can recover).
TEST(Scissor, CornerNearAnEdgeBeyondItsEndSnapsToTheEnd) {
  CutCase c(obtuse_fan());
  const size_t vertices_before = c.mesh.n_vertices();
  Loop l;
  l.points = {{60, -30}, {100.1, 0.5}, {60, 20}};
  const auto r = c.cut(l, kFormerRule);
  const auto b = std::find(r.seam.begin(), r.seam.end(), PanelMesh::VertexHandle(1));
  EXPECT_NE(b, r.seam.end()) << "the corner did not go to B";
  EXPECT_GE(r.largest_snap_mm, glm::length(glm::dvec2(0.1, 0.5)) * (1 - 1e-9));
  // At B's position: B and its copy on the sub-panel's side of the seam, nothing else.
  size_t at_b = 0;
  for (size_t i = vertices_before; i < c.mesh.n_vertices(); ++i)
    at_b += c.mesh.point(PanelMesh::VertexHandle(int(i))) == c.mesh.point(PanelMesh::VertexHandle(1));
  EXPECT_EQ(at_b, 1u) << "new vertices at B's position besides its seam copy";
}

// Under the former rule: the loop's first point snaps 6.3 mm onto the long edge B-(-50,-50) (within 5 % of its 158 mm)
// while the closing segment crosses that edge 1.8 mm further along: snapped, the seam would run along the edge and
// back over itself. Those segments are planned again unsnapped and the cut is made, its seam a simple polygon.
TEST(Scissor, SnapThatFoldsTheSeamAlongAnEdgeIsUndone) {
  CutCase c(obtuse_fan());
  Loop l;
  l.points = {{60, -20}, {100.1, 0.5}, {60, 20}};
  const auto r = c.cut(l, kFormerRule);
  ASSERT_GE(r.seam.size(), 3u);
  std::vector<glm::dvec2> seam;
  for (auto v : r.seam) seam.push_back(glm::dvec2(c.mesh.point(v)[0], c.mesh.point(v)[1]));
  EXPECT_NEAR(std::abs(polygon_area(seam)), polygon_area(l.points), r.largest_snap_mm * 200 + 1e-9);
  // The first loop point stays where it was drawn.
  const bool start_exact =
      std::any_of(seam.begin(), seam.end(), [](glm::dvec2 p) { return glm::length(p - glm::dvec2(60, -20)) < 1e-9; });
  EXPECT_TRUE(start_exact) << "the first loop point was still snapped";
}

// Sharp lines on the mesh (the grid lines y = 40 and x = 60 flagged kEdgeSharp) crossed by the seam: the split edges'
// halves stay sharp, the new edges across the faces do not (OpenMesh's split copies the flag onto every new edge at
// the point), so the sharp length is what it was — check_cut measures it.
TEST(Scissor, SplitSharpEdgesKeepTheirFlagsOnTheirHalvesOnly) {
  PanelMesh grid = flat_grid(100, 10);
  size_t flagged = 0;
  for (auto e : grid.edges()) {
    const auto h = grid.halfedge_handle(e, 0);
    const auto a = grid.point(grid.from_vertex_handle(h)), b = grid.point(grid.to_vertex_handle(h));
    if ((a[1] == 40 && b[1] == 40) || (a[0] == 60 && b[0] == 60)) {
      grid.set_feature(e, kEdgeSharp);
      ++flagged;
    }
  }
  ASSERT_EQ(flagged, 20u);
  CutCase c(std::move(grid));
  const auto r = c.cut(circle({50.3, 49.1}, 31.7, 90));
  EXPECT_GT(r.new_vertices, 0u);
}
