// Tapeline's benchmarks (Google Benchmark), run by `tapeline bench` and by `tapeline_bench`
// (`cmake --build build --target bench`). Panels of 1M and 4M faces are generated in memory on first use;
// the 1M-face files for the load benchmarks are written once into the build tree (not committed).
#include "benchmarks.hpp"

#include "tapeline/engine/renderer.hpp"
#include "tapeline/geometry/features/feature_curves.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/geometry/mesh/panel_generator.hpp"
#include "tapeline/geometry/scissor/scissor.hpp"
#include "tapeline/geometry/sketch/beautify.hpp"
#include "tapeline/geometry/sketch/offset_candidates.hpp"
#include "tapeline/input/hid_descriptor.hpp"
#include "tapeline/input/hid_recording.hpp"

#include <benchmark/benchmark.h>

#include <random>

#include <filesystem>
#include <map>

namespace fs = std::filesystem;
using namespace tapeline;

namespace {

fs::path bench_dir() {
  fs::path d = fs::path(TAPELINE_BENCH_DATA_DIR);
  fs::create_directories(d);
  return d;
}

// Generated panel meshes, cached per (faces, triangulation) for the process.
const geometry::PanelMesh& panel(size_t faces, geometry::Triangulation tri = geometry::Triangulation::cad) {
  static std::map<std::pair<size_t, int>, geometry::PanelMesh> cache;
  auto key = std::pair{faces, int(tri)};
  auto it = cache.find(key);
  if (it == cache.end()) {
    auto g = geometry::generate_panel(geometry::default_panel_design(), {.target_faces = faces, .triangulation = tri});
    if (!g) throw std::runtime_error(g.error());
    it = cache.emplace(key, std::move(g->mesh)).first;
  }
  return it->second;
}

// A file of the 1M-face panel in the given format, written once.
std::string panel_file(const std::string& ext, bool binary) {
  const fs::path p = bench_dir() / ("panel_1m" + std::string(binary ? "_bin" : "_ascii") + ext);
  if (!fs::exists(p)) {
    auto ok = geometry::save_mesh(panel(1'000'000), p.string(), {.binary = binary});
    if (!ok) throw std::runtime_error(ok.error());
  }
  return p.string();
}

void BM_RenderFrame1080p(benchmark::State& state) {
  const auto& mesh = panel(size_t(state.range(0)));
  static std::unique_ptr<engine::Renderer> renderer;
  if (!renderer) {
    auto r = engine::Renderer::create({.reuse_scene = false});  // every frame draws the panel (a view that moves)
    if (!r) {
      state.SkipWithError(r.error().c_str());
      return;
    }
    renderer = std::move(*r);
  }
  auto b = geometry::render_buffers(mesh);
  auto id = renderer->upload_mesh(b.positions, b.normals, b.indices);
  if (!id) {
    state.SkipWithError(id.error().c_str());
    return;
  }
  auto bb = geometry::bounding_box(mesh);
  engine::Frame f;
  f.camera =
      engine::orbit_camera({glm::vec3(bb.min), glm::vec3(bb.max)}, -35, 20, {0, 1, 0}, {0, 0, -1}, 1920.0f / 1080.0f);
  f.meshes.push_back({.mesh = *id});
  for (auto _ : state) {
    auto img = renderer->render(f, 1920, 1080);
    if (!img) {
      state.SkipWithError(img.error().c_str());
      break;
    }
    benchmark::DoNotOptimize(img->rgba.data());
  }
  renderer->release_mesh(*id);
  state.counters["faces"] = double(mesh.n_faces());
  state.SetLabel(renderer->device().name);
}
BENCHMARK(BM_RenderFrame1080p)
    ->Arg(60'000)
    ->Arg(1'000'000)
    ->Arg(4'000'000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_LoadMesh1M(benchmark::State& state, const std::string& ext, bool binary) {
  const std::string path = panel_file(ext, binary);
  for (auto _ : state) {
    geometry::PanelMesh mesh;
    auto m = geometry::load_mesh_into(path, mesh);
    if (!m) {
      state.SkipWithError(m.error().c_str());
      break;
    }
    benchmark::DoNotOptimize(mesh.n_faces());
  }
  state.counters["MB"] = double(fs::file_size(path)) / 1e6;
}
BENCHMARK_CAPTURE(BM_LoadMesh1M, stl_binary, std::string(".stl"), true)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_LoadMesh1M, ply_binary, std::string(".ply"), true)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_GeneratePanel(benchmark::State& state) {
  for (auto _ : state) {
    auto g = geometry::generate_panel(geometry::default_panel_design(), {.target_faces = size_t(state.range(0))});
    if (!g) {
      state.SkipWithError(g.error().c_str());
      break;
    }
    benchmark::DoNotOptimize(g->mesh.n_faces());
  }
}
BENCHMARK(BM_GeneratePanel)->Arg(60'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->Iterations(1);

// The paper's case: a glove-box-sized loop (300 × 150 mm, R30 corners) on the passenger face. The same loop
// at every size: the cost should follow the faces it crosses and encloses, not the mesh. Second argument: 0 the
// default options (snaps within 0.05 mm of the loop), 1 the former rule (5 % of the edge, no cap in mm).
void BM_Scissor(benchmark::State& state) {
  const geometry::ScissorOptions opt =
      state.range(1) == 0
          ? geometry::ScissorOptions{}
          : geometry::ScissorOptions{.snap_fraction = 0.05, .snap_max_mm = std::numeric_limits<double>::infinity()};
  const auto& original = panel(size_t(state.range(0)));
  auto loop = geometry::read_loop_json(TAPELINE_SOURCE_DIR "/assets/loops/glovebox.json");
  if (!loop) {
    state.SkipWithError(loop.error().c_str());
    return;
  }
  double index_ms = 0, angle = 180;
  size_t enclosed = 0, seam = 0, steiner = 0;
  geometry::ScissorResult::StepTimes steps;  // summed over the iterations
  for (auto _ : state) {
    state.PauseTiming();
    geometry::PanelMesh mesh = original;
    // A copy has no spare capacity; a loaded mesh has (see build_mesh).
    mesh.reserve(mesh.n_vertices() * 17 / 16 + 4096, mesh.n_edges() * 17 / 16 + 8192, mesh.n_faces() * 17 / 16 + 8192);
    geometry::VisibilityIndex index(mesh, loop->plane);
    state.ResumeTiming();
    auto r = geometry::scissor(mesh, index, *loop, opt);
    if (!r) {
      state.SkipWithError(r.error().message.c_str());
      break;
    }
    state.SetIterationTime(r->cut_ms / 1000.0);
    index_ms = index.build_ms();
    angle = std::min(angle, r->smallest_new_angle_deg);
    enclosed = r->subpanel_faces;
    seam = r->loop_vertices;
    steiner = r->steiner_points;
    for (auto [sum, t] : {std::pair{&steps.plan, r->step_ms.plan},
                          {&steps.insert, r->step_ms.insert},
                          {&steps.recover, r->step_ms.recover},
                          {&steps.delaunay, r->step_ms.delaunay},
                          {&steps.refine, r->step_ms.refine},
                          {&steps.separate, r->step_ms.separate},
                          {&steps.finish, r->step_ms.finish}})
      *sum += t;
  }
  state.counters["faces"] = double(original.n_faces());
  state.counters["index_ms"] = index_ms;
  state.counters["sub_faces"] = double(enclosed);
  state.counters["seam_verts"] = double(seam);
  state.counters["min_angle"] = angle;
  state.counters["steiner"] = double(steiner);
  const double n = double(std::max<std::int64_t>(1, state.iterations()));
  for (auto [name, sum] : {std::pair{"plan_ms", steps.plan},
                           {"insert_ms", steps.insert},
                           {"recover_ms", steps.recover},
                           {"delaunay_ms", steps.delaunay},
                           {"refine_ms", steps.refine},
                           {"separate_ms", steps.separate},
                           {"finish_ms", steps.finish}})
    state.counters[name] = sum / n;
}
BENCHMARK(BM_Scissor)
    ->ArgsProduct({{60'000, 1'000'000, 4'000'000}, {0, 1}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

// Feature-curve extraction on the CAD-like panels (issue target: <= 20 ms / 400 ms / 2 s at 60k / 1M / 4M)
// and on a 60k scan-like panel with 0.05 mm noise (the scale-aware path).
void BM_ExtractFeatures(benchmark::State& state) {
  const auto& mesh = panel(size_t(state.range(0)));
  std::size_t curves = 0;
  bool exact = false;
  for (auto _ : state) {
    auto set = geometry::extract_feature_curves(mesh);
    if (!set) {
      state.SkipWithError(set.error().c_str());
      return;
    }
    curves = set->curves.size();
    exact = set->exact_mesh;
  }
  state.counters["curves"] = double(curves);
  state.SetLabel(exact ? "exact path" : "scan path");
}
// 60k: 20 iterations, the first (cold: fresh pages for every table) weighs less in the mean than in 3.
BENCHMARK(BM_ExtractFeatures)->Arg(60'000)->Unit(benchmark::kMillisecond)->Iterations(20);
BENCHMARK(BM_ExtractFeatures)->Arg(1'000'000)->Arg(4'000'000)->Unit(benchmark::kMillisecond)->Iterations(3);

// The scan path: scan-like panels with 0.05 mm noise (seed 3, as the tests), at 60k and 1M faces.
void BM_ExtractFeaturesScan(benchmark::State& state) {
  static std::map<std::int64_t, geometry::GeneratedPanel> scans;
  auto it = scans.find(state.range(0));
  if (it == scans.end()) {
    auto scan =
        geometry::generate_panel(geometry::default_panel_design(), {.target_faces = std::size_t(state.range(0)),
                                                                    .seed = 3,
                                                                    .triangulation = geometry::Triangulation::scan,
                                                                    .scan_noise_mm = 0.05});
    if (!scan) {
      state.SkipWithError(scan.error().c_str());
      return;
    }
    it = scans.emplace(state.range(0), std::move(*scan)).first;
  }
  std::size_t curves = 0;
  for (auto _ : state) {
    auto set = geometry::extract_feature_curves(it->second.mesh);
    if (!set) {
      state.SkipWithError(set.error().c_str());
      return;
    }
    curves = set->curves.size();
  }
  state.counters["faces"] = double(it->second.mesh.n_faces());
  state.counters["curves"] = double(curves);
}
BENCHMARK(BM_ExtractFeaturesScan)->Arg(60'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->Iterations(1);

// Decoding real pen reports (the XP-Pen Artist 16 Pro pressure recording, 7,803 reports), items/s = reports/s.
void BM_DecodePenReports(benchmark::State& state) {
  auto rec = input::read_hid_recording(
      TAPELINE_SOURCE_DIR "/../shared/data/hid/recordings/xp-pen-artist-16-pro__0003-28bd-900a__pen-pressure.hid");
  if (!rec) {
    state.SkipWithError(rec.error().c_str());
    return;
  }
  auto d = input::parse_hid_descriptor(rec->descriptor);
  const auto layouts = input::pen_layouts(*d);
  const input::PenLayout* layout = nullptr;
  for (const auto& l : layouts)
    if (l.report_id == 7) layout = &l;
  if (!layout) {
    state.SkipWithError("no pen layout for report 7");
    return;
  }
  size_t n = 0;
  for (auto _ : state)
    for (const auto& e : rec->events) {
      auto s = input::decode_pen_report(*layout, e.bytes, e.time_us);
      benchmark::DoNotOptimize(s);
      ++n;
    }
  state.SetItemsProcessed(int64_t(n));
}
BENCHMARK(BM_DecodePenReports);

// All candidates for one 2,000-sample stroke (the budget: <= 1 ms). Arg 0: a rounded rectangle
// 300 x 120 mm with 6 mm fillets (a composite), 1: a circle R 80 mm, 2: a wavy free-form curve; each with
// a slow 0.3 mm hand wobble and 0.05 mm sensor noise per sample (a pen display at 200 Hz). Single thread.
void BM_Beautify2000(benchmark::State& state) {
  std::vector<glm::dvec2> pts;
  std::mt19937 rng(7);
  std::normal_distribution<double> jitter(0.0, 0.05);
  const int shape = int(state.range(0));
  for (int i = 0; i < 2000; ++i) {
    const double t = double(i) / 1999.0;
    glm::dvec2 p;
    if (shape == 1) {
      p = 80.0 * glm::dvec2(std::cos(2 * M_PI * t), std::sin(2 * M_PI * t));
    } else if (shape == 2) {
      p = {300.0 * t, 30.0 * std::sin(9.0 * t) + 12.0 * std::sin(23.0 * t)};
    } else {
      // Perimeter walk of a rounded rectangle.
      const double w = 300, h = 120, r = 6, straight = 2 * (w - 2 * r) + 2 * (h - 2 * r), per = straight + 2 * M_PI * r;
      double s = t * per;
      const double seg[8] = {w - 2 * r, M_PI * r / 2, h - 2 * r, M_PI * r / 2,
                             w - 2 * r, M_PI * r / 2, h - 2 * r, M_PI * r / 2};
      glm::dvec2 c[4] = {{w - r, r}, {w - r, h - r}, {r, h - r}, {r, r}};
      int k = 0;
      while (k < 7 && s > seg[k]) s -= seg[k++];
      const int side = k / 2;
      if (k % 2 == 0) {
        const glm::dvec2 a[4] = {{r, 0}, {w, r}, {w - r, h}, {0, h - r}}, d[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
        p = a[side] + s * d[side];
      } else {
        const double a0 = -M_PI / 2 + side * M_PI / 2 + s / r;
        p = c[side] + r * glm::dvec2(std::cos(a0), std::sin(a0));
      }
    }
    const glm::dvec2 wobble(0.3 * std::sin(40.0 * t + 1.0), 0.3 * std::cos(31.0 * t));
    pts.push_back(p + wobble + glm::dvec2(jitter(rng), jitter(rng)));
  }
  const auto stroke = geometry::stroke_from_points(pts);
  std::string best;
  for (auto _ : state) {
    auto list = geometry::beautify(stroke);
    if (!list) {
      state.SkipWithError(list.error().c_str());
      return;
    }
    best = list->candidates.front().label;
    benchmark::DoNotOptimize(list);
  }
  state.SetLabel(best);
}
BENCHMARK(BM_Beautify2000)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// Offset candidates of one 120 mm stroke drawn 15 mm outside the bundled panel's cluster-hood fillet boundary
// (with a 0.6 mm drift), against the bundled panel's 15 ground-truth feature curves on the driver's plane
// (indexed once, as the sketch state keeps them). Issue 15's target: 2 ms.
void BM_OffsetCandidates(benchmark::State& state) {
  const geometry::PanelDesign design = geometry::default_panel_design();
  auto panel = geometry::generate_panel(design, {.target_faces = 60'000});
  if (!panel) {
    state.SkipWithError(panel.error().c_str());
    return;
  }
  std::vector<geometry::PlanarCurve> curves;
  std::size_t hood = 0;
  for (const auto& c : panel->curves) {
    if (c.type == geometry::FeatureType::outline) continue;
    std::vector<glm::dvec2> uv;
    for (const auto& p : c.points) uv.push_back({p.x, p.y});
    if (c.source == "cluster_hood:outer_start") hood = curves.size();
    curves.push_back(geometry::polyline_curve(uv, c.closed));
  }
  const geometry::OffsetTargets targets(curves);
  const auto& t = targets.curves()[hood];
  std::vector<glm::dvec2> stroke;
  for (double s = 0; s <= 120.0; s += 1.0) {
    const glm::dvec2 tan = t.tangent(200.0 + s);
    stroke.push_back(t.point(200.0 + s) - (15.0 + 0.6 * std::sin(s / 15.0)) * glm::dvec2(-tan.y, tan.x));
  }
  std::size_t found = 0;
  for (auto _ : state) {
    auto list = geometry::offset_candidates(stroke, targets);
    benchmark::DoNotOptimize(list);
    found = list ? list->size() : 0;
  }
  state.counters["candidates"] = double(found);
}
BENCHMARK(BM_OffsetCandidates)->Unit(benchmark::kMillisecond);

}  // namespace

namespace tapeline::bench {

const geometry::PanelMesh& generated_panel(std::size_t faces) { return panel(faces); }

int run(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace tapeline::bench
