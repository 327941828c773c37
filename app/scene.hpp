// Turns document data (a mesh, curve files) into what the engine draws. The only place OpenMesh data
// becomes engine spans.
#pragma once

#include "review/mesh_file.hpp"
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

// Loads a command's mesh file as `how` says. Unless `quiet`, prints each warning of the load report on stderr,
// one line each naming the file (an implausible size, faces that could not join their neighbours, inconsistent
// orientation, folded faces, ...), and, where --repair would change the mesh and was not given, one line saying
// so: nothing about the mesh goes unsaid because a command only wanted its curves.
tl::expected<geometry::MeshReport, std::string> load_command_mesh(const std::string& path, const MeshFileArgs& how,
                                                                  geometry::PanelMesh& mesh, bool quiet = false);

glm::vec4 curve_color(const std::string& type);

engine::Bounds to_bounds(const geometry::BoundingBox& b);
engine::Camera make_camera(const ViewSpec& view, const engine::Bounds& bounds, const geometry::Axes& axes,
                           float aspect);

}  // namespace tapeline::app
