// Tests of sketch.hpp: the loops of Fig. 9 and 10 drawn on the bundled panel (tests/data/sketch, made by
// make_strokes.py) read, close, project and cut as the designer meant; real circles on a flat face stay circles;
// visible runs of the features in an oblique view; typed offsets; accept errors leave the state as it was.
#include "tapeline/geometry/sketch/sketch.hpp"

#include "tapeline/geometry/features/feature_curves.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/geometry/scissor/scissor.hpp"
#include "tapeline/geometry/sketch/project_loop.hpp"
#include "tapeline/geometry/sketch/stroke_io.hpp"

#include "stroke_corpus.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>

using namespace tapeline::geometry;
namespace fs = std::filesystem;

namespace {

// The bounds.
constexpr double kJointDeg = 0.1;            // tangent connections meet their curves within this, degrees
constexpr double kOnSurfaceMm = 0.01;        // the projected loop lies on the mesh between its points, mm
constexpr double kAreaShare = 1e-3;          // the cut sub-panel's projected area is the loop's within 0.1%
constexpr double kExactMm = 1e-3;            // offsets lie at their distance from the target, mm
constexpr double kChordToleranceMm = 0.002;  // the loop's polygon against its arcs (as `tapeline sketch`), mm

fs::path source(const std::string& rel) { return fs::path(tapeline::test::kSourceDir) / rel; }

struct Panel {
  PanelMesh mesh;
  FeatureCurveSet curves;
};

const Panel& bundled() {
  static const Panel p = [] {
    Panel out;
    auto loaded = load_mesh_into(source("assets/panel/panel.ply").string(), out.mesh);
    EXPECT_TRUE(loaded) << loaded.error();
    auto curves = read_feature_curves(source("assets/panel/ground_truth.json").string());
    EXPECT_TRUE(curves) << curves.error();
    out.curves = std::move(*curves);
    return out;
  }();
  return p;
}

// CGAL's fandisk read in metres (a CAD part this project did not make, 1,450 mm across), with the curves its
// extraction finds.
const Panel& fandisk() {
  static const Panel p = [] {
    Panel out;
    const auto path = fs::path(tapeline::test::kCgalMeshes) / "fandisk.off";
    auto loaded = load_mesh_into(path.string(), out.mesh, LoadOptions{.unit = MeshUnit::m});
    EXPECT_TRUE(loaded) << loaded.error();
    auto curves = extract_feature_curves(out.mesh);
    EXPECT_TRUE(curves) << curves.error();
    if (curves) out.curves = std::move(*curves);
    return out;
  }();
  return p;
}

// Reads every stroke of the file against the state, accepts the first reading, closes, projects and cuts.
void run_scenario(const std::string& file, const std::vector<CandidateKind>& expected, const Panel& panel = bundled()) {
  auto strokes = read_stroke_file(source("tests/data/sketch/" + file).string());
  ASSERT_TRUE(strokes) << strokes.error();
  ASSERT_TRUE(strokes->plane);
  const ImagingPlane plane = *strokes->plane;
  PanelMesh mesh = panel.mesh;
  VisibilityIndex index(mesh, plane);
  SketchState state(plane, visible_targets(panel.curves, plane, &mesh, &index));
  ASSERT_EQ(strokes->strokes.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto list = state.beautify(strokes->strokes[i]);
    ASSERT_TRUE(list) << list.error();
    const Candidate& c = list->candidates.front();
    EXPECT_EQ(c.kind, expected[i]) << file << " stroke " << i << ": " << c.label;
    if (c.kind == CandidateKind::connection) {
      for (const auto& j : c.joints) EXPECT_LE(j.angle_deg, kJointDeg) << file << " stroke " << i;
    }
    ASSERT_TRUE(state.accept(i, c));
  }
  const auto loop = state.close();
  ASSERT_TRUE(loop) << loop.error();
  for (const auto& j : loop->junctions) EXPECT_LE(j.gap_mm, 2.0) << to_string(j.kind);
  // Connections are G1 with what they join, in the loop too.
  const Loop cut_loop{plane, loop->curve.polygon(kChordToleranceMm)};
  const auto projected = project_loop(mesh, index, cut_loop.points);
  ASSERT_TRUE(projected) << projected.error();
  EXPECT_TRUE(projected->misses.empty());
  for (std::size_t k = 0; k < projected->points.size(); ++k) {
    const std::size_t m = (k + 1) % projected->points.size();
    for (const double t : {0.25, 0.5, 0.75}) {
      const auto s = surface_point(mesh, index, glm::mix(projected->uv[k], projected->uv[m], t));
      ASSERT_TRUE(s);
      EXPECT_LE(glm::length(*s - glm::mix(projected->points[k], projected->points[m], t)), kOnSurfaceMm);
    }
  }
  const auto cut = scissor(mesh, index, cut_loop);
  ASSERT_TRUE(cut) << cut.error().message;
  const double area = region_projected_area(mesh, cut->subpanel_region, plane);
  EXPECT_NEAR(area, loop->area_mm2, kAreaShare * loop->area_mm2) << file;
  std::printf("%s: loop %.1f mm2, sub-panel projected %.1f mm2 (%+.4f%%), %zu faces\n", file.c_str(), loop->area_mm2,
              area, 100.0 * (area - loop->area_mm2) / loop->area_mm2, cut->subpanel_faces);
}

}  // namespace

// Fig. 10: four sides of an offset rounded rectangle round the centre stack, overlapping at the corners.
TEST(Sketch, OffsetRectangleRoundTheCentreStack) {
  run_scenario("centre_stack_offset_loop.json",
               {CandidateKind::offset, CandidateKind::offset, CandidateKind::offset, CandidateKind::offset});
}

// Fig. 9: the hood's lower boundary and the crease offset towards each other, joined by two tangent connections.
TEST(Sketch, HoodSubPanelOfOffsetsAndConnections) {
  run_scenario("hood_loop.json",
               {CandidateKind::offset, CandidateKind::offset, CandidateKind::connection, CandidateKind::connection});
}

// A real CAD part: three strokes 40 mm inside the creases of fandisk's upper right face (make_fandisk_strokes.py),
// one of them beside the foot of a wall seen edge-on (no target before silhouettes were probed: it read as a line).
TEST(Sketch, StepLoopOnFandiskInMetres) {
  run_scenario("fandisk_step_loop.json", {CandidateKind::offset, CandidateKind::offset, CandidateKind::offset},
               fandisk());
}

// Fig. 9 on the same face: the top's and the arc's offsets at 30 mm, the top's stopping 2 mm short of the arc's
// (which runs on past it: the loop extends the top's offset onto it; before, the 17 mm between the ends did not
// close), joined at their other ends by a tangent connection.
TEST(Sketch, ConnectionLoopOnFandiskInMetres) {
  run_scenario("fandisk_connection_loop.json",
               {CandidateKind::offset, CandidateKind::offset, CandidateKind::connection}, fandisk());
}

// A circle drawn on a flat face (real $1 circles, 80 mm across, in the middle of the main face right of the
// centre stack) stays what beautify alone reads: no constrained reading comes first.
TEST(Sketch, CirclesOnAFlatFaceStayCircles) {
  const Panel& panel = bundled();
  const ImagingPlane plane;
  const SketchState state(plane, visible_targets(panel.curves, plane));
  const fs::path root = fs::path(tapeline::test::kSharedDataDir) / "strokes";
  const auto corpus = tapeline::test::load_dollar1(root, [](const std::string&) { return true; });
  int circles = 0, same = 0;
  for (const auto& cs : corpus) {
    if (cs.cls != "circle") continue;
    Stroke s = cs.stroke;
    glm::dvec2 lo(1e300), hi(-1e300);
    for (const auto& q : s.samples) {
      lo = glm::min(lo, q.position);
      hi = glm::max(hi, q.position);
    }
    const double scale = 80.0 / std::max(hi.x - lo.x, hi.y - lo.y);
    for (auto& q : s.samples) q.position = glm::dvec2(400.0, 210.0) + scale * (q.position - 0.5 * (lo + hi));
    const auto alone = beautify(s);
    const auto in_sketch = state.beautify(s);
    ASSERT_TRUE(alone && in_sketch);
    ++circles;
    if (std::getenv("SHOW_CIRCLES"))
      std::printf("%s: %s\n", cs.path.c_str(), in_sketch->candidates.front().label.c_str());
    same += in_sketch->candidates.front().kind == alone->candidates.front().kind;
    const auto k = in_sketch->candidates.front().kind;
    EXPECT_TRUE(k != CandidateKind::offset && k != CandidateKind::overlap && k != CandidateKind::connection) << cs.path;
  }
  std::printf("%d real circles on the flat face: %d read as beautify alone reads them\n", circles, same);
  EXPECT_GE(circles, 100);
  EXPECT_EQ(same, circles);
}

// Seen from below at 50 degrees, the hood hides parts of the boundaries behind its top wall: those features are
// split into visible runs, and no target point is hidden.
TEST(Sketch, VisibleRunsInAnObliqueView) {
  const Panel& panel = bundled();
  const double a = 50.0 * std::numbers::pi / 180.0;
  ImagingPlane plane;
  plane.up = {0.0, std::cos(a), std::sin(a)};
  plane.forward = {0.0, std::sin(a), -std::cos(a)};
  plane.origin = {0.0, 0.0, 500.0};
  const VisibilityIndex index(panel.mesh, plane);
  const auto all = visible_targets(panel.curves, plane);
  const auto seen = visible_targets(panel.curves, plane, &panel.mesh, &index);
  EXPECT_EQ(all.size(), panel.curves.curves.size());
  double all_len = 0, seen_len = 0;
  for (const auto& t : all) all_len += t.curve.length();
  for (const auto& t : seen) seen_len += t.curve.length();
  EXPECT_LT(seen_len, 0.97 * all_len);  // something is hidden
  EXPECT_GT(seen_len, 0.5 * all_len);
  bool split = false;
  for (const auto& t : seen) split |= t.run > 0;
  EXPECT_TRUE(split);
  // In the driver's view (a height field seen along -z) everything shows.
  const ImagingPlane driver;
  const VisibilityIndex front(panel.mesh, driver);
  EXPECT_EQ(visible_targets(panel.curves, driver, &panel.mesh, &front).size(), panel.curves.curves.size());
}

// A step seen from above, as a CAD part's (fandisk, read in metres: the foot of its 66-69 mm wall at x = 3 mm was no
// target, so a stroke beside it read as a free line): a floor, a wall seen edge-on, a top and its outer wall. The
// crease at the wall's foot is met by its own view ray at the top's edge, but shows from the floor's side; the
// outer wall's bottom edge lies behind the top's outer edge (nothing beside it on the outside) and stays hidden.
TEST(Sketch, CurvesOnASilhouetteShowFromTheirOpenSide) {
  const double floor_z = -130.0, top_z = -100.0;  // mm: in front of the default plane (forward -z)
  TriangleSoup soup;
  auto quad = [&](glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, glm::dvec3 d) {
    const auto i = uint32_t(soup.points.size());
    soup.points.insert(soup.points.end(), {a, b, c, d});
    soup.triangles.push_back({i, i + 1, i + 2});
    soup.triangles.push_back({i, i + 2, i + 3});
  };
  quad({0, 0, floor_z}, {100, 0, floor_z}, {100, 100, floor_z}, {0, 100, floor_z});      // floor, x 0..100
  quad({0, 0, top_z}, {0, 0, floor_z}, {0, 100, floor_z}, {0, 100, top_z});              // wall x = 0, edge-on
  quad({-100, 0, top_z}, {0, 0, top_z}, {0, 100, top_z}, {-100, 100, top_z});            // top, x -100..0
  quad({-100, 0, floor_z}, {-100, 0, top_z}, {-100, 100, top_z}, {-100, 100, floor_z});  // outer wall
  auto mesh = build_mesh(soup, LoadOptions{.repair = true});
  ASSERT_TRUE(mesh) << mesh.error();
  auto line_at = [](int id, double x, double z) {
    FeatureCurve c{.id = id, .type = FeatureCurveType::sharp, .closed = false, .points = {}};
    for (double y = 10.0; y <= 90.0; y += 1.0) c.points.push_back({x, y, z});
    return c;
  };
  FeatureCurveSet set;
  set.curves = {line_at(0, 0.0, floor_z), line_at(1, 0.0, top_z), line_at(2, -100.0, floor_z)};
  const ImagingPlane plane;
  const VisibilityIndex index(mesh->mesh, plane);
  const auto seen = visible_targets(set, plane, &mesh->mesh, &index);
  std::vector<int> ids;
  for (const auto& t : seen) {
    ids.push_back(t.feature_id);
    EXPECT_NEAR(t.curve.length(), 80.0, 1e-6) << "feature " << t.feature_id;  // whole: one run
  }
  EXPECT_EQ(ids, (std::vector<int>{0, 1}));
}

// A typed distance makes the offset exact at that distance; a connection to a curve that is not accepted is
// refused and changes nothing.
TEST(Sketch, TypedOffsetsAndRefusedAccepts) {
  const Panel& panel = bundled();
  auto strokes = read_stroke_file(source("tests/data/sketch/hood_loop.json").string());
  ASSERT_TRUE(strokes);
  SketchState state(ImagingPlane{}, visible_targets(panel.curves, ImagingPlane{}));
  const auto list = state.beautify(strokes->strokes[0]);
  ASSERT_TRUE(list);
  const Candidate& c = list->candidates.front();
  ASSERT_EQ(c.kind, CandidateKind::offset);
  for (const double typed : {12.0, 7.5, -4.0, 0.0}) {
    const auto t = state.set_offset(strokes->strokes[0], c, typed);
    ASSERT_TRUE(t) << t.error();
    EXPECT_EQ(t->kind, typed == 0.0 ? CandidateKind::overlap : CandidateKind::offset);
    EXPECT_EQ(t->param("offset_mm"), std::abs(typed));
    const PlanarCurve* target = nullptr;
    for (const auto& tc : state.targets())
      if (tc.feature_id == c.target.id) target = &tc.curve;
    ASSERT_TRUE(target);
    for (const auto& p : t->exact->sample(1.0))
      EXPECT_NEAR(target->closest(p).distance, std::abs(typed), kExactMm) << "typed " << typed;
  }
  Candidate bad = c;
  bad.kind = CandidateKind::connection;
  bad.joints = {JointRef{.curve = {CurveRef::Kind::stroke, 7}}};
  EXPECT_FALSE(state.accept(0, bad));
  EXPECT_TRUE(state.accepted().empty());
  EXPECT_FALSE(state.set_offset(strokes->strokes[0], bad, 3.0));  // a connection has no distance
  EXPECT_FALSE(state.close());                                    // nothing to close
}
