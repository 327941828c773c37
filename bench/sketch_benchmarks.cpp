// Benchmarks of the sketch stage (issue 15's targets): constrained candidates for one stroke against the bundled
// panel's feature curves and against 200 curves (<= 2 ms), the whole ranked list with the template readings,
// loop closing of six curves (<= 1 ms), projecting a 10,000-point loop onto a 1M-face panel (<= 10 ms after the
// index build, which is reported as a counter).
#include "benchmarks.hpp"
#include "rounded_rectangle.hpp"

#include "tapeline/geometry/features/feature_curves.hpp"
#include "tapeline/geometry/sketch/close_loop.hpp"
#include "tapeline/geometry/sketch/project_loop.hpp"
#include "tapeline/geometry/sketch/sketch.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace tapeline;

namespace {

constexpr double kPi = std::numbers::pi;

// The bundled panel's ground-truth feature curves as targets on the driver's plane. noisy: every point moved by up to
// ±0.02 mm in the plane first (as a scan's extracted curves are): no straight run is one piece any more.
std::vector<geometry::TargetCurve> bundled_targets(bool noisy = false) {
  auto set = geometry::read_feature_curves(TAPELINE_SOURCE_DIR "/assets/panel/ground_truth.json");
  if (!set) throw std::runtime_error(set.error());
  std::mt19937 rng(201);
  std::uniform_real_distribution<double> jitter(-0.02, 0.02);
  if (noisy)
    for (auto& c : set->curves)
      for (auto& q : c.points) q += glm::dvec3(jitter(rng), jitter(rng), 0.0);
  return geometry::visible_targets(*set, geometry::ImagingPlane{});
}

// 200 targets: the bundled 16 and 184 runs of 150 mm cut from them at random and moved about the panel by up to
// ±300 × ±100 mm (a scan's extraction gives many shorter curves, not 200 whole outlines).
std::vector<geometry::TargetCurve> two_hundred_targets(bool noisy) {
  auto base = bundled_targets(noisy);
  std::vector<geometry::TargetCurve> out = base;
  std::mt19937 rng(200);
  std::uniform_real_distribution<double> shift(-300.0, 300.0), where(0.0, 1.0);
  while (out.size() < 200) {
    geometry::TargetCurve t = base[out.size() % base.size()];
    const double from = where(rng) * std::max(0.0, t.curve.length() - 150.0);
    t.curve = t.curve.closed ? t.curve.trimmed(from, from + 150.0) : t.curve.trimmed(from, from + 150.0);
    const glm::dvec2 d(shift(rng), shift(rng) / 3.0);
    for (auto& p : t.curve.pieces) {
      p.a += d;
      p.b += d;
      p.center += d;
    }
    t.feature_id = int(out.size());
    out.push_back(std::move(t));
  }
  return out;
}

// A hand's stroke 15 mm outside the cluster hood's lower boundary, 120 mm long.
std::vector<glm::dvec2> hood_stroke() {
  std::vector<glm::dvec2> s;
  for (double x = -480; x <= -360; x += 1.0) s.push_back({x, 120.0 + 0.6 * std::sin(x / 15.0)});
  return s;
}

void BM_ConstrainedCandidates(benchmark::State& state) {
  const bool noisy = state.range(1) != 0;
  const auto targets = state.range(0) == 0 ? bundled_targets(noisy) : two_hundred_targets(noisy);
  std::vector<geometry::PlanarCurve> curves;
  for (const auto& t : targets) curves.push_back(t.curve);
  const geometry::OffsetTargets indexed(curves);
  const auto stroke = hood_stroke();
  std::size_t found = 0;
  for (auto _ : state) {
    auto offsets = geometry::offset_candidates(stroke, indexed);
    auto connection = geometry::tangent_connection(stroke, {}, &indexed);
    benchmark::DoNotOptimize(connection);
    found = offsets ? offsets->size() : 0;
  }
  state.counters["targets"] = double(targets.size());
  state.counters["offsets"] = double(found);
}
// Arguments: 0 = the bundled 16 curves, 200 = the 200; then 0 = as read, 1 = with the ±0.02 mm noise.
BENCHMARK(BM_ConstrainedCandidates)
    ->Args({0, 0})
    ->Args({200, 0})
    ->Args({0, 1})
    ->Args({200, 1})
    ->Unit(benchmark::kMillisecond);

// The whole ranked list of one stroke (template readings too) against the bundled panel's curves.
void BM_SketchBeautify(benchmark::State& state) {
  const geometry::SketchState sketch(geometry::ImagingPlane{}, bundled_targets());
  const auto stroke = geometry::stroke_from_points(hood_stroke());
  std::size_t n = 0;
  for (auto _ : state) {
    auto list = sketch.beautify(stroke);
    n = list ? list->candidates.size() : 0;
    benchmark::DoNotOptimize(list);
  }
  state.counters["candidates"] = double(n);
}
BENCHMARK(BM_SketchBeautify)->Unit(benchmark::kMillisecond);

// Six curves of a rounded hexagon as 1 mm polylines (as projected features' offsets are), shuffled, some
// reversed, their ends crossing or 2 mm short.
void BM_CloseLoop6(benchmark::State& state) {
  std::vector<geometry::LoopCurve> curves;
  for (int k = 0; k < 6; ++k) {
    std::vector<glm::dvec2> pts;
    const double a0 = k * kPi / 3 - (k % 2 ? 0.05 : -0.03), a1 = (k + 1) * kPi / 3 + (k % 2 ? 0.05 : -0.03);
    for (double a = a0; a <= a1; a += 1.0 / 120.0) pts.push_back(120.0 * glm::dvec2(std::cos(a), std::sin(a)));
    auto c = geometry::polyline_curve(pts, false);
    if (k % 3 == 1) c = c.reversed();
    curves.push_back({.curve = c, .exact = true, .name = "curve " + std::to_string(k)});
  }
  std::swap(curves[1], curves[4]);
  double area = 0;
  for (auto _ : state) {
    auto loop = geometry::close_loop(curves);
    if (!loop) {
      state.SkipWithError(loop.error().c_str());
      break;
    }
    area = loop->area_mm2;
  }
  state.counters["area_mm2"] = area;
}
BENCHMARK(BM_CloseLoop6)->Unit(benchmark::kMillisecond);

// A 10,000-point loop round the centre stack (a rounded rectangle 250 x 220 mm) onto the 1M-face panel.
void BM_ProjectLoop(benchmark::State& state) {
  const auto& mesh = bench::generated_panel(std::size_t(state.range(0)));
  const geometry::VisibilityIndex index(mesh, geometry::ImagingPlane{});
  const double r = 60.0, perimeter = 2 * (130 + 100) + 2 * kPi * r;
  const auto loop = test::rounded_rectangle({-105, 105}, {145, 325}, r, perimeter / 10'000.0);
  std::size_t crossings = 0, misses = 0;
  for (auto _ : state) {
    auto p = geometry::project_loop(mesh, index, loop);
    if (!p) {
      state.SkipWithError(p.error().c_str());
      break;
    }
    crossings = p->edge_crossings;
    misses = p->misses.size();
  }
  state.counters["faces"] = double(mesh.n_faces());
  state.counters["loop_points"] = double(loop.size());
  state.counters["crossings"] = double(crossings);
  state.counters["misses"] = double(misses);
  state.counters["index_ms"] = index.build_ms();
}
BENCHMARK(BM_ProjectLoop)->Arg(60'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

}  // namespace
