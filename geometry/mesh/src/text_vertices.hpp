// Vertex positions of OBJ files in double precision. OpenMesh's readers parse coordinates into single-precision
// floats: a panel written in metres loses ~3e-5 mm per point at 500 mm, enough to tilt a 0.01 mm sliver's normal
// by a tenth of a degree. The loader re-reads the positions with strtod. (OFF is read in double precision by
// off_reader.cpp from the start.)
// Supports: OBJ "v x y z [w]" lines. Does not support: OFF (see above), PLY (ASCII PLY keeps OpenMesh's values),
// binary files.
#pragma once

#include <glm/glm.hpp>

#include <optional>
#include <string>
#include <vector>

namespace tapeline::geometry::mesh_steps {

// The file's vertex positions in order, or nullopt where the file does not read as expected (the caller keeps
// OpenMesh's values then). expected_count: the number OpenMesh read; a different count is nullopt.
std::optional<std::vector<glm::dvec3>> read_text_vertices(const std::string& path, const std::string& format,
                                                          std::size_t expected_count);

}  // namespace tapeline::geometry::mesh_steps
