// tapeline — command-line entry point. All lengths are millimetres.
#include "pen_commands.hpp"
#include "review/export_document.hpp"
#include "review/front_ends.hpp"
#include "scene.hpp"
#include "sketch_commands.hpp"
#include "viewer.hpp"
#ifdef TAPELINE_HAS_BENCH
#include "benchmarks.hpp"
#endif

#include "tapeline/app/events.hpp"
#include "tapeline/engine/renderer.hpp"
#include "tapeline/geometry/features/feature_curves.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/geometry/mesh/panel_generator.hpp"
#include "tapeline/geometry/scissor/scissor.hpp"
#include "tapeline/geometry/sketch/stroke_io.hpp"
#include "tapeline/input/usb_devices.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

namespace {

using namespace tapeline;

int fail(const std::string& message) {
  std::cerr << "tapeline: " << message << "\n";
  return 1;
}

struct RenderArgs {
  app::MeshFileArgs file;
  std::string mesh, curves, view = "driver", size = "1600x900", out, device;
  bool wireframe = false, validation = false;
};

int run_render(const RenderArgs& a) {
  auto view = app::parse_view(a.view);
  if (!view) return fail(view.error());
  auto size = app::parse_size(a.size);
  if (!size) return fail(size.error());
  geometry::PanelMesh mesh;
  if (auto loaded = app::load_command_mesh(a.mesh, a.file, mesh); !loaded) return fail(loaded.error());
  std::vector<engine::CurveDraw> curves;
  if (!a.curves.empty()) {
    auto c = app::load_curves(a.curves);
    if (!c) return fail(c.error());
    curves = std::move(*c);
  }
  auto renderer = engine::Renderer::create({.validation = a.validation, .device_filter = a.device});
  if (!renderer) return fail(renderer.error());
  auto buffers = geometry::render_buffers(mesh);
  auto id = (*renderer)->upload_mesh(buffers.positions, buffers.normals, buffers.indices);
  if (!id) return fail(id.error());
  const auto [w, h] = *size;
  engine::Frame frame;
  frame.camera = app::make_camera(*view, app::to_bounds(geometry::bounding_box(mesh)), mesh.axes, float(w) / float(h));
  frame.meshes.push_back({.mesh = *id, .wireframe = a.wireframe});
  frame.curves = std::move(curves);
  auto image = (*renderer)->render(frame, w, h);
  if (!image) return fail(image.error());
  if (auto ok = engine::write_png(*image, a.out); !ok) return fail(ok.error());
  std::cout << "wrote " << a.out << " (" << w << "x" << h << ", " << mesh.n_faces() << " faces, device "
            << (*renderer)->device().name << ")\n";
  return 0;
}

struct CutArgs {
  std::string mesh, loop, out;
  app::MeshFileArgs file;
  double move_out = 0.0;
  bool has_move_out = false;
  double snap = geometry::ScissorOptions{}.snap_fraction;
  double snap_max_mm = geometry::ScissorOptions{}.snap_max_mm;
  double min_angle_deg = geometry::ScissorOptions{}.min_angle_deg;
  double refine_angle_deg = geometry::ScissorOptions{}.refine_min_angle_deg;
};

int run_cut(const CutArgs& a) {
  namespace fs = std::filesystem;
  geometry::PanelMesh mesh;
  if (auto loaded = app::load_command_mesh(a.mesh, a.file, mesh); !loaded) return fail(loaded.error());
  auto loop = geometry::read_loop_json(a.loop);
  if (!loop) return fail(loop.error());
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) return fail(a.out + ": cannot create folder (" + ec.message() + ")");
  geometry::VisibilityIndex index(mesh, loop->plane);
  auto cut = geometry::scissor(mesh, index, *loop,
                               {.min_angle_deg = a.min_angle_deg,
                                .snap_fraction = a.snap,
                                .snap_max_mm = a.snap_max_mm,
                                .refine_min_angle_deg = a.refine_angle_deg});
  if (!cut) return fail(a.loop + ": " + cut.error().message);
  const auto& r = *cut;
  auto save = [&](const geometry::PanelMesh& m, const std::string& name) -> bool {
    auto ok = geometry::save_mesh(m, (fs::path(a.out) / name).string());
    if (!ok) fail(ok.error());
    return ok.has_value();
  };
  const double projected_area = geometry::region_projected_area(mesh, r.subpanel_region, loop->plane);
  const auto panel = geometry::extract_region(mesh, r.subpanel_region, /*invert=*/true);
  const auto sub = geometry::extract_region(mesh, r.subpanel_region);
  if (!save(panel, "panel.ply") || !save(sub, "subpanel.ply")) return 1;
  if (a.has_move_out) {
    geometry::move_region(mesh, &index, r.subpanel_region, r.average_normal * a.move_out);
    if (!save(geometry::extract_region(mesh, r.subpanel_region), "subpanel_moved.ply")) return 1;
  }
  nlohmann::ordered_json j;
  j["mesh"] = a.mesh;
  j["loop"] = a.loop;
  j["before"] = {{"faces", r.faces_before}, {"vertices", r.vertices_before}, {"area_mm2", r.area_before}};
  j["panel"] = {{"faces", panel.n_faces()}, {"vertices", panel.n_vertices()}, {"area_mm2", r.area_panel}};
  j["subpanel"] = {{"faces", sub.n_faces()},
                   {"vertices", sub.n_vertices()},
                   {"area_mm2", r.area_subpanel},
                   {"projected_area_mm2", projected_area},
                   {"boundary_loops", r.subpanel_boundary_loops},
                   {"region", r.subpanel_region}};
  j["average_normal"] = {r.average_normal.x, r.average_normal.y, r.average_normal.z};
  j["move_out_mm"] = a.has_move_out ? a.move_out : 0.0;
  j["seam_vertices"] = r.loop_vertices;
  j["new_vertices"] = r.new_vertices;
  j["smallest_new_angle_deg"] = r.smallest_new_angle_deg;
  j["largest_snap_mm"] = r.largest_snap_mm;
  j["snapped_points"] = r.snapped_points;
  j["min_angle_deg"] = a.min_angle_deg;
  j["refine_angle_deg"] = a.refine_angle_deg;
  j["snap_max_mm"] = std::isfinite(a.snap_max_mm) ? nlohmann::ordered_json(a.snap_max_mm) : nlohmann::ordered_json();
  j["faces_under_min_angle"] = r.faces_under_bound;
  auto& tight = j["tight_spots"] = nlohmann::ordered_json::array();
  for (const auto& t : r.tight_spots)
    tight.push_back({{"uv", {t.uv.x, t.uv.y}}, {"angle_deg", t.angle_deg}, {"loop_segment", t.loop_point}});
  j["cut_ms"] = r.cut_ms;
  j["index_build_ms"] = index.build_ms();
  if (auto ok = geometry::write_text_atomic((fs::path(a.out) / "report.json").string(), j.dump(2) + "\n"); !ok)
    return fail(ok.error());
  std::cout << "cut " << sub.n_faces() << " faces (" << r.area_subpanel << " mm^2) out of " << r.faces_before << " in "
            << r.cut_ms << " ms; smallest new angle " << r.smallest_new_angle_deg << " deg; wrote " << a.out
            << "/{panel,subpanel" << (a.has_move_out ? ",subpanel_moved" : "") << "}.ply and report.json\n";
  if (r.faces_under_bound > 0 && !r.tight_spots.empty()) {
    const auto& t = r.tight_spots.front();
    std::cerr << a.loop << ": warning: " << r.faces_under_bound << " face(s) under " << a.min_angle_deg
              << " deg kept (smallest " << r.smallest_new_angle_deg << " deg): the loop meets the mesh at "
              << t.angle_deg << " deg near (" << t.uv.x << ", " << t.uv.y << ") on segment " << t.loop_point << " ("
              << r.tight_spots.size() << " such spot(s), listed in report.json)\n";
  } else if (r.faces_under_bound > 0) {
    std::cerr << a.loop << ": warning: " << r.faces_under_bound << " face(s) under " << a.min_angle_deg
              << " deg kept (smallest " << r.smallest_new_angle_deg << " deg; the refinement's budget ran out)\n";
  }
  return 0;
}

struct FeaturesArgs {
  std::string mesh, out, png, import_file, mode = "auto";
  app::MeshFileArgs file;
  double snap_tolerance = 1.0;
};

int run_features(const FeaturesArgs& a) {
  geometry::PanelMesh mesh;
  if (auto loaded = app::load_command_mesh(a.mesh, a.file, mesh); !loaded) return fail(loaded.error());
  geometry::FeatureCurveSet set;
  if (!a.import_file.empty()) {
    auto r = geometry::import_feature_curves(a.import_file, mesh, {.snap_tolerance_mm = a.snap_tolerance});
    if (!r) return fail(r.error());
    for (const auto& w : r->warnings) std::cerr << "tapeline: " << a.import_file << ": " << w << "\n";
    std::cout << "imported " << r->set.curves.size() << " curves (" << r->points << " points, largest snap "
              << r->max_distance_mm << " mm)\n";
    set = std::move(r->set);
  } else {
    geometry::FeatureOptions o;
    o.mode = a.mode == "exact"  ? geometry::FeatureMode::exact
             : a.mode == "scan" ? geometry::FeatureMode::scan
                                : geometry::FeatureMode::automatic;
    auto r = geometry::extract_feature_curves(mesh, o);
    if (!r) return fail(a.mesh + ": " + r.error());
    set = std::move(*r);
    std::size_t counts[4] = {};
    for (const auto& c : set.curves) ++counts[int(c.type)];
    std::cout << "extracted " << set.curves.size() << " curves (" << counts[0] << " sharp, " << counts[1]
              << " fillet boundaries, " << counts[2] << " outline) in " << set.extract_ms << " ms ("
              << (set.exact_mesh ? "exact" : "scan") << " path, median dihedral " << set.median_dihedral_deg
              << " deg)\n";
  }
  if (!a.out.empty()) {
    if (auto ok = geometry::write_text_atomic(a.out, geometry::feature_curves_json(set)); !ok) return fail(ok.error());
    std::cout << "wrote " << a.out << "\n";
  }
  if (!a.png.empty()) {
    auto renderer = engine::Renderer::create({});
    if (!renderer) return fail(renderer.error());
    auto buffers = geometry::render_buffers(mesh);
    auto id = (*renderer)->upload_mesh(buffers.positions, buffers.normals, buffers.indices);
    if (!id) return fail(id.error());
    engine::Frame frame;
    frame.camera = app::make_camera({app::ViewSpec::Kind::driver}, app::to_bounds(geometry::bounding_box(mesh)),
                                    mesh.axes, 1600.0f / 900.0f);
    frame.meshes.push_back({.mesh = *id});
    for (const auto& c : set.curves) {
      engine::CurveDraw d;
      d.closed = c.closed;
      d.color = app::curve_color(geometry::to_string(c.type));
      d.width_px = 2.5f;
      for (const auto& p : c.points) d.points.emplace_back(float(p.x), float(p.y), float(p.z));
      frame.curves.push_back(std::move(d));
    }
    auto image = (*renderer)->render(frame, 1600, 900);
    if (!image) return fail(image.error());
    if (auto ok = engine::write_png(*image, a.png); !ok) return fail(ok.error());
    std::cout << "wrote " << a.png << "\n";
  }
  return 0;
}

// `tapeline bench`: the same benchmarks as tapeline_bench (bench/), selected by a regular expression.
int run_bench(const std::string& filter, bool list, const std::string& out) {
#ifdef TAPELINE_HAS_BENCH
  std::vector<std::string> args = {"tapeline bench", "--benchmark_counters_tabular=true"};
  if (!filter.empty()) args.push_back("--benchmark_filter=" + filter);
  if (list) args.emplace_back("--benchmark_list_tests=true");
  if (!out.empty()) {
    args.push_back("--benchmark_out=" + out);
    args.emplace_back("--benchmark_out_format=json");
  }
  std::vector<char*> bargv;
  for (auto& a : args) bargv.push_back(a.data());
  bargv.push_back(nullptr);
  return tapeline::bench::run(int(args.size()), bargv.data());
#else
  (void)filter;
  (void)list;
  (void)out;
  return fail("bench: this build has no benchmarks (configured with -DTAPELINE_BENCH=OFF)");
#endif
}

// `tapeline info`: the validation report of a mesh (repaired with --repair).
// With --out, the mesh as loaded (repaired with --repair) is written there, atomically.
int run_info(const std::string& path, const app::MeshFileArgs& how, bool json, const std::string& out) {
  geometry::PanelMesh mesh;
  auto report = app::load_command_mesh(path, how, mesh, /*quiet=*/true);  // the report has the warnings
  if (!report) return fail(report.error());
  std::cout << (json ? report->to_json() + "\n" : report->to_text());
  if (!out.empty()) {
    if (auto ok = geometry::save_mesh(mesh, out); !ok) return fail(ok.error());
    std::cerr << "tapeline: wrote " << out << " (" << mesh.n_faces() << " faces, in mm)\n";
  }
  return 0;
}

// `tapeline generate-panel`: the default design's mesh and ground truth.
int run_generate(geometry::GenerateOptions gen, const std::string& triangulation, const std::string& out) {
  gen.triangulation = triangulation == "scan" ? geometry::Triangulation::scan : geometry::Triangulation::cad;
  const auto t0 = std::chrono::steady_clock::now();
  auto panel = geometry::generate_panel(geometry::default_panel_design(), gen);
  if (!panel) return fail(panel.error());
  if (auto ok = geometry::write_generated_panel(*panel, gen, out); !ok) return fail(ok.error());
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "wrote " << out << "/panel.ply (" << panel->mesh.n_faces() << " faces, " << panel->mesh.n_vertices()
            << " vertices) and ground_truth.json (" << panel->curves.size() << " curves) in " << ms << " ms\n";
  return 0;
}
}  // namespace

namespace {

// The review app's commands: "app" (a window) and "replay" (headless from an events file).
struct ReviewCli {
  app::AppOptions export_app;
  std::string export_out;
  app::ExportOptions export_options;
  bool export_no_png = false;
  CLI::App* export_cmd = nullptr;
  app::WindowArgs window;
  app::ReplayArgs replay_args;
  std::string size = "1280x800";
  bool list_commands = false;
  CLI::App* app = nullptr;
  CLI::App* replay = nullptr;
};

// --units, --repair and --weld-tolerance on every command that reads a mesh: the file's unit (the mesh and every
// output are in mm) and the safe repairs.
void add_mesh_file_options(CLI::App* c, app::MeshFileArgs& file) {
  c->add_option("--units", file.units, "The mesh file's unit: mm, cm, m or in (converted to mm on load)")
      ->check(CLI::IsMember({"mm", "cm", "m", "in"}))
      ->capture_default_str();
  c->add_flag("--repair", file.repair,
              "Weld duplicate vertices, drop degenerate/duplicate/NaN faces, orient the faces consistently");
  c->add_option("--weld-tolerance", file.weld_mm, "Weld distance for --repair (mm)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

void add_app_options(CLI::App* c, app::AppOptions& o) {
  c->add_option("--mesh", o.mesh_path, "The panel (PLY, OBJ, STL, OFF)");
  add_mesh_file_options(c, o.mesh_file);  // kept in the session
  c->add_option("--curves", o.curves_path, "Feature curves JSON (default: extracted from the mesh)");
  c->add_option("--session", o.session_path, "Start from this saved session (its panel must match by SHA-256)");
  c->add_option("--autosave", o.autosave_path, "Write the session here after every change (atomic)");
  c->add_option("--ui-scale", o.ui_scale, "ImGui scale (HiDPI, pen displays)")->capture_default_str();
  c->add_flag("--recover", o.recover, "Start from the --autosave file when one exists (after a crash)");
  c->add_option("--mapping", o.mapping_path,
                "Tablet-to-screen mapping and calibration JSON (read when it exists; the calibration writes it)");
  c->add_option("--px-per-mm", o.px_per_mm,
                "The display's pixels per mm of glass, for life-size mode (the window reads the monitor's)");
}

void add_review_commands(CLI::App& cli, ReviewCli& r) {
  auto& wa = r.window;
  r.app = cli.add_subcommand("app", "The review app in a window: draw, cycle readings, type offsets, cut");
  add_app_options(r.app, wa.app);
  r.app->add_option("--monitor", wa.monitor, "Full screen on this monitor (0 = primary); default: a window");
  r.app->add_option("--events", wa.events, "Also feed this events file into the window (tests)");
  r.app->add_option("--frames", wa.frames, "Present this many frames, then exit (0 = until closed)");
  r.app->add_option("--screenshot", wa.screenshot, "Write the last frame to this PNG on exit");
  r.app->add_flag("--validation", wa.validation, "Enable the Khronos validation layer (any message fails)");
  auto& rp = r.replay_args;
  r.replay = cli.add_subcommand("replay", "The review app headless: feed an events file, write shots and the session");
  add_app_options(r.replay, rp.app);
  r.replay->add_option("--events", rp.events, "Events file (one JSON object a line)");
  r.replay->add_option("--size", r.size, "WxH of the offscreen window")->capture_default_str();
  r.replay->add_option("--shots", rp.shots, "Folder for the shot events' PNGs");
  r.replay->add_option("--session-out", rp.session_out, "Write the session here at the end");
  r.replay->add_option("--device", rp.device_filter, "Require a Vulkan device whose name contains this");
  r.replay->add_flag("--validation", rp.validation, "Enable the Khronos validation layer (any message fails)");
  r.replay->add_flag("--list-commands", r.list_commands, "List the app's named commands and stop");
  r.replay->add_flag("--realtime", rp.realtime, "Play the events at their recorded pace");
  r.replay->add_option("--pen-recording", rp.pen_recording,
                       "A hid-recorder file (.hid): its pen reports are pen events too, the tablet mapped onto "
                       "the window");
  r.export_cmd = cli.add_subcommand("export", "Export a saved session: panel and sub-panels, loops, the view");
  r.export_cmd->add_option("--session", r.export_app.session_path, "The saved session")->required();
  r.export_cmd->add_option("--out", r.export_out, "Output folder")->required();
  r.export_cmd->add_option("--format", r.export_options.format, "Mesh format")
      ->check(CLI::IsMember({"ply", "obj", "stl"}))
      ->capture_default_str();
  r.export_cmd->add_flag("--no-png", r.export_no_png, "Skip the view's PNG (no Vulkan needed)");
}

int run_export(ReviewCli& r) {
  r.export_options.png = !r.export_no_png;
  auto opened = app::App::open(r.export_app);
  if (!opened) return fail(opened.error());
  std::unique_ptr<engine::Renderer> renderer;
  if (r.export_options.png) {
    auto made = engine::Renderer::create({});
    if (!made) return fail(made.error() + " (--no-png exports without Vulkan)");
    renderer = std::move(*made);
    if (auto ok = (*opened)->attach(*renderer); !ok) return fail(ok.error());
  }
  auto report = app::export_document(**opened, r.export_out, renderer.get(), r.export_options);
  renderer.reset();  // before the App's ImGui context
  if (!report) return fail(report.error());
  for (const auto& f : report->files) std::cout << "wrote " << f << "\n";
  return 0;
}

int run_review(ReviewCli& r) {
  if (r.export_cmd->parsed()) return run_export(r);
  if (r.app->parsed()) return app::run_window(r.window);
  if (r.list_commands) {
    for (const auto& c : app::command_specs()) {
      const char* value = c.value == app::ValueKind::none     ? ""
                          : c.value == app::ValueKind::number ? " MM"
                          : c.value == app::ValueKind::index  ? " N"
                                                              : " PATH";
      std::printf("%-20s %s\n", (std::string(c.name) + value).c_str(), std::string(c.help).c_str());
    }
    return 0;
  }
  if (r.replay_args.events.empty() && r.replay_args.pen_recording.empty())
    return fail("replay: --events or --pen-recording is required (or --list-commands)");
  auto size = app::parse_size(r.size);
  if (!size) return fail(size.error());
  r.replay_args.width = size->first;
  r.replay_args.height = size->second;
  return app::run_replay(r.replay_args);
}

// Benchmarks: the same as tapeline_bench (bench/), selected by a regular expression over their names.
struct BenchCli {
  std::string filter, out;
  bool list = false;
  CLI::App* command = nullptr;
};
void add_bench_command(CLI::App& cli, BenchCli& b) {
  b.command =
      cli.add_subcommand("bench", "Run the benchmarks (render, load, generate, scissor, features, pen, beautify)");
  b.command->add_option("--filter", b.filter,
                        "Only benchmarks whose name matches this regular expression (e.g. Scissor)");
  b.command->add_flag("--list", b.list, "List the benchmarks' names and stop");
  b.command->add_option("--json", b.out, "Also write the results to this JSON file");
}

}  // namespace

CLI::App* add_render_command(CLI::App& cli, RenderArgs& ra) {
  auto* render = cli.add_subcommand("render", "Render a mesh (and optional curves) offscreen to a PNG");
  render->add_option("--mesh", ra.mesh, "Mesh file (.obj .ply .stl .off)")->required();
  render->add_option("--curves", ra.curves, "Curves JSON ({\"curves\": [{\"type\", \"closed\", \"points\"}]})");
  render->add_option("--view", ra.view, "driver | orbit:AZ,EL (degrees)")->capture_default_str();
  render->add_option("--size", ra.size, "Image size WxH in pixels")->capture_default_str();
  render->add_flag("--wireframe", ra.wireframe, "Overlay the triangle edges");
  render->add_option("--device", ra.device, "Require a Vulkan device whose name contains this (e.g. llvmpipe)");
  render->add_flag("--validation", ra.validation, "Enable the Khronos validation layer");
  render->add_option("--out", ra.out, "Output PNG")->required();
  return render;
}

struct CutCommand {
  CLI::App* app;
  CLI::Option* move_out;
};
CutCommand add_cut_command(CLI::App& cli, CutArgs& ca) {
  auto* cut = cli.add_subcommand("cut", "Scissor a mesh along a loop drawn on the imaging plane");
  cut->add_option("--mesh", ca.mesh, "Mesh file")->required();
  cut->add_option("--loop", ca.loop, "Loop JSON ({units, plane: {origin, right, up, forward}, points: [[u, v], ...]})")
      ->required();
  auto* move_opt = cut->add_option("--move-out", ca.move_out, "Move the sub-panel out along its average normal (mm)");
  cut->add_option("--snap", ca.snap, "Snap tolerance, fraction of the local edge length")->capture_default_str();
  cut->add_option("--snap-max", ca.snap_max_mm,
                  "Farthest a snapped seam point may be from the drawn loop (mm; 0 = never snap; inf = no cap)")
      ->capture_default_str();
  cut->add_option("--min-angle", ca.min_angle_deg,
                  "No face created or changed under this angle where the loop allows (deg)")
      ->capture_default_str();
  cut->add_option("--refine-angle", ca.refine_angle_deg,
                  "Add Steiner points until no new face has a smaller angle, where possible (deg; 0 = no refinement)")
      ->capture_default_str();
  cut->add_option("--out", ca.out, "Output folder")->required();
  return {cut, move_opt};
}

int main(int argc, char** argv) {
  CLI::App cli{"Tapeline: sketch-based configuration design of instrument panels (all lengths in mm)"};
  cli.require_subcommand(1);

  RenderArgs ra;
  auto* render = add_render_command(cli, ra);

  std::string info_mesh, info_out;
  app::MeshFileArgs info_file;
  bool info_json = false;
  auto* info = cli.add_subcommand("info", "Load a mesh and print its validation report");
  info->add_option("--mesh", info_mesh, "Mesh file")->required();
  info->add_flag("--json", info_json, "Print the report as JSON");
  info->add_option("--out", info_out, "Write the mesh as loaded (in mm; repaired with --repair) to this file");

  geometry::GenerateOptions gen;
  std::string gen_out, gen_tri = "cad";
  auto* generate = cli.add_subcommand("generate-panel", "Generate an instrument panel mesh with exact ground truth");
  generate->add_option("--faces", gen.target_faces, "Target face count")->capture_default_str();
  generate->add_option("--seed", gen.seed, "Random seed (scan jitter, noise, holes)")->capture_default_str();
  generate->add_option("--scan-noise", gen.scan_noise_mm, "Gaussian noise along the normal, sigma in mm (scan only)");
  generate->add_option("--triangulation", gen_tri, "cad (regular, feature-aligned) | scan (irregular, holes)")
      ->check(CLI::IsMember({"cad", "scan"}))
      ->capture_default_str();
  generate->add_option("--out", gen_out, "Output folder (panel.ply, ground_truth.json)")->required();

  app::ViewerArgs va;
  auto* view = cli.add_subcommand("view", "Open the app window on a mesh (needs a display)");
  view->add_option("--mesh", va.mesh, "Mesh file")->required();
  view->add_option("--curves", va.curves, "Curves JSON to overlay");
  view->add_option("--frames", va.frames, "Present this many frames, then exit (0 = until closed)");
  view->add_option("--screenshot", va.screenshot, "Write the last frame to this PNG on exit");
  view->add_flag("--validation", va.validation, "Enable the Khronos validation layer (any message fails)");
  view->add_flag("--wireframe", va.wireframe, "Start with the wireframe overlay");

  CutArgs ca;
  const CutCommand cut_command = add_cut_command(cli, ca);
  auto* cut = cut_command.app;
  auto* move_opt = cut_command.move_out;

  FeaturesArgs fa;
  auto* features = cli.add_subcommand("features", "Extract (or import) the panel's feature curves");
  features->add_option("--mesh", fa.mesh, "Mesh file")->required();
  features->add_option("--out", fa.out, "Curves JSON ({units, curves: [{id, type, closed, points}]})");
  features->add_option("--png", fa.png, "Render the panel with its curves (driver's view)");
  features->add_option("--import", fa.import_file,
                       "Import CAD curves (curves JSON or OBJ polylines) instead, snapped to the mesh");
  features->add_option("--snap-tolerance", fa.snap_tolerance,
                       "Import: report points farther than this from the mesh (mm)");
  features->add_option("--mode", fa.mode, "auto | exact (CAD-like mesh) | scan")
      ->check(CLI::IsMember({"auto", "exact", "scan"}));

  app::BeautifyArgs ba;
  auto* beautify = cli.add_subcommand(
      "beautify",
      "Beautify strokes into ranked candidates (line, arc, ellipse, ...; offsets, overlaps, connections "
      "of target curves with --curves)");
  beautify
      ->add_option("--strokes", ba.strokes,
                   "Strokes JSON ({units: mm, plane?: {...}, strokes: [{points: [[x, y, t_ms, p], ...]}]})")
      ->required();
  beautify->add_option("--curves", ba.curves,
                       "Target curves (curves JSON or OBJ polylines): each stroke alone "
                       "against them");
  beautify->add_option("--mesh", ba.mesh, "With --curves: only the curves' parts visible on this mesh are targets");
  beautify->add_option("--out", ba.out, "Candidates JSON (best first per stroke)")->required();

  app::SketchArgs sa;
  auto* sketch = cli.add_subcommand("sketch",
                                    "Strokes in order against the sketch: beautify, accept, close the loop, "
                                    "project it onto the panel");
  sketch->add_option("--mesh", sa.mesh, "Mesh file")->required();
  sketch->add_option("--curves", sa.curves, "Feature curves (curves JSON or OBJ); default: extracted from the mesh");
  sketch->add_option("--strokes", sa.strokes, "Strokes JSON (with an optional plane)")->required();
  sketch->add_option("--choose", sa.choose, "STROKE:CANDIDATE, the reading to accept (default: candidate 0)");
  sketch->add_option("--offset", sa.offsets,
                     "STROKE:MM, the chosen offset re-made at this distance (negative: "
                     "other side)");
  sketch->add_option("--mode", sa.mode, "Feature extraction without --curves: auto | exact | scan")
      ->check(CLI::IsMember({"auto", "exact", "scan"}));
  sketch->add_option("--out", sa.out, "Output folder: candidates.json, loop.json, loop3d.json, report.json")
      ->required();

  auto* pen = cli.add_subcommand("pen", "Pen tablets");
  pen->require_subcommand(1);
  auto* pen_list = pen->add_subcommand("list", "List USB pen tablets");
  std::string pen_file;
  bool pen_json = false;
  auto* pen_describe = pen->add_subcommand("describe", "Print a HID descriptor's pen field layout as JSON");
  pen_describe->add_option("file", pen_file, "Descriptor: raw bytes, hex text, or an .hid recording")->required();
  auto* pen_replay = pen->add_subcommand("replay", "Decode the pen reports of an .hid recording");
  pen_replay->add_option("file", pen_file, "hid-recorder file")->required();
  pen_replay->add_flag("--json", pen_json, "One JSON object a decoded sample or proximity event");
  bool pen_realtime = false;
  double pen_speed = 1.0;
  pen_replay->add_flag("--realtime", pen_realtime, "Replay at the recorded pace (default: as fast as possible)");
  pen_replay->add_option("--speed", pen_speed, "With --realtime: playback speed factor")->check(CLI::PositiveNumber);
  std::string pen_out;
  double pen_seconds = 10.0;
  auto* pen_record =
      pen->add_subcommand("record", "Record a live tablet's descriptor and reports (hid-recorder format)");
  pen_record->add_option("--out", pen_out, "Output .hid file")->required();
  pen_record->add_option("--seconds", pen_seconds, "How long to record")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);

  ReviewCli review;
  add_review_commands(cli, review);

  BenchCli bench;
  add_bench_command(cli, bench);

  // --units, --repair, --weld-tolerance on every command that reads a mesh.
  for (auto [c, file] :
       {std::pair{render, &ra.file}, std::pair{info, &info_file}, std::pair{view, &va.file}, std::pair{cut, &ca.file},
        std::pair{features, &fa.file}, std::pair{beautify, &ba.file}, std::pair{sketch, &sa.file}})
    add_mesh_file_options(c, *file);
  CLI11_PARSE(cli, argc, argv);

  if (bench.command->parsed()) return run_bench(bench.filter, bench.list, bench.out);

  if (review.replay->parsed() || review.app->parsed() || review.export_cmd->parsed()) return run_review(review);
  if (render->parsed()) return run_render(ra);
  if (beautify->parsed()) return app::run_beautify(ba);
  if (sketch->parsed()) return app::run_sketch(sa);
  if (features->parsed()) return run_features(fa);
  if (view->parsed()) return app::run_viewer(va);
  if (cut->parsed()) {
    ca.has_move_out = move_opt->count() > 0;
    return run_cut(ca);
  }
  if (info->parsed()) return run_info(info_mesh, info_file, info_json, info_out);
  if (generate->parsed()) return run_generate(gen, gen_tri, gen_out);
  if (pen_describe->parsed()) return app::pen_describe(pen_file);
  if (pen_replay->parsed()) return app::pen_replay(pen_file, pen_json, pen_realtime, pen_speed);
  if (pen_record->parsed()) return app::pen_record(pen_out, pen_seconds);
  if (pen_list->parsed()) return app::pen_list();
  return 0;
}
