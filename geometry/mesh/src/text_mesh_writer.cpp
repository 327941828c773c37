// OFF and OBJ in double precision (see text_mesh_writer.hpp).
#include "text_mesh_writer.hpp"

#include <cassert>
#include <cstdio>
#include <memory>

namespace tapeline::geometry::mesh_steps {

bool write_text_mesh(const PanelMesh& mesh, const std::string& path, bool obj) {
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "wb"), std::fclose);
  if (!file) return false;
  std::FILE* f = file.get();
  bool ok = true;
  if (!obj) ok &= std::fprintf(f, "OFF\n%zu %zu 0\n", mesh.n_vertices(), mesh.n_faces()) > 0;
  // %.17g: the shortest width that brings every double back bit for bit through strtod.
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    ok &= std::fprintf(f, obj ? "v %.17g %.17g %.17g\n" : "%.17g %.17g %.17g\n", p[0], p[1], p[2]) > 0;
  }
  const int base = obj ? 1 : 0;
  for (auto fh : mesh.faces()) {
    int idx[3], k = 0;
    for (auto v : mesh.fv_range(fh)) {
      assert(k < 3);
      idx[k++] = v.idx() + base;
    }
    assert(k == 3);
    ok &= std::fprintf(f, obj ? "f %d %d %d\n" : "3 %d %d %d\n", idx[0], idx[1], idx[2]) > 0;
  }
  ok &= std::fflush(f) == 0 && std::ferror(f) == 0;
  return ok;
}

}  // namespace tapeline::geometry::mesh_steps
