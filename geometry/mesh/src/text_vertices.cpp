// Double-precision vertex positions of OBJ files (see text_vertices.hpp).
#include "text_vertices.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>

namespace tapeline::geometry::mesh_steps {

namespace {

// A coordinate single precision cannot hold is refused (the caller keeps OpenMesh's values: infinite, which the
// loader reports as non-finite), so the re-read never admits values the readers would not (grid keys overflow).
bool parse_xyz(const char* s, glm::dvec3& p) {
  char* end = nullptr;
  for (int k = 0; k < 3; ++k) {
    p[k] = std::strtod(s, &end);
    if (end == s || !(std::abs(p[k]) <= double(std::numeric_limits<float>::max()))) return false;
    s = end;
  }
  return true;
}

std::optional<std::vector<glm::dvec3>> read_obj(std::istream& in, std::size_t expected) {
  std::vector<glm::dvec3> out;
  out.reserve(expected);
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line.compare(first, 2, "v ") != 0) continue;
    glm::dvec3 p;
    if (!parse_xyz(line.c_str() + first + 2, p)) return std::nullopt;
    out.push_back(p);
  }
  if (out.size() != expected) return std::nullopt;
  return out;
}

}  // namespace

std::optional<std::vector<glm::dvec3>> read_text_vertices(const std::string& path, const std::string& format,
                                                          std::size_t expected_count) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  if (format == "obj") return read_obj(in, expected_count);
  return std::nullopt;
}

}  // namespace tapeline::geometry::mesh_steps
