// tapeline beautify / sketch (see sketch_commands.hpp). The sketch in steps: load the mesh, the strokes (and their
// plane) and the target curves; beautify every stroke against the state the earlier ones left, accept the chosen
// reading; close the loop; project it onto the panel; write candidates.json, loop.json, loop3d.json, report.json.
#include "sketch_commands.hpp"
#include "scene.hpp"

#include "review/feature_set.hpp"

#include "tapeline/geometry/core/format.hpp"
#include "tapeline/geometry/features/feature_curves.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/geometry/scissor/scissor.hpp"
#include "tapeline/geometry/sketch/project_loop.hpp"
#include "tapeline/geometry/sketch/sketch.hpp"
#include "tapeline/geometry/sketch/stroke_io.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>

namespace tapeline::app {

namespace {

using json = nlohmann::ordered_json;
namespace g = geometry;

// The loop's polygon strays at most this far from its exact arcs (well inside the 0.01 mm on the
// surface and 0.1% of area), mm.
constexpr double kLoopChordToleranceMm = 0.002;
int fail(const std::string& message) {
  std::cerr << "tapeline: " << message << "\n";
  return 1;
}

// "STROKE:VALUE" options.
template <class T>
tl::expected<std::map<std::size_t, T>, std::string> parse_pairs(const std::vector<std::string>& items,
                                                                const std::string& flag) {
  std::map<std::size_t, T> out;
  for (const auto& s : items) {
    const auto colon = s.find(':');
    try {
      if (colon == std::string::npos) throw std::invalid_argument("no colon");
      std::size_t used = 0;
      const long stroke = std::stol(s.substr(0, colon), &used);
      if (used != colon || stroke < 0) throw std::invalid_argument("stroke");
      const std::string v = s.substr(colon + 1);
      T value{};
      if constexpr (std::is_same_v<T, double>)
        value = std::stod(v, &used);
      else
        value = T(std::stoul(v, &used));
      if (used != v.size() || v.empty() || (std::is_same_v<T, double> && !std::isfinite(double(value))))
        throw std::invalid_argument("value");
      out[std::size_t(stroke)] = value;
    } catch (const std::exception&) {
      return tl::unexpected(flag + " " + s + ": expected STROKE:" +
                            (std::is_same_v<T, double> ? std::string("MM") : std::string("CANDIDATE")));
    }
  }
  return out;
}

json point2(glm::dvec2 p) { return json::array({p.x, p.y}); }

json junctions_json(const g::ClosedLoop& loop, const g::SketchState& state) {
  json out = json::array();
  for (const auto& j : loop.junctions)
    out.push_back({{"from", state.curve_name(j.from)},
                   {"to", state.curve_name(j.to)},
                   {"kind", std::string(g::to_string(j.kind))},
                   {"gap_mm", j.gap_mm},
                   {"trimmed_mm", j.trimmed_mm},
                   {"added_mm", j.added_mm},
                   {"point", point2(j.point)}});
  return out;
}

json projection_json(const g::ProjectedLoop& p, double index_ms) {
  json misses = json::array();
  for (const auto& m : p.misses) misses.push_back({{"segment", m.segment}, {"uv", point2(m.uv)}, {"reason", m.reason}});
  return {{"points", p.points.size()}, {"loop_points", p.loop_points}, {"edge_crossings", p.edge_crossings},
          {"misses", misses},          {"project_ms", p.project_ms},   {"index_build_ms", index_ms}};
}

std::string loop3d_json(const g::ProjectedLoop& p) {
  json pts = json::array();
  for (const auto& q : p.points) pts.push_back({q.x, q.y, q.z});
  return json{{"units", "mm"}, {"points", pts}}.dump() + "\n";
}

struct Inputs {
  g::PanelMesh mesh;
  g::StrokeFile strokes;
  g::ImagingPlane plane;
  std::optional<g::VisibilityIndex> index;
  std::vector<g::TargetCurve> targets;
};

tl::expected<void, std::string> load_inputs(const std::string& mesh_path, const MeshFileArgs& mesh_file,
                                            const std::string& curves, const std::string& strokes,
                                            const std::string& mode, Inputs& in) {
  auto file = g::read_stroke_file(strokes);
  if (!file) return tl::unexpected(file.error());
  in.strokes = std::move(*file);
  in.plane = in.strokes.plane.value_or(g::ImagingPlane{});
  const bool with_mesh = !mesh_path.empty();
  if (with_mesh) {
    if (auto loaded = load_command_mesh(mesh_path, mesh_file, in.mesh); !loaded) return tl::unexpected(loaded.error());
    in.index.emplace(in.mesh, in.plane);
  }
  auto set = load_feature_set(curves, mesh_path, with_mesh ? &in.mesh : nullptr, mode);
  if (!set) return tl::unexpected(set.error());
  in.targets = g::visible_targets(*set, in.plane, with_mesh ? &in.mesh : nullptr, with_mesh ? &*in.index : nullptr);
  return {};
}

}  // namespace

int run_beautify(const BeautifyArgs& a) {
  Inputs in;
  if (!a.curves.empty() || !a.mesh.empty()) {
    if (a.curves.empty()) return fail("beautify: --mesh needs --curves (the target curves on that mesh)");
    if (auto ok = load_inputs(a.mesh, a.file, a.curves, a.strokes, "auto", in); !ok) return fail(ok.error());
  } else {
    auto file = g::read_stroke_file(a.strokes);
    if (!file) return fail(file.error());
    in.strokes = std::move(*file);
  }
  const bool constrained = !a.curves.empty();
  const g::SketchState state(in.plane, in.targets);
  std::vector<g::BeautifyResult> results;
  std::size_t refused = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const auto& strokes = in.strokes.strokes;
  for (std::size_t i = 0; i < strokes.size(); ++i) {
    auto r = constrained ? state.beautify(strokes[i]) : g::beautify(strokes[i]);
    if (!r) {
      ++refused;
      std::cerr << "tapeline: " << a.strokes << ": stroke " << i << ": " << r.error() << "\n";
      results.push_back(tl::unexpected(r.error()));
      continue;
    }
    std::cout << "stroke " << i << ": " << r->candidates.front().label << " (" << r->candidates.size()
              << " candidates)\n";
    results.push_back(std::move(r));
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (auto ok = g::write_text_atomic(a.out, g::candidates_to_json(results)); !ok) return fail(ok.error());
  std::cout << "wrote " << a.out << " (" << strokes.size() << " strokes, " << refused << " refused, " << ms << " ms)\n";
  return refused == strokes.size() && !strokes.empty() ? 1 : 0;
}

int run_sketch(const SketchArgs& a) {
  namespace fs = std::filesystem;
  Inputs in;
  if (auto ok = load_inputs(a.mesh, a.file, a.curves, a.strokes, a.mode, in); !ok) return fail(ok.error());
  const auto choose = parse_pairs<std::size_t>(a.choose, "--choose");
  if (!choose) return fail(choose.error());
  const auto offsets = parse_pairs<double>(a.offsets, "--offset");
  if (!offsets) return fail(offsets.error());
  const auto& strokes = in.strokes.strokes;
  for (const auto& [s, _] : *choose)
    if (s >= strokes.size())
      return fail("--choose " + std::to_string(s) + ":...: " + a.strokes + " has " + std::to_string(strokes.size()) +
                  " strokes");
  for (const auto& [s, _] : *offsets)
    if (s >= strokes.size())
      return fail("--offset " + std::to_string(s) + ":...: " + a.strokes + " has " + std::to_string(strokes.size()) +
                  " strokes");
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) return fail(a.out + ": cannot create folder (" + ec.message() + ")");

  g::SketchState state(in.plane, in.targets);
  std::vector<g::BeautifyResult> results;
  std::vector<std::size_t> chosen;
  json accepted = json::array();
  for (std::size_t i = 0; i < strokes.size(); ++i) {
    auto list = state.beautify(strokes[i]);
    if (!list) return fail(a.strokes + ": stroke " + std::to_string(i) + ": " + list.error());
    const std::size_t k = choose->contains(i) ? choose->at(i) : 0;
    if (k >= list->candidates.size())
      return fail("--choose " + std::to_string(i) + ":" + std::to_string(k) + ": stroke " + std::to_string(i) +
                  " has " + std::to_string(list->candidates.size()) + " candidates (0 to " +
                  std::to_string(list->candidates.size() - 1) + ")");
    g::Candidate pick = list->candidates[k];
    if (offsets->contains(i)) {
      auto typed = state.set_offset(strokes[i], pick, offsets->at(i));
      if (!typed) return fail("--offset " + std::to_string(i) + ": stroke " + std::to_string(i) + ": " + typed.error());
      pick = std::move(*typed);
      list->candidates[k] = pick;
    }
    if (auto ok = state.accept(i, pick); !ok) return fail(ok.error());
    std::cout << "stroke " << i << ": " << pick.label << " (candidate " << k << " of " << list->candidates.size()
              << ")\n";
    accepted.push_back(
        {{"stroke", i}, {"candidate", k}, {"kind", std::string(g::to_string(pick.kind))}, {"label", pick.label}});
    chosen.push_back(k);
    results.push_back(std::move(*list));
  }
  if (auto ok =
          g::write_text_atomic((fs::path(a.out) / "candidates.json").string(), g::candidates_to_json(results, &chosen));
      !ok)
    return fail(ok.error());
  auto loop = state.close();
  if (!loop) return fail(a.strokes + ": the accepted curves do not close into a loop: " + loop.error());
  const g::Loop file_loop{in.plane, loop->curve.polygon(kLoopChordToleranceMm)};
  auto projected = g::project_loop(in.mesh, *in.index, file_loop.points);
  if (!projected) return fail(projected.error());
  json report;
  report["mesh"] = a.mesh;
  report["strokes"] = a.strokes;
  report["curves"] = a.curves.empty() ? std::string("extracted from the mesh") : a.curves;
  report["targets"] = in.targets.size();
  report["accepted"] = accepted;
  report["junctions"] = junctions_json(*loop, state);
  report["loop"] = {
      {"area_mm2", loop->area_mm2}, {"pieces", loop->curve.pieces.size()}, {"points", file_loop.points.size()}};
  report["projection"] = projection_json(*projected, in.index->build_ms());
  const std::string dir = a.out;
  for (const auto& [name, text] :
       {std::pair{"loop.json", g::loop_to_json(file_loop)}, std::pair{"loop3d.json", loop3d_json(*projected)},
        std::pair{"report.json", report.dump(2) + "\n"}})
    if (auto ok = g::write_text_atomic((fs::path(dir) / name).string(), text); !ok) return fail(ok.error());
  for (const auto& m : projected->misses)
    std::cerr << "tapeline: " << a.strokes << ": loop segment " << m.segment << " at (" << m.uv.x << ", " << m.uv.y
              << "): " << m.reason << "\n";
  std::cout << "loop of " << loop->order.size() << " curves, " << loop->area_mm2 << " mm^2; "
            << projected->points.size() << " points on the panel (" << projected->edge_crossings << " edge crossings, "
            << projected->misses.size() << " misses); wrote " << dir << "/{candidates,loop,loop3d,report}.json\n";
  return 0;
}

}  // namespace tapeline::app
