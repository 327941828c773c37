// Cuts derived on a worker (app/review/background_change.cpp, AppOptions::background_cuts, as the window runs):
// the cut command returns at once, the app stays busy (no drawing, commands refused, views allowed) while frames go
// on, and the change taken in is the one a synchronous cut makes, bit for bit. Through the replay front-end on
// lavapipe with the validation layer on.
#include "review/front_ends.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace tapeline::app {
namespace {

std::string src(const std::string& rel) { return std::string(test::kSourceDir) + "/" + rel; }

ReplayArgs args_for(bool background) {
  ReplayArgs a;
  a.app.mesh_path = src("assets/panel/panel.ply");
  a.app.curves_path = src("assets/panel/ground_truth.json");
  a.app.background_cuts = background;
  a.events = src("tests/data/app/fig11_vent.jsonl");
  a.shots = std::string(test::kOutputDir) + "/app/background_shots";
  a.validation = true;
  a.device_filter = "llvmpipe";
  return a;
}

// Plays the Fig. 11 flow up to its circle (drawn, not yet cut).
std::unique_ptr<Replay> circle_drawn(bool background) {
  auto r = Replay::open(args_for(background));
  EXPECT_TRUE(r) << (r ? "" : r.error());
  if (!r) return nullptr;
  EXPECT_TRUE((*r)->play_until_shot("fig11_circle"));
  return std::move(*r);
}

TEST(BackgroundCut, TheWindowGoesOnWhileThePanelIsCut) {
  auto sync = circle_drawn(false);
  auto bg = circle_drawn(true);
  ASSERT_TRUE(sync && bg);
  App& a = bg->app();
  double t = 1e5;
  ASSERT_TRUE(sync->app().command({"cut", {}}, t));
  ASSERT_EQ(sync->app().derived().cuts.size(), 1u);

  ASSERT_TRUE(a.command({"cut", {}}, t));
  ASSERT_TRUE(a.busy()) << "the cut should run on the worker";
  EXPECT_TRUE(a.document().cuts.empty()) << "the document changes when the cut is taken in";
  // Meanwhile: frames render, the pen does not draw, changes are refused and views are not.
  const std::size_t strokes = a.document().strokes.size();
  PenInput p;
  p.tip = true;
  for (int i = 0; i < 10; ++i) {
    p.px = glm::dvec2(200.0 + 10.0 * i, 300.0);
    a.pen(p, t += 16.0);
  }
  p.tip = false;
  a.pen(p, t += 16.0);
  EXPECT_FALSE(a.command({"undo", {}}, t));
  EXPECT_NE(a.last_error().find("being cut"), std::string::npos) << a.last_error();
  EXPECT_TRUE(a.command({"orbit", {}}, t));
  EXPECT_TRUE(a.command({"driver_view", {}}, t));
  int frames = 0;
  const auto start = std::chrono::steady_clock::now();
  while (a.busy() && std::chrono::steady_clock::now() - start < std::chrono::seconds(120)) {
    a.ui_frame(t += 16.0);
    auto img = bg->render();
    ASSERT_TRUE(img) << img.error();
    ++frames;
  }
  ASSERT_FALSE(a.busy()) << "the cut did not finish in 120 s";
  std::printf("frames drawn while the panel was cut: %d\n", frames);
  EXPECT_EQ(a.document().strokes.size(), strokes) << "drew while busy";
  ASSERT_EQ(a.document().cuts.size(), 1u);
  EXPECT_EQ(a.selected_cut(), 0u);
  EXPECT_TRUE(a.document() == sync->app().document());
  // The same cut bit for bit.
  const auto& m = *a.derived().mesh;
  const auto& n = *sync->app().derived().mesh;
  ASSERT_EQ(m.n_faces(), n.n_faces());
  ASSERT_EQ(m.n_vertices(), n.n_vertices());
  for (auto v : m.vertices()) ASSERT_TRUE(m.point(v) == n.point(v)) << "vertex " << v.idx();
  EXPECT_EQ(a.derived().cuts[0].projected_area_mm2, sync->app().derived().cuts[0].projected_area_mm2);
  // Undo (nothing to cut: derived at once), and the app is usable afterwards.
  ASSERT_TRUE(a.command({"undo", {}}, t));
  a.finish_pending();
  EXPECT_TRUE(a.document().cuts.empty());
  EXPECT_TRUE(a.derived().cuts.empty());
  const auto msgs = bg->renderer().validation_messages();
  EXPECT_TRUE(msgs.empty()) << msgs.size() << " validation messages, first: " << (msgs.empty() ? "" : msgs.front());
}

}  // namespace
}  // namespace tapeline::app
