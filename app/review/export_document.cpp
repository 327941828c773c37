// export_document in its steps: the meshes (panel, sub-panels moved out), the loops as OBJ polylines, the loops'
// exact pieces as JSON, the view as PNG.
#include "export_document.hpp"

#include "tapeline/geometry/core/atomic_file.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/geometry/scissor/scissor.hpp"
#include "tapeline/geometry/sketch/stroke_io.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <set>
#include <sstream>

namespace tapeline::app {

namespace g = geometry;
namespace fs = std::filesystem;

namespace {

using json = nlohmann::ordered_json;

// The faces of `mesh` whose region is not in `taken` (the panel), or is `region` (a sub-panel), moved by `offset`.
g::PanelMesh part_of(const g::PanelMesh& mesh, const std::set<int>& taken, int region, const glm::dvec3& offset) {
  g::PanelMesh out =
      region >= 0 ? g::extract_region(mesh, region) : g::extract_region(mesh, *taken.begin(), /*invert=*/true);
  if (region < 0) {
    // Drop every other sub-panel too.
    out.request_face_status();
    out.request_edge_status();
    out.request_vertex_status();
    for (auto f : out.faces())
      if (taken.count(out.region(f))) out.delete_face(f, true);
    out.garbage_collection();
  }
  if (offset != glm::dvec3(0.0))
    for (auto v : out.vertices()) out.set_point(v, out.point(v) + g::to_om(offset));
  return out;
}

tl::expected<void, std::string> write_meshes(const App& app, const fs::path& dir, const ExportOptions& o,
                                             ExportReport& report) {
  const auto& derived = app.derived();
  const auto& doc = app.document();
  const g::PanelMesh& mesh = *derived.mesh;
  std::set<int> taken;
  for (const auto& c : derived.cuts) taken.insert(c.result.subpanel_region);
  auto save = [&](const g::PanelMesh& m, const std::string& name) -> tl::expected<void, std::string> {
    const std::string path = (dir / (name + "." + o.format)).string();
    if (auto ok = g::save_mesh(m, path); !ok) return ok;
    report.files.push_back(path);
    return {};
  };
  if (taken.empty()) return save(mesh, "panel");
  if (auto ok = save(part_of(mesh, taken, -1, glm::dvec3(0.0)), "panel"); !ok) return ok;
  for (std::size_t k = 0; k < derived.cuts.size(); ++k) {
    const auto& c = derived.cuts[k];
    const glm::dvec3 offset = c.result.average_normal * doc.cuts[k].move_out_mm;
    if (auto ok = save(part_of(mesh, taken, c.result.subpanel_region, offset), "subpanel_" + std::to_string(k)); !ok)
      return ok;
  }
  return {};
}

tl::expected<void, std::string> write_loops(const App& app, const fs::path& dir, ExportReport& report) {
  const auto& derived = app.derived();
  std::ostringstream obj;
  obj << "# Tapeline loops: the seams on the panel, mm\n";
  std::size_t base = 1;
  json loops = json::array();
  for (std::size_t k = 0; k < derived.cuts.size(); ++k) {
    const auto& c = derived.cuts[k];
    obj << "o loop_" << k << "\n";
    obj.precision(17);
    for (const auto& p : c.seam) obj << "v " << p.x << " " << p.y << " " << p.z << "\n";
    obj << "l";
    for (std::size_t i = 0; i < c.seam.size(); ++i) obj << " " << base + i;
    if (!c.seam.empty()) obj << " " << base;  // closed
    obj << "\n";
    base += c.seam.size();
    loops.push_back({{"cut", k},
                     {"strokes", {c.first_stroke, c.end_stroke}},
                     {"area_mm2", c.loop.area_mm2},
                     {"pieces", json::parse(g::planar_curve_to_json(c.loop.curve))}});
  }
  const auto& pl = app.document().plane;
  auto v3 = [](const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); };
  const json j = {
      {"units", "mm"},
      {"plane", {{"origin", v3(pl.origin)}, {"right", v3(pl.right)}, {"up", v3(pl.up)}, {"forward", v3(pl.forward)}}},
      {"loops", loops}};
  for (const auto& [name, text] :
       {std::pair{std::string("loops.obj"), obj.str()}, std::pair{std::string("loops.json"), j.dump(1) + "\n"}}) {
    const std::string path = (dir / name).string();
    if (auto ok = g::write_text_atomic(path, text); !ok) return ok;
    report.files.push_back(path);
  }
  return {};
}

}  // namespace

tl::expected<ExportReport, std::string> export_document(App& app, const std::string& dir, engine::Renderer* renderer,
                                                        const ExportOptions& o) {
  if (o.format != "ply" && o.format != "obj" && o.format != "stl")
    return tl::unexpected("export: format \"" + o.format + "\" is not ply, obj or stl");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return tl::unexpected(dir + ": cannot create folder (" + ec.message() + ")");
  ExportReport report;
  if (auto ok = write_meshes(app, dir, o, report); !ok) return tl::unexpected(ok.error());
  if (auto ok = write_loops(app, dir, report); !ok) return tl::unexpected(ok.error());
  if (o.png && renderer) {
    app.set_viewport(o.png_width, o.png_height);
    app.ui_frame(0.0);
    auto frame = app.scene(*renderer);
    if (!frame) return tl::unexpected(frame.error());
    frame->ui = nullptr;  // the view, not the panel
    auto image = renderer->render(*frame, o.png_width, o.png_height);
    if (!image) return tl::unexpected(image.error());
    const std::string path = (fs::path(dir) / "view.png").string();
    if (auto ok = engine::write_png(*image, path); !ok) return tl::unexpected(ok.error());
    report.files.push_back(path);
  }
  return report;
}

}  // namespace tapeline::app
