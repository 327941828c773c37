// The review app driven headless through the replay front-end (app/review/front_ends.hpp), on lavapipe with the
// validation layer on: the paper's Fig. 9 and Fig. 11 flows, undo and redo across a cut, save and load. Each
// test asserts on the document and the derived geometry, and compares key frames with goldens.
#include "review/front_ends.hpp"

#include "tapeline/app/session_io.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/geometry/sketch/stroke_io.hpp"

#include "golden.hpp"
#include "pen_driver.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

namespace tapeline::app {
namespace {

namespace fs = std::filesystem;
namespace g = geometry;

// The sub-panel's shadow on the plane equals the loop's area within the 0.1 %.
constexpr double kAreaTolerance = 1e-3;
// Key frames: the same tolerances as the render goldens' shaded views (antialiasing differences), with text.
constexpr test::GoldenTolerance kAppFrame{.max_channel_diff = 8, .max_differing_fraction = 0.01};

std::string src(const std::string& rel) { return std::string(test::kSourceDir) + "/" + rel; }
std::string out(const std::string& rel) { return std::string(test::kOutputDir) + "/app/" + rel; }

ReplayArgs args_for(const std::string& events) {
  ReplayArgs a;
  a.app.mesh_path = src("assets/panel/panel.ply");
  a.app.curves_path = src("assets/panel/ground_truth.json");
  a.events = src("tests/data/app/" + events);
  a.shots = out("shots");
  a.validation = true;
  a.device_filter = "llvmpipe";
  return a;
}

std::unique_ptr<Replay> open_replay(const ReplayArgs& a) {
  auto r = Replay::open(a);
  EXPECT_TRUE(r) << (r ? "" : r.error());
  return r ? std::move(*r) : nullptr;
}

void expect_golden(Replay& r, const std::string& name) {
  auto img = r.render();
  ASSERT_TRUE(img) << img.error();
  auto gr = test::compare_golden(*img, "app_" + name, kAppFrame);
  EXPECT_TRUE(gr.ok) << gr.message;
}

void expect_no_validation_messages(Replay& r) {
  const auto m = r.renderer().validation_messages();
  EXPECT_TRUE(m.empty()) << m.size() << " validation messages, first: " << (m.empty() ? "" : m.front());
}

// Every vertex and face of the derived mesh, bit for bit.
void expect_same_mesh(const g::PanelMesh& a, const g::PanelMesh& b) {
  ASSERT_EQ(a.n_vertices(), b.n_vertices());
  ASSERT_EQ(a.n_faces(), b.n_faces());
  for (auto v : a.vertices()) {
    const auto p = a.point(v), q = b.point(g::PanelMesh::VertexHandle(v.idx()));
    ASSERT_TRUE(p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) << "vertex " << v.idx();
  }
  for (auto f : a.faces()) {
    const auto h = g::PanelMesh::FaceHandle(f.idx());
    ASSERT_EQ(a.region(f), b.region(h)) << "face " << f.idx();
    ASSERT_EQ(a.status(f).deleted(), b.status(h).deleted()) << "face " << f.idx();
    auto ia = a.cfv_begin(f);
    auto ib = b.cfv_begin(h);
    for (int k = 0; k < 3; ++k, ++ia, ++ib) ASSERT_EQ(ia->idx(), ib->idx()) << "face " << f.idx();
  }
}

void expect_cut_area_matches_loop(const CutState& c) {
  EXPECT_NEAR(c.projected_area_mm2, c.loop.area_mm2, kAreaTolerance * c.loop.area_mm2);
  EXPECT_EQ(c.result.subpanel_boundary_loops, 1u);
}

TEST(ReviewApp, Fig9FlowOffsetsTypedClosedCutMovedOut) {
  auto r = open_replay(args_for("fig9_hood.jsonl"));
  ASSERT_TRUE(r);
  App& app = r->app();
  // Stroke 0 read as the offset of the hood's lower boundary, shown and not yet accepted.
  ASSERT_TRUE(r->play_until_shot("fig9_stroke0"));
  ASSERT_EQ(app.document().strokes.size(), 1u);
  EXPECT_FALSE(app.document().strokes[0].accepted);
  EXPECT_EQ(app.derived().readings[0].shown.kind, g::CandidateKind::offset);
  expect_golden(*r, "fig9_stroke0");
  // A barrel-button click shows the next reading, the second button the previous one.
  ASSERT_TRUE(r->play_until_shot("fig9_stroke0_next"));
  EXPECT_EQ(app.document().strokes[0].choice, 1u);
  // The offset typed as text into the ImGui field, Enter applies it.
  ASSERT_TRUE(r->play_until_shot("fig9_offset15"));
  EXPECT_EQ(app.document().strokes[0].choice, 0u);
  ASSERT_TRUE(app.document().strokes[0].offset_mm);
  EXPECT_EQ(*app.document().strokes[0].offset_mm, 15.0);
  EXPECT_EQ(app.derived().readings[0].shown.param("offset_mm"), 15.0);
  EXPECT_FALSE(app.document().strokes[0].accepted) << "Enter went to the field, not to the accept shortcut";
  expect_golden(*r, "fig9_offset15");
  // Three more strokes close the loop.
  ASSERT_TRUE(r->play_until_shot("fig9_closed"));
  ASSERT_EQ(app.document().strokes.size(), 4u);
  ASSERT_TRUE(app.derived().open_loop) << app.derived().open_loop_problem;
  EXPECT_EQ(app.derived().open_loop->order.size(), 4u);
  expect_golden(*r, "fig9_closed");
  // Cut and moved out by 40 mm (animated to its place).
  ASSERT_TRUE(r->play_until_shot("fig9_moved_out"));
  ASSERT_EQ(app.document().cuts.size(), 1u);
  EXPECT_EQ(app.document().cuts[0].move_out_mm, 40.0);
  EXPECT_EQ(app.shown_move_out_mm(0), 40.0);
  ASSERT_EQ(app.derived().cuts.size(), 1u);
  expect_cut_area_matches_loop(app.derived().cuts[0]);
  ASSERT_TRUE(r->play_all());
  EXPECT_EQ(r->refused(), 0u);
  expect_golden(*r, "fig9_orbit");
  expect_no_validation_messages(*r);
}

TEST(ReviewApp, AnOpenLoopSaysWhyAndShowsWhere) {
  auto r = open_replay(args_for("open_loop.jsonl"));
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->play_all());
  App& app = r->app();
  ASSERT_EQ(app.derived().open_curves.size(), 2u);
  EXPECT_FALSE(app.derived().open_loop);
  EXPECT_NE(app.derived().open_loop_problem.find("dangles"), std::string::npos) << app.derived().open_loop_problem;
  EXPECT_FALSE(app.command({"cut", {}}, 1e6)) << "an open loop does not cut";
  expect_golden(*r, "open_loop");  // the four free ends ringed in red
  expect_no_validation_messages(*r);
}

TEST(ReviewApp, Fig11CircleOnAFlatFaceCutsAnAirVent) {
  auto r = open_replay(args_for("fig11_vent.jsonl"));
  ASSERT_TRUE(r);
  App& app = r->app();
  ASSERT_TRUE(r->play_until_shot("fig11_circle"));
  const g::Candidate shown = app.derived().readings.at(0).shown;  // a copy: the cut re-derives the readings
  EXPECT_EQ(shown.kind, g::CandidateKind::circle) << shown.label;
  EXPECT_NEAR(shown.param("radius_mm"), 45.0, 1.0);  // drawn at R 45 mm with the hand's drift (0.6 mm)
  ASSERT_TRUE(r->play_all());
  ASSERT_EQ(app.derived().cuts.size(), 1u);
  const auto& cut = app.derived().cuts[0];
  expect_cut_area_matches_loop(cut);
  EXPECT_NEAR(cut.loop.area_mm2, std::numbers::pi * shown.param("radius_mm") * shown.param("radius_mm"),
              kAreaTolerance * cut.loop.area_mm2);
  expect_golden(*r, "fig11_vent");
  expect_no_validation_messages(*r);
}

TEST(ReviewApp, UndoAndRedoAcrossACut) {
  auto r = open_replay(args_for("undo_redo.jsonl"));
  ASSERT_TRUE(r);
  App& app = r->app();
  ASSERT_TRUE(r->play_until_shot("undo_before"));
  const Document before = app.document();
  const auto mesh_before = app.derived().mesh;
  ASSERT_EQ(before.cuts.size(), 1u);
  ASSERT_EQ(before.strokes.size(), 4u);
  // Ctrl+Z and two undo commands: the move-out, the cut and the last stroke are gone, and so is the cut mesh.
  ASSERT_TRUE(r->play_until_shot("undo_after_three"));
  EXPECT_EQ(app.document().cuts.size(), 0u);
  EXPECT_EQ(app.document().strokes.size(), 3u);
  EXPECT_FALSE(app.document().strokes.back().accepted);
  EXPECT_TRUE(app.derived().cuts.empty());
  EXPECT_EQ(app.derived().mesh->n_faces(), app.inputs().mesh->n_faces());
  EXPECT_EQ(app.redo_depth(), 3u);
  // Redo (a command, Ctrl+Y, a command): the same document and the same cut, bit for bit.
  ASSERT_TRUE(r->play_until_shot("undo_redone"));
  EXPECT_TRUE(app.document() == before);
  ASSERT_EQ(app.derived().cuts.size(), 1u);
  expect_same_mesh(*mesh_before, *app.derived().mesh);
  expect_no_validation_messages(*r);
}

TEST(ReviewApp, SaveThenLoadGivesTheSameCutBitForBit) {
  fs::create_directories(out(""));
  auto r = open_replay(args_for("fig9_hood.jsonl"));
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->play_all());
  const std::string path = out("fig9_session.json");
  ASSERT_TRUE(write_session(r->app().document(), path));
  AppOptions o;
  o.session_path = path;
  auto loaded = App::open(o);
  ASSERT_TRUE(loaded) << loaded.error();
  EXPECT_TRUE((*loaded)->document() == r->app().document());
  ASSERT_EQ((*loaded)->derived().cuts.size(), 1u);
  expect_same_mesh(*r->app().derived().mesh, *(*loaded)->derived().mesh);
  EXPECT_EQ((*loaded)->derived().cuts[0].loop.area_mm2, r->app().derived().cuts[0].loop.area_mm2);
  // The file itself round-trips.
  auto again = read_session(path);
  ASSERT_TRUE(again) << again.error();
  EXPECT_EQ(session_to_json(*again), session_to_json(r->app().document()));
}

// Counts of a feature set by type: {sharp, outline}.
std::pair<int, int> sharp_and_outlines(const g::FeatureCurveSet& set) {
  std::pair<int, int> n{0, 0};
  for (const auto& c : set.curves) {
    n.first += c.type == g::FeatureCurveType::sharp;
    n.second += c.type == g::FeatureCurveType::outline;
  }
  return n;
}

// A panel whose faces disagree on orientation (CGAL's cube-shuffled, in m): opened with --repair, the app works on
// the repaired cube (its 12 creases, no outline along split seams), and the session keeps the repair, so that it
// reopens on the same mesh.
TEST(ReviewApp, OpensABrokenPanelRepairedAndTheSessionKeepsIt) {
  fs::create_directories(out(""));
  AppOptions o;
  o.mesh_path = std::string(test::kCgalMeshes) + "/cube-shuffled.off";
  o.mesh_file.units = "m";
  auto raw = App::open(o);
  ASSERT_TRUE(raw) << raw.error();
  EXPECT_GT(sharp_and_outlines((*raw)->inputs().features).second, 0);  // the unjoined faces' edges
  EXPECT_FALSE((*raw)->document().mesh_repair_weld_mm);
  o.mesh_file.repair = true;
  auto fixed = App::open(o);
  ASSERT_TRUE(fixed) << fixed.error();
  EXPECT_EQ(sharp_and_outlines((*fixed)->inputs().features), std::make_pair(12, 0));
  ASSERT_TRUE((*fixed)->document().mesh_repair_weld_mm);
  EXPECT_EQ(*(*fixed)->document().mesh_repair_weld_mm, g::LoadOptions{}.weld_tolerance_mm);
  const std::string path = out("repaired_session.json");
  ASSERT_TRUE(write_session((*fixed)->document(), path));
  AppOptions again;
  again.session_path = path;
  auto reopened = App::open(again);
  ASSERT_TRUE(reopened) << reopened.error();
  EXPECT_TRUE((*reopened)->document() == (*fixed)->document());
  EXPECT_EQ((*reopened)->inputs().mesh->n_faces(), (*fixed)->inputs().mesh->n_faces());
  EXPECT_EQ(sharp_and_outlines((*reopened)->inputs().features), std::make_pair(12, 0));
}

TEST(ReviewApp, ExportsPanelSubPanelsLoopsAndTheView) {
  auto r = open_replay(args_for("fig9_hood.jsonl"));
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->play_all());
  App& app = r->app();
  const std::string dir = out("export");
  fs::remove_all(dir);
  ASSERT_TRUE(app.command({"export", dir}, 1e6)) << app.last_error();
  for (const char* f : {"panel.ply", "subpanel_0.ply", "loops.obj", "loops.json", "view.png"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  // The panel and the sub-panel together are the cut mesh: every face, the whole area; the sub-panel moved out by
  // its move-out along its normal.
  auto panel = g::load_mesh(dir + "/panel.ply");
  auto sub = g::load_mesh(dir + "/subpanel_0.ply");
  ASSERT_TRUE(panel && sub);
  const auto& mesh = *app.derived().mesh;
  EXPECT_EQ(panel->mesh.n_faces() + sub->mesh.n_faces(), mesh.n_faces());
  EXPECT_NEAR(g::surface_area(panel->mesh) + g::surface_area(sub->mesh), g::surface_area(mesh), 1e-6);
  const auto& cut = app.derived().cuts[0];
  const auto in_place = g::extract_region(mesh, cut.result.subpanel_region);
  ASSERT_EQ(in_place.n_vertices(), sub->mesh.n_vertices());
  const glm::dvec3 moved = cut.result.average_normal * 40.0;
  // PLY stores floats of the moved positions (binary PLY: doubles in, float32 out), mm.
  constexpr double kPlyFloatMm = 1e-4;
  for (auto v : in_place.vertices()) {
    const glm::dvec3 want = g::to_glm(in_place.point(v)) + moved;
    const glm::dvec3 got = g::to_glm(sub->mesh.point(g::PanelMesh::VertexHandle(v.idx())));
    ASSERT_LT(glm::length(got - want), kPlyFloatMm) << "vertex " << v.idx();
  }
  EXPECT_TRUE(app.document().cuts.size() == 1u);  // exporting changed nothing
}

TEST(ReviewApp, LifeSizeModeShowsAMillimetreAsAMillimetreOfGlass) {
  // A 27-inch 4K pen display: 3840 px across 597 mm of glass.
  constexpr double kPxPerMm = 3840.0 / 597.0;
  auto a = args_for("empty.jsonl");
  a.app.px_per_mm = kPxPerMm;
  auto r = open_replay(a);
  ASSERT_TRUE(r);
  App& app = r->app();
  ASSERT_TRUE(app.command({"life_size", {}}, 0.0)) << app.last_error();
  const glm::dvec2 p0 = app.plane_to_px({-100.0, 200.0}), p1 = app.plane_to_px({0.0, 200.0});
  const glm::dvec2 q1 = app.plane_to_px({-100.0, 300.0});
  // float camera matrices: 1e-4 of the width
  EXPECT_NEAR(glm::length(p1 - p0), 100.0 * kPxPerMm, 0.1);
  EXPECT_NEAR(glm::length(q1 - p0), 100.0 * kPxPerMm, 0.1);
  // Pen positions map back to the same millimetres.
  const auto back = app.px_to_plane(p1);
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->x, 0.0, 1e-3);
  EXPECT_NEAR(back->y, 200.0, 1e-3);
  ASSERT_TRUE(app.command({"life_size", {}}, 1.0));  // and back to the fitted view
  EXPECT_LT(glm::length(app.plane_to_px({0.0, 200.0}) - app.plane_to_px({-100.0, 200.0})), 100.0 * kPxPerMm);
  // Without the display's size there is no life-size mode, and the message says why.
  auto plain = open_replay(args_for("empty.jsonl"));
  ASSERT_TRUE(plain);
  auto refused = plain->app().command({"life_size", {}}, 0.0);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("physical size is unknown"), std::string::npos) << refused.error();
}

TEST(ReviewApp, BarrelButtonsClickLongPressAndDrag) {
  auto r = open_replay(args_for("empty.jsonl"));
  ASSERT_TRUE(r);
  App& app = r->app();
  auto strokes = g::read_stroke_file(src("tests/data/sketch/hood_loop.json"));
  ASSERT_TRUE(strokes) << strokes.error();
  double t = 0.0;
  auto pen = [&](glm::dvec2 px, bool tip, bool b1 = false, bool b2 = false) {
    PenInput p;
    p.px = px;
    p.tip = tip;
    p.barrel1 = b1;
    p.barrel2 = b2;
    app.pen(p, t);
    app.ui_frame(t);
  };
  for (const auto& s : strokes->strokes[0].samples) {
    pen(app.plane_to_px(s.position), true);
    t += 5.0;
  }
  const glm::dvec2 rest = app.plane_to_px(strokes->strokes[0].samples.back().position);
  pen(rest, false);
  ASSERT_EQ(app.document().strokes.size(), 1u);
  const std::size_t n = app.derived().readings[0].list.candidates.size();
  ASSERT_GE(n, 3u);
  // A click (press and release within the slop): the next reading.
  pen(rest, false, true);
  t += 100.0;
  pen(rest, false, false);
  EXPECT_EQ(app.document().strokes[0].choice, 1u);
  // A long press of the same button: the previous one; the second button: the previous one too.
  pen(rest, false, true);
  t += 800.0;
  pen(rest, false, false);
  EXPECT_EQ(app.document().strokes[0].choice, 0u);
  pen(rest, false, false, true);
  t += 100.0;
  pen(rest, false, false, false);
  EXPECT_EQ(app.document().strokes[0].choice, n - 1) << "wraps from the first to the last";
  // A drag with barrel 1 orbits and changes no reading.
  pen(rest, false, true);
  for (int i = 1; i <= 10; ++i) {
    t += 16.0;
    pen(rest + glm::dvec2(8.0 * i, 0.0), false, true);
  }
  pen(rest + glm::dvec2(80.0, 0.0), false, false);
  EXPECT_EQ(app.view_mode(), ViewMode::orbit);
  EXPECT_EQ(app.document().strokes[0].choice, n - 1);
}

// The stylus on the panel's widgets, as on screen: a tap into the offset field and typed text; a drag of the
// distance (the curve follows, one undo step); a tap on Cut.
TEST(ReviewApp, StylusTapsTheOffsetFieldAndDragsTheDistance) {
  auto r = open_replay(args_for("fig9_hood.jsonl"));
  ASSERT_TRUE(r);
  App& app = r->app();
  ASSERT_TRUE(r->play_until_shot("fig9_stroke0"));
  test_support::PenDriver driver{app};
  double& t = driver.t;
  auto pen = [&](glm::dvec2 px, bool tip) { driver.at(px, tip); };
  auto field = app.widget_rect("offset_field");
  ASSERT_TRUE(field);
  // The text part is the left of the field (the step buttons are at its right end).
  const glm::dvec2 in_field(field->first.x + 0.25 * (field->second.x - field->first.x),
                            0.5 * (field->first.y + field->second.y));
  pen(in_field, false);
  pen(in_field, true);
  pen(in_field, false);
  app.key({"A", true}, t);  // select all, as a user would before typing
  app.ui_frame(t);
  app.text({"20"}, t);
  app.ui_frame(t);
  app.key({"Enter"}, t);
  app.ui_frame(t);
  app.ui_frame(t + 16.0);
  ASSERT_TRUE(app.document().strokes[0].offset_mm);
  EXPECT_EQ(*app.document().strokes[0].offset_mm, 20.0);
  EXPECT_FALSE(app.document().strokes[0].accepted);
  // Drag the distance 100 px to the right in ten moves: 0.05 mm a pixel.
  const std::size_t undo = app.undo_depth();
  auto drag = app.widget_rect("offset_drag");
  ASSERT_TRUE(drag);
  const glm::dvec2 at = 0.5 * (drag->first + drag->second);
  pen(at, false);
  pen(at, true);
  for (int i = 1; i <= 10; ++i) pen(at + glm::dvec2(10.0 * i, 0.0), true);
  pen(at + glm::dvec2(100.0, 0.0), false);
  ASSERT_TRUE(app.document().strokes[0].offset_mm);
  EXPECT_NEAR(*app.document().strokes[0].offset_mm, 25.0, 1.0);
  EXPECT_EQ(app.derived().readings[0].shown.param("offset_mm"), *app.document().strokes[0].offset_mm);
  EXPECT_EQ(app.undo_depth(), undo + 1) << "one drag, one undo step";
  ASSERT_TRUE(app.command({"undo", {}}, t));
  EXPECT_EQ(*app.document().strokes[0].offset_mm, 20.0);
}

// Four taps on the calibration targets with a tablet that reads 2 % large and shifted (a pen display's parallax
// and mounting): afterwards its samples land where the pen is, and the calibration is saved and read back.
TEST(ReviewApp, TabletCalibrationByFourTaps) {
  fs::create_directories(out(""));
  const std::string mapping = out("display_mapping.json");
  fs::remove(mapping);
  auto a = args_for("empty.jsonl");
  a.app.mapping_path = mapping;
  auto r = open_replay(a);
  ASSERT_TRUE(r);
  App& app = r->app();
  const glm::dvec2 size(a.width, a.height);
  // Where the tablet reports a pen that touches window pixel q.
  auto reads = [&](glm::dvec2 q) { return (q / size - 0.5) * 1.02 + 0.5 + glm::dvec2(0.011, -0.007); };
  double t = 0.0;
  auto tap = [&](glm::dvec2 tablet) {
    for (bool tip : {false, true, false}) {
      PenInput p;
      p.tablet = tablet;
      p.tip = tip;
      app.pen(p, t += 20.0);
      app.ui_frame(t);
    }
  };
  ASSERT_TRUE(app.command({"calibrate", {}}, t));
  EXPECT_TRUE(app.calibrating());
  for (const auto& target : app.calibration_targets()) tap(reads(target));
  EXPECT_FALSE(app.calibrating());
  EXPECT_TRUE(app.document().strokes.empty()) << "calibration taps draw nothing";
  // The pen at (300, 500) px now maps there (an affine error is corrected exactly; float-free arithmetic).
  constexpr double kCalibratedPx = 1e-6;
  for (const glm::dvec2 q : {glm::dvec2(300, 500), glm::dvec2(1000, 100), glm::dvec2(640, 400)}) {
    const glm::dvec2 t2 = reads(q);
    const auto m = app.display_mapping().map({t2.x, t2.y});
    EXPECT_NEAR(m.x, q.x, kCalibratedPx);
    EXPECT_NEAR(m.y, q.y, kCalibratedPx);
  }
  // Saved, and read back by the next start.
  ASSERT_TRUE(fs::exists(mapping));
  auto again = open_replay(a);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->app().display_mapping().calibration, app.display_mapping().calibration);
}

TEST(ReviewApp, TwoSubPanelsEachMovedOnItsOwn) {
  auto r = open_replay(args_for("fig11_vent.jsonl"));
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->play_all());
  App& app = r->app();
  // A second vent beside the first, drawn with the pen.
  double t = 1e5;
  for (int i = 0; i <= 200; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 190.0;  // a little past the start, as a hand closes a circle
    PenInput p;
    p.px = app.plane_to_px({560.0 + 35.0 * std::cos(a), 215.0 + 35.0 * std::sin(a)});
    p.tip = true;
    app.pen(p, t += 5.0);
  }
  PenInput up;
  up.tip = false;
  app.pen(up, t += 5.0);
  app.ui_frame(t);
  ASSERT_EQ(app.document().strokes.size(), 2u);
  ASSERT_TRUE(app.command({"cut", {}}, t)) << app.last_error();
  ASSERT_EQ(app.derived().cuts.size(), 2u);
  EXPECT_EQ(app.selected_cut(), 1u) << "a new cut selects itself";
  ASSERT_TRUE(app.command({"select_subpanel", 0.0}, t));
  ASSERT_TRUE(app.command({"move_out", 10.0}, t));
  ASSERT_TRUE(app.command({"toggle_subpanel", {}}, t));
  EXPECT_EQ(app.document().cuts[0].move_out_mm, 35.0);
  EXPECT_TRUE(app.document().cuts[0].hidden);
  EXPECT_EQ(app.document().cuts[1].move_out_mm, 0.0);
  EXPECT_FALSE(app.document().cuts[1].hidden);
  EXPECT_FALSE(app.command({"select_subpanel", 2.0}, t));
  for (const auto& c : app.derived().cuts) expect_cut_area_matches_loop(c);
}

TEST(ReviewApp, FailedCommandsLeaveTheDocumentAsItWas) {
  auto r = open_replay(args_for("fig11_vent.jsonl"));
  ASSERT_TRUE(r);
  App& app = r->app();
  ASSERT_TRUE(r->play_until_shot("fig11_circle"));
  const Document before = app.document();
  const std::size_t undo = app.undo_depth();
  for (const CommandInput& c :
       {CommandInput{"set_offset", 5.0}, CommandInput{"choose", 99.0}, CommandInput{"put_back", {}},
        CommandInput{"redo", {}}, CommandInput{"edit_offset", {}}, CommandInput{"move_out", 10.0}}) {
    auto ok = app.command(c, 1e6);
    EXPECT_FALSE(ok) << c.name << " should be refused here";
    if (!ok) {
      EXPECT_EQ(app.last_error(), ok.error());
    }
    EXPECT_TRUE(app.document() == before) << c.name;
    EXPECT_EQ(app.undo_depth(), undo) << c.name;
  }
}

TEST(ReviewApp, SessionsForAnotherPanelOrVersionAreRefused) {
  fs::create_directories(out(""));
  auto r = open_replay(args_for("fig11_vent.jsonl"));
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->play_all());
  std::string text = session_to_json(r->app().document());
  // A panel whose bytes changed: the hash does not match.
  const std::string copy = out("panel_copy.ply");
  fs::copy_file(src("assets/panel/panel.ply"), copy, fs::copy_options::overwrite_existing);
  Document d = r->app().document();
  d.mesh_path = copy;
  ASSERT_TRUE(write_session(d, out("copy_session.json")));
  {
    std::FILE* f = std::fopen(copy.c_str(), "ab");
    ASSERT_TRUE(f);
    std::fputs("\n", f);
    std::fclose(f);
  }
  AppOptions o;
  o.session_path = out("copy_session.json");
  auto changed = App::open(o);
  ASSERT_FALSE(changed);
  EXPECT_NE(changed.error().find("has changed since it was saved"), std::string::npos) << changed.error();
  // Truncated, a later version, a choice past the list.
  EXPECT_FALSE(parse_session(text.substr(0, text.size() / 2), "half.json"));
  std::string v2 = text;
  v2.replace(v2.find("\"version\": 1"), 12, "\"version\": 2");
  auto later = parse_session(v2, "v2.json");
  ASSERT_FALSE(later);
  EXPECT_NE(later.error().find("session version 2 is not supported"), std::string::npos) << later.error();
}

}  // namespace
}  // namespace tapeline::app
