// The review app's frame while drawing: a pen sample into the App, its ImGui frame, the scene and an offscreen
// render at 1920x1080 of the bundled 60k-face panel with its feature curves, the ink and the panel — what the
// window does per frame, without the swapchain. Counter pen_to_ink_ms: from the sample's arrival to the finished
// frame that shows it (offscreen; a window adds the wait for its vsync slot and the compositor). Counter
// scene_passes_per_frame: the share of frames that drew the panel (the others started from the kept scene).
#include "review/app.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <memory>

namespace tapeline::bench {
namespace {

// Samples a stroke; the pen is lifted and the stroke undone after each (not timed), so the document stays small.
constexpr int kSamplesPerStroke = 200;

void BM_AppFrameWhileDrawing1080p(benchmark::State& state) {
  app::AppOptions o;
  o.mesh_path = std::string(TAPELINE_SOURCE_DIR) + "/assets/panel/panel.ply";
  o.curves_path = std::string(TAPELINE_SOURCE_DIR) + "/assets/panel/ground_truth.json";
  auto opened = app::App::open(o);
  if (!opened) {
    state.SkipWithError(opened.error().c_str());
    return;
  }
  app::App& a = **opened;
  a.set_viewport(1920, 1080);
  auto renderer = engine::Renderer::create({.msaa_samples = uint32_t(state.range(0)),
                                            .msaa_samples_on_cpu = uint32_t(state.range(0)),
                                            .reuse_scene = state.range(1) != 0});
  if (!renderer) {
    state.SkipWithError(renderer.error().c_str());
    return;
  }
  if (auto ok = a.attach(**renderer); !ok) {
    state.SkipWithError(ok.error().c_str());
    return;
  }
  double t = 0.0, latency_sum = 0.0;
  int i = 0;
  std::size_t frames = 0;
  for (auto _ : state) {
    const double s = double(i % kSamplesPerStroke);
    app::PenInput p;
    p.px = glm::dvec2(300.0 + 2.0 * s, 500.0 + 40.0 * std::sin(s * 0.05));
    p.tip = true;
    p.pressure = 0.5;
    const auto arrived = std::chrono::steady_clock::now();
    a.pen(p, t);
    a.ui_frame(t);
    auto frame = a.scene(**renderer);
    if (!frame) {
      state.SkipWithError(frame.error().c_str());
      break;
    }
    auto img = (*renderer)->render(*frame, 1920, 1080);
    if (!img) {
      state.SkipWithError(img.error().c_str());
      break;
    }
    latency_sum += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - arrived).count();
    ++frames;
    benchmark::DoNotOptimize(img->rgba.data());
    t += 5.0;
    if (++i % kSamplesPerStroke == 0) {
      state.PauseTiming();
      p.tip = false;
      a.pen(p, t);
      if (!a.document().strokes.empty()) (void)a.command({"undo", {}}, t);
      state.ResumeTiming();
    }
  }
  state.counters["pen_to_ink_ms"] = frames ? latency_sum / double(frames) : 0.0;
  const auto& stats = (*renderer)->stats();
  state.counters["scene_passes_per_frame"] = stats.frames ? double(stats.scene_passes) / double(stats.frames) : 0.0;
  renderer->reset();  // before the App's ImGui context
}
// Arguments: MSAA samples (4: what the app asks for on a GPU; 1: what it asks for on lavapipe, where multisampling
// is the largest cost at 1080p), then whether the renderer keeps the scene between frames (1, the app's way: a frame
// while drawing draws only curves and UI over it; 0: every frame draws the panel too, the cost of a frame while
// orbiting or moving a sub-panel out).
BENCHMARK(BM_AppFrameWhileDrawing1080p)
    ->Args({4, 1})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(3.0);

}  // namespace
}  // namespace tapeline::bench
