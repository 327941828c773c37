// OFF and OBJ files written in double precision. OpenMesh's writers pass positions through single precision
// (a point at 500 mm moves by up to ~3e-5 mm), so a mesh saved as OFF or OBJ and read back was not the mesh saved;
// these keep every coordinate to 17 significant digits, which the readers (off_reader.cpp, text_vertices.cpp)
// read back bit for bit.
// Supports: triangle meshes without deleted elements (save_mesh compacts first), positions only. Does not support:
// normals, colours, texture coordinates (none is kept by the loader either), PLY and STL (OpenMesh's writers).
#pragma once

#include "tapeline/geometry/mesh/mesh.hpp"

#include <string>

namespace tapeline::geometry::mesh_steps {

// Writes `mesh` to `path` as OFF ("OFF", counts, "x y z" lines, "3 a b c" faces) or, with `obj`, as OBJ ("v x y z",
// "f a b c", 1-based). False when the file cannot be written completely.
bool write_text_mesh(const PanelMesh& mesh, const std::string& path, bool obj);

}  // namespace tapeline::geometry::mesh_steps
