#include "scene.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

namespace tapeline::app {

tl::expected<ViewSpec, std::string> parse_view(const std::string& text) {
  ViewSpec v;
  if (text == "driver") return v;
  if (text.rfind("orbit", 0) == 0) {
    v.kind = ViewSpec::Kind::orbit;
    v.azimuth_deg = 35.0f;
    v.elevation_deg = 20.0f;
    if (text == "orbit") return v;
    float az = 0, el = 0;
    char comma = 0;
    std::istringstream in(text.substr(5));
    char colon = 0;
    if ((in >> colon >> az >> comma >> el) && colon == ':' && comma == ',' && std::isfinite(az) && std::isfinite(el) &&
        std::abs(el) <= 89.0f) {
      std::string rest;
      if (!(in >> rest)) {
        v.azimuth_deg = az;
        v.elevation_deg = el;
        return v;
      }
    }
  }
  return tl::unexpected("--view '" + text + "': expected 'driver' or 'orbit:AZ,EL' in degrees (|EL| <= 89)");
}

tl::expected<std::pair<uint32_t, uint32_t>, std::string> parse_size(const std::string& text) {
  unsigned w = 0, h = 0;
  char x = 0;
  std::istringstream in(text);
  std::string rest;
  if ((in >> w >> x >> h) && (x == 'x' || x == 'X') && !(in >> rest) && w >= 16 && h >= 16 && w <= 16384 && h <= 16384)
    return std::pair<uint32_t, uint32_t>{w, h};
  return tl::unexpected("--size '" + text + "': expected WxH with each between 16 and 16384 pixels");
}

glm::vec4 curve_color(const std::string& type) {
  if (type == "sharp") return {0.85f, 0.16f, 0.12f, 1.0f};
  if (type == "fillet_boundary") return {0.10f, 0.40f, 0.85f, 1.0f};
  if (type == "outline") return {0.12f, 0.12f, 0.14f, 1.0f};
  if (type == "imported") return {0.55f, 0.20f, 0.70f, 1.0f};
  return {0.95f, 0.55f, 0.05f, 1.0f};
}

tl::expected<geometry::MeshReport, std::string> load_command_mesh(const std::string& path, const MeshFileArgs& how,
                                                                  geometry::PanelMesh& mesh, bool quiet) {
  auto unit = geometry::parse_mesh_unit(how.units);
  if (!unit) return tl::unexpected(unit.error());
  auto report =
      geometry::load_mesh_into(path, mesh, {.unit = *unit, .repair = how.repair, .weld_tolerance_mm = how.weld_mm});
  if (!report || quiet) return report;
  for (const auto& line : load_warning_lines(path, *report, /*offer_repair=*/!how.repair)) std::cerr << line << "\n";
  return report;
}

tl::expected<std::vector<engine::CurveDraw>, std::string> load_curves(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return tl::unexpected(path + ": cannot open curves file");
  try {
    auto j = nlohmann::json::parse(in);
    if (!j.contains("curves") || !j["curves"].is_array()) return tl::unexpected(path + ": no \"curves\" array");
    std::vector<engine::CurveDraw> out;
    for (const auto& c : j["curves"]) {
      engine::CurveDraw d;
      d.closed = c.value("closed", false);
      d.color = curve_color(c.value("type", std::string("curve")));
      d.width_px = 2.5f;
      for (const auto& p : c.at("points")) {
        if (!p.is_array() || p.size() < 3) return tl::unexpected(path + ": a curve point is not [x, y, z]");
        glm::vec3 q(float(p[0].get<double>()), float(p[1].get<double>()), float(p[2].get<double>()));
        if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
          return tl::unexpected(path + ": a curve point is not finite");
        d.points.push_back(q);
      }
      out.push_back(std::move(d));
    }
    return out;
  } catch (const std::exception& e) {
    return tl::unexpected(path + ": " + e.what());
  }
}

engine::Bounds to_bounds(const geometry::BoundingBox& b) { return {glm::vec3(b.min), glm::vec3(b.max)}; }

engine::Camera make_camera(const ViewSpec& view, const engine::Bounds& bounds, const geometry::Axes& axes,
                           float aspect) {
  const glm::vec3 forward(axes.forward), up(axes.up), right(axes.right());
  if (view.kind == ViewSpec::Kind::driver) return engine::imaging_plane_camera(bounds, right, up, forward, aspect);
  return engine::orbit_camera(bounds, view.azimuth_deg, view.elevation_deg, up, forward, aspect);
}

}  // namespace tapeline::app
