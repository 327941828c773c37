// Mesh file checks before OpenMesh's readers see a file: declared element counts must fit in the bytes the file
// has; PLY headers parsed into a schema and the whole body walked; OBJ checked line by line; STL sizes;
// nan/inf refused in text files with the line number. Internal to geometry/mesh (mesh_io.cpp calls them).
// OFF is not here: off_reader.cpp reads it (and checks it as it reads).
// Supports: PLY ASCII and binary (either endianness), OBJ, STL ASCII and binary. Does not support: PLY list properties
// other than the face's corner list on the face element.
#pragma once

#include <tl/expected.hpp>

#include <cstdint>
#include <string>

namespace tapeline::geometry::mesh_steps {

tl::expected<void, std::string> check_ply_header(const std::string& path, uint64_t file_size);
tl::expected<void, std::string> check_obj(const std::string& path);
tl::expected<void, std::string> check_stl(const std::string& path, uint64_t file_size);
// Text files: no nan/inf tokens (OpenMesh's text readers would skip them and shift later indices).
tl::expected<void, std::string> check_text_numbers(const std::string& path);
bool ply_is_ascii(const std::string& path);
bool stl_is_ascii(const std::string& path, uint64_t file_size);

}  // namespace tapeline::geometry::mesh_steps
