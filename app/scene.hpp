// Turns document data (a mesh, curve files) into what the engine draws. The only place OpenMesh data
// becomes engine spans.
#pragma once

#include "tapeline/engine/renderer.hpp"
#include "tapeline/geometry/mesh/mesh.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"

#include <tl/expected.hpp>

#include <string>
#include <vector>

namespace tapeline::app {

struct ViewSpec {
  enum class Kind { driver, orbit } kind = Kind::driver;
  float azimuth_deg = 0.0f;
  float elevation_deg = 0.0f;
};

// "driver" or "orbit:AZ,EL" (degrees).
tl::expected<ViewSpec, std::string> parse_view(const std::string& text);
// "WxH".
tl::expected<std::pair<uint32_t, uint32_t>, std::string> parse_size(const std::string& text);

// Curves from a JSON file with { "curves": [ { "type": ..., "closed": bool, "points": [[x,y,z],...] } ] }.
tl::expected<std::vector<engine::CurveDraw>, std::string> load_curves(const std::string& path);

// Loads a command's mesh file in `units` (mm | cm | m | in; the mesh is in mm after), printing a one-line
// warning naming the file on stderr when its size is implausible for a panel part in that unit.
tl::expected<geometry::MeshReport, std::string> load_command_mesh(const std::string& path, const std::string& units,
                                                                  geometry::PanelMesh& mesh,
                                                                  geometry::LoadOptions options = {});
glm::vec4 curve_color(const std::string& type);

engine::Bounds to_bounds(const geometry::BoundingBox& b);
engine::Camera make_camera(const ViewSpec& view, const engine::Bounds& bounds, const geometry::Axes& axes,
                           float aspect);

}  // namespace tapeline::app
