// Crash recovery (app/review/recovery.cpp): a run that ends without close() leaves its autosave marked open; the
// next start offers it in a dialog, draws nothing and overwrites nothing until it is answered; Recover takes the
// autosave in as one undoable change, Start fresh keeps it beside under another name. On lavapipe with the
// validation layer on, through the replay front-end.
#include "review/front_ends.hpp"

#include "golden.hpp"
#include "pen_driver.hpp"
#include "test_paths.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace tapeline::app {
namespace {

namespace fs = std::filesystem;

// The dialog frame: the app goldens' tolerance (antialiased text).
constexpr test::GoldenTolerance kAppFrame{.max_channel_diff = 8, .max_differing_fraction = 0.01};

std::string src(const std::string& rel) { return std::string(test::kSourceDir) + "/" + rel; }

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ReplayArgs args_for(const std::string& events, const std::string& autosave) {
  ReplayArgs a;
  a.app.mesh_path = src("assets/panel/panel.ply");
  a.app.curves_path = src("assets/panel/ground_truth.json");
  a.app.autosave_path = autosave;
  a.events = src("tests/data/app/" + events);
  a.validation = true;
  a.device_filter = "llvmpipe";
  return a;
}

// Plays the Fig. 11 flow (a stroke and a cut) with an autosave, then ends without close(): as a crash would.
Document run_and_crash(const std::string& autosave) {
  fs::remove_all(fs::path(autosave).parent_path());
  fs::create_directories(fs::path(autosave).parent_path());
  auto a = args_for("fig11_vent.jsonl", autosave);
  a.shots = fs::path(autosave).parent_path() / "shots";
  auto r = Replay::open(a);
  EXPECT_TRUE(r) << (r ? "" : r.error());
  if (!r) return {};
  EXPECT_TRUE((*r)->play_all());
  EXPECT_TRUE((*r)->app().flush_autosave());
  return (*r)->app().document();
}

using Pen = test_support::PenDriver;

TEST(Recovery, AfterACrashTheAutosaveIsOfferedAndRecoveredByATap) {
  const std::string autosave = std::string(test::kOutputDir) + "/app/recovery_crash/autosave.json";
  const Document saved = run_and_crash(autosave);
  ASSERT_EQ(saved.strokes.size(), 1u);
  ASSERT_EQ(saved.cuts.size(), 1u);
  ASSERT_TRUE(fs::exists(autosave + ".open")) << "a run that did not close leaves its marker";
  // The dialog names the autosave's time: a fixed one, in UTC, for the golden.
  constexpr std::time_t kWrittenAt = 1798254245;  // 2026-12-26 03:04:05 UTC
  const timespec times[2] = {{kWrittenAt, 0}, {kWrittenAt, 0}};
  ASSERT_EQ(::utimensat(AT_FDCWD, autosave.c_str(), times, 0), 0);
  ::setenv("TZ", "UTC", 1);
  ::tzset();
  const std::string bytes = bytes_of(autosave);

  auto r = Replay::open(args_for("empty.jsonl", autosave));
  ASSERT_TRUE(r) << r.error();
  App& app = (*r)->app();
  ASSERT_TRUE(app.recovery_offer());
  EXPECT_EQ(app.recovery_offer()->strokes, 1u);
  EXPECT_EQ(app.recovery_offer()->cuts, 1u);
  EXPECT_TRUE(app.recovery_offer()->problem.empty());
  EXPECT_EQ(app.recovery_offer()->written_at, "2026-12-26 03:04:05");
  EXPECT_TRUE(app.document().strokes.empty());
  // The pen does not draw while the offer is open, and nothing overwrites the offered file.
  Pen pen{app};
  app.ui_frame(pen.t);
  for (int i = 0; i <= 20; ++i) pen.at(app.plane_to_px({300.0 + 5.0 * i, 200.0}), i < 20);
  EXPECT_TRUE(app.document().strokes.empty()) << "drew under the recovery dialog";
  ASSERT_TRUE(app.flush_autosave());
  ASSERT_TRUE(app.close());
  EXPECT_EQ(bytes_of(autosave), bytes);
  EXPECT_TRUE(fs::exists(autosave + ".open")) << "an unanswered offer is made again at the next start";
  auto img = (*r)->render();
  ASSERT_TRUE(img) << img.error();
  auto golden = test::compare_golden(*img, "app_recovery_offer", kAppFrame);
  EXPECT_TRUE(golden.ok) << golden.message;

  // A tap on Recover: the document is the autosaved one, with its cut, as one undo step.
  pen.tap("recover");
  EXPECT_FALSE(app.recovery_offer());
  EXPECT_TRUE(app.recovered());
  EXPECT_TRUE(app.document() == saved);
  ASSERT_EQ(app.derived().cuts.size(), 1u);
  EXPECT_EQ(app.shown_move_out_mm(0), saved.cuts[0].move_out_mm) << "recovered sub-panels are where they were";
  ASSERT_TRUE(app.command({"undo", {}}, pen.t));
  EXPECT_TRUE(app.document().strokes.empty());
  ASSERT_TRUE(app.command({"redo", {}}, pen.t));
  EXPECT_TRUE(app.document() == saved);
  ASSERT_TRUE(app.close());
  EXPECT_FALSE(fs::exists(autosave + ".open")) << "a clean exit removes the marker";
  const auto m = (*r)->renderer().validation_messages();
  EXPECT_TRUE(m.empty()) << m.size() << " validation messages, first: " << (m.empty() ? "" : m.front());
  r->reset();

  // After a clean exit nothing is offered.
  auto again = Replay::open(args_for("empty.jsonl", autosave));
  ASSERT_TRUE(again) << again.error();
  EXPECT_FALSE((*again)->app().recovery_offer());
}

TEST(Recovery, StartFreshKeepsTheAutosaveBeside) {
  const std::string autosave = std::string(test::kOutputDir) + "/app/recovery_fresh/autosave.json";
  (void)run_and_crash(autosave);
  const std::string bytes = bytes_of(autosave);
  auto r = Replay::open(args_for("empty.jsonl", autosave));
  ASSERT_TRUE(r) << r.error();
  App& app = (*r)->app();
  ASSERT_TRUE(app.recovery_offer());
  Pen pen{app};
  app.ui_frame(pen.t);
  pen.tap("start_fresh");
  EXPECT_FALSE(app.recovery_offer());
  EXPECT_TRUE(app.document().strokes.empty());
  EXPECT_EQ(bytes_of(autosave + ".discarded.json"), bytes) << "nothing is lost by starting fresh";
  EXPECT_FALSE(app.command({"recover_autosave", {}}, pen.t)) << "answered once";
  // Now the pen draws (the Fig. 11 circle's first samples would do; a short line is enough) and autosaves.
  for (int i = 0; i <= 30; ++i) pen.at(app.plane_to_px({300.0 + 4.0 * i, 200.0}), i < 30);
  EXPECT_EQ(app.document().strokes.size(), 1u);
  ASSERT_TRUE(app.close());
  EXPECT_TRUE(fs::exists(autosave));
  EXPECT_FALSE(fs::exists(autosave + ".open"));
}

TEST(Recovery, WithoutAnUncleanExitOrWithRecoverNothingIsAsked) {
  const std::string autosave = std::string(test::kOutputDir) + "/app/recovery_flag/autosave.json";
  const Document saved = run_and_crash(autosave);
  auto a = args_for("empty.jsonl", autosave);
  a.app.recover = true;  // scripts: take it without asking
  auto r = Replay::open(a);
  ASSERT_TRUE(r) << r.error();
  EXPECT_FALSE((*r)->app().recovery_offer());
  EXPECT_TRUE((*r)->app().recovered());
  EXPECT_TRUE((*r)->app().document() == saved);
  EXPECT_FALSE((*r)->app().command({"discard_autosave", {}}, 0.0)) << "nothing on offer";
}

}  // namespace
}  // namespace tapeline::app
