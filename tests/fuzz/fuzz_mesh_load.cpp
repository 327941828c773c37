// libFuzzer target: the mesh loaders (OBJ, PLY, STL, OFF) on arbitrary bytes.
// The first byte picks the format (the extension decides the reader; bits 0-1), repair (bit 2) and the unit
// (bits 3-4); the rest is the file.
#include "tapeline/geometry/mesh/mesh_io.hpp"

#include <unistd.h>
#include <cstdint>
#include <cstdio>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* kExt[] = {".obj", ".ply", ".stl", ".off"};
  const std::string path = "/tmp/tapeline-fuzz-" + std::to_string(::getpid()) + kExt[data[0] % 4];
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data + 1, 1, size - 1, f);
  std::fclose(f);
  using tapeline::geometry::MeshUnit;
  static constexpr MeshUnit kUnits[] = {MeshUnit::mm, MeshUnit::cm, MeshUnit::m, MeshUnit::in};
  auto loaded = tapeline::geometry::load_mesh(
      path, {.unit = kUnits[(data[0] >> 3) & 3], .repair = (data[0] & 4) != 0, .max_file_bytes = 1 << 20});
  if (loaded) {
    // Whatever loads must be internally consistent.
    const auto& m = loaded->mesh;
    if (loaded->report.faces != m.n_faces() || loaded->report.vertices != m.n_vertices()) __builtin_trap();
    for (auto fh : m.faces())
      for (auto v : m.fv_range(fh))
        if (!v.is_valid() || size_t(v.idx()) >= m.n_vertices()) __builtin_trap();
  }
  std::remove(path.c_str());
  return 0;
}
