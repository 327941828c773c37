// Mesh import/export. See mesh_io.hpp for what is supported.
//
// Reading goes through OpenMesh's readers into a polygon soup (SoupImporter), so that the file's own
// faces can be checked before any halfedge structure exists: OpenMesh silently refuses non-manifold
// faces, which would mangle a scan without a word. Headers are checked against the file size first so a
// lying header cannot make a reader loop or allocate without bound.
#include "tapeline/geometry/mesh/mesh_io.hpp"

#include <OpenMesh/Core/IO/importer/BaseImporter.hh>

#include <unistd.h>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <regex>
#include <set>

#include <nlohmann/json.hpp>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace tapeline::geometry {
namespace fs = std::filesystem;

namespace {

// A triangle whose area is below this fraction of the squared bounding-box diagonal counts as degenerate
// (double precision cannot tell its orientation apart from noise).
constexpr double kDegenerateAreaRelative = 1e-16;

std::string lower_ext(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// ---------------------------------------------------------------------------------------------------------
// Header checks: a declared element count must fit in the bytes the file has.
// PLY: the header is parsed into a schema and the whole body is walked (ASCII tokens or binary bytes)
// before OpenMesh's reader sees it: that reader loops forever or reads past the end on a body that does
// not match its header. Also enforces: known keywords, one format line, named typed properties,
// vertex x/y/z, face lists of at most kMaxPlyCorners.
constexpr uint64_t kMaxPlyCorners = 4096;

tl::expected<void, std::string> check_ply_header(const std::string& path, uint64_t file_size) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r"))
    return tl::unexpected(path + ": not a PLY file (no 'ply' magic)");
  enum class Format { ascii, le, be } format = Format::ascii;
  bool have_format = false;
  struct Property {
    bool list = false;
    int count_size = 0;
    int size = 0;
    bool is_float = false;
    std::string name;
  };
  struct Element {
    std::string name;
    uint64_t count = 0;
    std::vector<Property> props;
  };
  std::vector<Element> elements;
  auto type_size = [](const std::string& t) -> int {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
  };
  auto is_float_type = [](const std::string& t) {
    return t == "float" || t == "float32" || t == "double" || t == "float64";
  };
  bool ended = false;
  size_t lineno = 1;
  auto fail = [&](const std::string& why) {
    return tl::unexpected(path + ": PLY header line " + std::to_string(lineno) + ": " + why);
  };
  for (int guard = 0; guard < 10000 && std::getline(in, line); ++guard) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string word, rest;
    ls >> word;
    if (word == "format") {
      std::string f, version;
      ls >> f >> version;
      if (have_format || (f != "ascii" && f != "binary_little_endian" && f != "binary_big_endian") ||
          version != "1.0" || (ls >> rest))
        return fail("not a valid (single) format line");
      format = f == "ascii" ? Format::ascii : f == "binary_little_endian" ? Format::le : Format::be;
      have_format = true;
    } else if (word == "element") {
      Element e;
      std::string count;
      ls >> e.name >> count;
      if (e.name.empty() || count.empty() || count.find_first_not_of("0123456789") != std::string::npos ||
          count.size() > 19 || (ls >> rest))
        return fail("not 'element NAME COUNT'");
      e.count = std::stoull(count);
      for (const auto& other : elements)
        if (other.name == e.name) return fail("element '" + e.name + "' appears twice");
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) return fail("property before any element");
      Property prop;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> prop.name;
        prop.list = true;
        prop.count_size = type_size(ct);
        prop.size = type_size(it);
        prop.is_float = is_float_type(it);
        if (!prop.count_size || !prop.size || is_float_type(ct))
          return fail("list property with unknown or non-integer types");
      } else {
        prop.size = type_size(t);
        prop.is_float = is_float_type(t);
        ls >> prop.name;
        if (!prop.size) return fail("property with unknown type '" + t.substr(0, 24) + "'");
      }
      if (prop.name.empty() || (ls >> rest)) return fail("not 'property TYPE NAME'");
      elements.back().props.push_back(prop);
    } else if (word == "end_header") {
      if (ls >> rest) return fail("text after end_header");
      ended = true;
      break;
    } else if (word != "comment" && word != "obj_info") {
      return fail("unknown keyword '" + word.substr(0, 32) + "'");
    }
  }
  if (!have_format || !ended) return tl::unexpected(path + ": PLY header is incomplete (no format line or end_header)");
  bool have_vertex = false, have_face = false;
  for (const auto& e : elements) {
    if (e.count > 0 && e.props.empty())
      return tl::unexpected(path + ": PLY element '" + e.name + "' has no properties");
    if (e.name == "vertex") {
      have_vertex = true;
      int xyz = 0;
      for (const auto& p : e.props) xyz += !p.list && (p.name == "x" || p.name == "y" || p.name == "z");
      if (xyz != 3) return tl::unexpected(path + ": PLY vertex element needs scalar x, y and z");
    }
    if (e.name == "face") {
      have_face = true;
      if (e.props.size() != 1 || !e.props[0].list || e.props[0].is_float)
        return tl::unexpected(path +
                              ": PLY face element must have exactly one integer list property (the corner indices)");
    }
  }
  if (!have_vertex || !have_face) return tl::unexpected(path + ": PLY needs a vertex and a face element");

  // Walk the body.
  const uint64_t header_end = uint64_t(in.tellg());
  uint64_t vertex_count = 0;
  for (const auto& e : elements)
    if (e.name == "vertex") vertex_count = e.count;
  if (format == Format::ascii) {
    std::string tok;
    auto next_number = [&](bool integer, double& out) {
      if (!(in >> tok)) return false;
      char* end = nullptr;
      out = std::strtod(tok.c_str(), &end);
      if (!end || *end != '\0') return false;
      return !integer || (out == std::floor(out) && std::abs(out) < 9.2e18);
    };
    for (const auto& e : elements)
      for (uint64_t i = 0; i < e.count; ++i)
        for (const auto& p : e.props) {
          double v = 0;
          const std::string where = " in " + e.name + " " + std::to_string(i) + " (" + p.name + ")";
          if (!p.list) {
            if (!next_number(!p.is_float, v))
              return tl::unexpected(path + ": PLY body ends or has a bad number" + where);
            continue;
          }
          if (!next_number(true, v) || v < 0 || v > double(kMaxPlyCorners))
            return tl::unexpected(path + ": PLY list length is missing or out of range" + where);
          const uint64_t n = uint64_t(v);
          for (uint64_t k = 0; k < n; ++k) {
            if (!next_number(!p.is_float, v))
              return tl::unexpected(path + ": PLY body ends or has a bad number" + where);
            if (e.name == "face" && (v < 0 || v >= double(vertex_count)))
              return tl::unexpected(path + ": PLY corner index " + std::to_string(int64_t(v)) + " is not a vertex" +
                                    where);
          }
        }
    return {};
  }
  // Binary: sizes must add up, list lengths must be sane, face indices must be vertices.
  std::vector<char> buf(size_t(std::min<uint64_t>(file_size - std::min(file_size, header_end), uint64_t(1) << 31)));
  in.read(buf.data(), std::streamsize(buf.size()));
  const uint64_t have = uint64_t(in.gcount());
  uint64_t pos = 0;
  auto read_uint = [&](int size, uint64_t& out) {
    if (pos + uint64_t(size) > have) return false;
    unsigned char b[8] = {};
    std::memcpy(b, buf.data() + pos, size_t(size));
    pos += uint64_t(size);
    out = 0;
    for (int k = 0; k < size; ++k) out |= uint64_t(b[format == Format::le ? k : size - 1 - k]) << (8 * k);
    return true;
  };
  for (const auto& e : elements)
    for (uint64_t i = 0; i < e.count; ++i)
      for (const auto& p : e.props) {
        const std::string where = " in " + e.name + " " + std::to_string(i) + " (" + p.name + ")";
        if (!p.list) {
          if (pos + uint64_t(p.size) > have)
            return tl::unexpected(path + ": PLY body ends early" + where + " (truncated?)");
          pos += uint64_t(p.size);
          continue;
        }
        uint64_t n = 0;
        if (!read_uint(p.count_size, n))
          return tl::unexpected(path + ": PLY body ends early" + where + " (truncated?)");
        if (n > kMaxPlyCorners)
          return tl::unexpected(path + ": PLY list length " + std::to_string(n) + " is out of range" + where);
        for (uint64_t k = 0; k < n; ++k) {
          uint64_t idx = 0;
          if (!read_uint(p.size, idx)) return tl::unexpected(path + ": PLY body ends early" + where + " (truncated?)");
          if (e.name == "face") {
            // Signed types: sign-extend.
            int64_t sidx = int64_t(idx);
            if (p.size < 8 && (idx >> (8 * p.size - 1)) & 1) sidx = int64_t(idx) - (int64_t(1) << (8 * p.size));
            if (sidx < 0 || uint64_t(sidx) >= vertex_count)
              return tl::unexpected(path + ": PLY corner index " + std::to_string(sidx) + " is not a vertex" + where);
          }
        }
      }
  return {};
}

// ASCII OFF is checked line by line (OpenMesh's reader allocates without bound on a malformed face line):
// "OFF" magic, counts, nv vertex lines of >= 3 numbers, nf face lines "n i1 .. in" with 3 <= n <= kMaxCorners
// and every index < nv. Binary OFF is left to the reader.
constexpr uint64_t kMaxOffCorners = 4096;  // corners of one polygon

tl::expected<void, std::string> check_off_header(const std::string& path, uint64_t file_size) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  size_t lineno = 0;
  auto next_line = [&](std::vector<std::string>& toks) {
    while (std::getline(in, line)) {
      ++lineno;
      if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
      std::istringstream ls(line);
      toks.clear();
      for (std::string t; ls >> t;) toks.push_back(t);
      if (!toks.empty()) return true;
    }
    return false;
  };
  auto is_uint = [](const std::string& t) {
    return !t.empty() && t.size() <= 19 && t.find_first_not_of("0123456789") == std::string::npos;
  };
  auto is_number = [](const std::string& t) {
    char* end = nullptr;
    std::strtod(t.c_str(), &end);
    return end && *end == '\0' && !t.empty();
  };
  std::vector<std::string> toks;
  static const std::regex kMagic("^(ST)?C?N?4?n?OFF$");
  if (!next_line(toks) || !std::regex_match(toks[0], kMagic))
    return tl::unexpected(path + ": not an OFF file (no 'OFF' magic)");
  if (toks[0] != "OFF" && toks[0] != "COFF" && toks[0] != "NOFF" && toks[0] != "CNOFF")
    return tl::unexpected(path + ": OFF variant '" + toks[0] + "' is not supported (use OFF, COFF, NOFF or CNOFF)");
  if (toks.size() > 1 && toks[1] == "BINARY") return {};  // binary OFF: left to the reader (rare)
  if (toks.size() == 1) {
    if (!next_line(toks)) return tl::unexpected(path + ": OFF counts are missing");
  } else {
    toks.erase(toks.begin());  // counts on the magic line
  }
  if (toks.size() < 2 || !is_uint(toks[0]) || !is_uint(toks[1]))
    return tl::unexpected(path + ": line " + std::to_string(lineno) + ": OFF counts are not numbers");
  const uint64_t nv = std::stoull(toks[0]), nf = std::stoull(toks[1]);
  if (nf == 0) return tl::unexpected(path + ": no faces (the OFF header declares 0)");
  if (nv * 6 + nf * 8 > file_size || nv > (uint64_t(1) << 40) || nf > (uint64_t(1) << 40))
    return tl::unexpected(path + ": OFF header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                          " faces, more than the " + std::to_string(file_size) + "-byte file can hold (truncated?)");
  for (uint64_t i = 0; i < nv; ++i) {
    if (!next_line(toks))
      return tl::unexpected(path + ": OFF ends after " + std::to_string(i) + " of " + std::to_string(nv) +
                            " vertices (truncated?)");
    if (toks.size() < 3 || !is_number(toks[0]) || !is_number(toks[1]) || !is_number(toks[2]))
      return tl::unexpected(path + ": line " + std::to_string(lineno) + ": a vertex needs three numbers");
  }
  for (uint64_t i = 0; i < nf; ++i) {
    if (!next_line(toks))
      return tl::unexpected(path + ": OFF ends after " + std::to_string(i) + " of " + std::to_string(nf) +
                            " faces (truncated?)");
    if (!is_uint(toks[0]))
      return tl::unexpected(path + ": line " + std::to_string(lineno) + ": face corner count is not a number");
    const uint64_t n = std::stoull(toks[0]);
    if (n < 3 || n > kMaxOffCorners || toks.size() < n + 1)
      return tl::unexpected(path + ": line " + std::to_string(lineno) + ": a face needs 3.." +
                            std::to_string(kMaxOffCorners) + " corner indices");
    for (uint64_t k = 1; k <= n; ++k)
      if (!is_uint(toks[k]) || std::stoull(toks[k]) >= nv)
        return tl::unexpected(path + ": line " + std::to_string(lineno) + ": corner index '" + toks[k].substr(0, 24) +
                              "' is not a vertex (0.." + std::to_string(nv) + ")");
  }
  return {};
}

// OBJ is checked line by line (OpenMesh's reader asserts on malformed face tokens): known keywords only,
// "v" with >= 3 numbers, "f" with >= 3 corners of the form i, i/j, i//k, i/j/k naming an existing vertex.
tl::expected<void, std::string> check_obj(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  int64_t vertices = 0;
  auto is_number = [](const std::string& t) {
    char* end = nullptr;
    std::strtod(t.c_str(), &end);
    return !t.empty() && end && *end == '\0';
  };
  auto parse_index = [](const std::string& t, size_t from, size_t to, int64_t& out) {
    if (to <= from || to - from > 12) return false;
    size_t i = from;
    if (t[i] == '-' || t[i] == '+') ++i;
    if (i == to) return false;
    for (size_t k = i; k < to; ++k)
      if (!std::isdigit(static_cast<unsigned char>(t[k]))) return false;
    out = std::stoll(t.substr(from, to - from));
    return out != 0;
  };
  for (size_t lineno = 1; std::getline(in, line); ++lineno) {
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    std::vector<std::string> toks;
    for (std::string t; ls >> t;) toks.push_back(t);
    if (toks.empty()) continue;
    const std::string& k = toks[0];
    auto fail = [&](const std::string& why) {
      return tl::unexpected(path + ": line " + std::to_string(lineno) + ": " + why);
    };
    if (k == "v") {
      if (toks.size() < 4 || !is_number(toks[1]) || !is_number(toks[2]) || !is_number(toks[3]))
        return fail("a vertex needs three numbers");
      ++vertices;
    } else if (k == "vt" || k == "vn" || k == "vp") {
      for (size_t i = 1; i < toks.size(); ++i)
        if (!is_number(toks[i])) return fail("'" + k + "' needs numbers");
    } else if (k == "f" || k == "l") {
      if (toks.size() < (k == "f" ? 4u : 3u))
        return fail(k == "f" ? "a face needs at least three corners" : "a line needs two points");
      for (size_t i = 1; i < toks.size(); ++i) {
        const std::string& t = toks[i];
        const size_t slash = t.find('/');
        int64_t idx = 0;
        if (!parse_index(t, 0, slash == std::string::npos ? t.size() : slash, idx))
          return fail("corner '" + t.substr(0, 24) + "' is not a vertex index");
        if (slash != std::string::npos) {
          const size_t slash2 = t.find('/', slash + 1);
          int64_t other = 0;
          const size_t end1 = slash2 == std::string::npos ? t.size() : slash2;
          if (end1 > slash + 1 && !parse_index(t, slash + 1, end1, other))
            return fail("corner '" + t.substr(0, 24) + "' has a bad texture index");
          if (slash2 != std::string::npos && (slash2 + 1 >= t.size() || !parse_index(t, slash2 + 1, t.size(), other)))
            return fail("corner '" + t.substr(0, 24) + "' has a bad normal index");
          if (slash2 != std::string::npos && t.find('/', slash2 + 1) != std::string::npos)
            return fail("corner '" + t.substr(0, 24) + "' has too many '/'");
        }
        if (idx > vertices || -idx > vertices)
          return fail("corner '" + t.substr(0, 24) + "' names a vertex not defined yet (" + std::to_string(vertices) +
                      " so far)");
      }
    } else if (k != "g" && k != "o" && k != "s" && k != "usemtl" && k != "mtllib") {
      return fail("unknown OBJ keyword '" + k.substr(0, 24) + "'");
    }
  }
  return {};
}

tl::expected<void, std::string> check_stl(const std::string& path, uint64_t file_size) {
  std::ifstream in(path, std::ios::binary);
  char header[84] = {};
  in.read(header, 84);
  const auto got = uint64_t(in.gcount());
  const bool solid = got >= 5 && std::memcmp(header, "solid", 5) == 0;
  if (got < 84) {
    if (solid) return {};
    return tl::unexpected(path + ": too short for a binary STL (" + std::to_string(file_size) +
                          " bytes, need 84) and not ASCII");
  }
  uint32_t n = 0;
  std::memcpy(&n, header + 80, 4);
  const uint64_t need = 84 + uint64_t(n) * 50;
  if (need == file_size) {
    // OpenMesh's STL reader merges vertices through an ordered map, where NaN compares equal to anything:
    // a non-finite coordinate would silently glue triangles together. Refuse it here.
    char rec[50];
    for (uint32_t t = 0; t < n && in.read(rec, 50); ++t) {
      float v[12];
      std::memcpy(v, rec, sizeof v);
      for (int k = 3; k < 12; ++k)
        if (!std::isfinite(v[k]))
          return tl::unexpected(path + ": triangle " + std::to_string(t) +
                                " has a NaN/Inf coordinate (the STL cannot be read without mangling it)");
    }
    return {};
  }
  if (solid) return {};  // ASCII STL
  return tl::unexpected(path + ": binary STL declares " + std::to_string(n) + " triangles (" + std::to_string(need) +
                        " bytes) but the file has " + std::to_string(file_size) + " bytes (truncated?)");
}

// Text formats: OpenMesh's readers skip a coordinate they cannot parse ("nan", "inf"), which would shift
// every later vertex index and silently rewire faces. Find such tokens first and name the line.
tl::expected<void, std::string> check_text_numbers(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (size_t lineno = 1; std::getline(in, line); ++lineno) {
    if (lineno == 1 && line.rfind("ply", 0) == 0) continue;
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      size_t j = i;
      while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
      if (j > i && j - i <= 10) {
        std::string tok = line.substr(i, j - i);
        for (auto& c : tok) c = char(std::tolower(static_cast<unsigned char>(c)));
        if (!tok.empty() && (tok[0] == '+' || tok[0] == '-')) tok.erase(0, 1);
        if (tok == "nan" || tok == "inf" || tok == "infinity" || tok.rfind("nan(", 0) == 0)
          return tl::unexpected(path + ": line " + std::to_string(lineno) + " has a non-finite coordinate '" +
                                line.substr(i, j - i) + "'");
      }
      i = j;
    }
  }
  return {};
}

bool ply_is_ascii(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (int k = 0; k < 64 && std::getline(in, line); ++k)
    if (line.rfind("format", 0) == 0) return line.find("ascii") != std::string::npos;
  return false;
}

bool stl_is_ascii(const std::string& path, uint64_t file_size) {
  std::ifstream in(path, std::ios::binary);
  char header[84] = {};
  in.read(header, 84);
  if (in.gcount() < 84) return true;
  uint32_t n = 0;
  std::memcpy(&n, header + 80, 4);
  return 84 + uint64_t(n) * 50 != file_size && std::memcmp(header, "solid", 5) == 0;
}

// ---------------------------------------------------------------------------------------------------------
// Collects what a reader finds, checking every index. Never allocates beyond `limit` entries.
class SoupImporter final : public OpenMesh::IO::BaseImporter {
 public:
  using VH = OpenMesh::VertexHandle;
  using FH = OpenMesh::FaceHandle;
  using HH = OpenMesh::HalfedgeHandle;
  using EH = OpenMesh::EdgeHandle;

  explicit SoupImporter(size_t limit) : m_limit(limit) {}

  std::vector<glm::dvec3> points;
  std::vector<std::array<uint32_t, 3>> triangles;
  size_t polygons = 0, polygons_triangulated = 0, missing_vertex_faces = 0, degenerate_corner_faces = 0;
  bool overflow = false;

  VH add_vertex(const OpenMesh::Vec3f& p) override { return add_vertex(OpenMesh::Vec3d(p[0], p[1], p[2])); }
  VH add_vertex(const OpenMesh::Vec3d& p) override {
    if (points.size() >= m_limit) {
      overflow = true;
      return VH(int(m_limit));
    }
    points.emplace_back(p[0], p[1], p[2]);
    return VH(int(points.size() - 1));
  }
  VH add_vertex() override { return add_vertex(OpenMesh::Vec3d(0, 0, 0)); }
  HH add_edge(VH, VH) override { return HH(); }
  FH add_face(const VHandles& idx) override {
    ++polygons;
    if (idx.size() < 3) {
      ++missing_vertex_faces;
      return FH();
    }
    for (const auto& v : idx)
      if (!v.is_valid() || size_t(v.idx()) >= points.size()) {
        ++missing_vertex_faces;
        return FH();
      }
    if (idx.size() > 3) ++polygons_triangulated;
    for (size_t i = 1; i + 1 < idx.size(); ++i) {
      if (triangles.size() >= m_limit) {
        overflow = true;
        return FH();
      }
      triangles.push_back({uint32_t(idx[0].idx()), uint32_t(idx[i].idx()), uint32_t(idx[i + 1].idx())});
    }
    return FH(int(polygons - 1));
  }
  FH add_face(HH) override { return FH(); }
  void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(FH, int) override {}
  void set_point(VH v, const OpenMesh::Vec3f& p) override {
    if (v.is_valid() && size_t(v.idx()) < points.size()) points[size_t(v.idx())] = {p[0], p[1], p[2]};
  }
  void set_halfedge(VH, HH) override {}
  void set_normal(VH, const OpenMesh::Vec3f&) override {}
  void set_normal(VH, const OpenMesh::Vec3d&) override {}
  void set_color(VH, const OpenMesh::Vec3uc&) override {}
  void set_color(VH, const OpenMesh::Vec4uc&) override {}
  void set_color(VH, const OpenMesh::Vec3f&) override {}
  void set_color(VH, const OpenMesh::Vec4f&) override {}
  void set_texcoord(VH, const OpenMesh::Vec2f&) override {}
  void set_status(VH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(HH, HH) override {}
  void set_face(HH, FH) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HH, const OpenMesh::Vec2f&) override {}
  void set_texcoord(VH, const OpenMesh::Vec3f&) override {}
  void set_texcoord(HH, const OpenMesh::Vec3f&) override {}
  void set_status(HH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(EH, const OpenMesh::Vec3uc&) override {}
  void set_color(EH, const OpenMesh::Vec4uc&) override {}
  void set_color(EH, const OpenMesh::Vec3f&) override {}
  void set_color(EH, const OpenMesh::Vec4f&) override {}
  void set_status(EH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(FH, const OpenMesh::Vec3f&) override {}
  void set_normal(FH, const OpenMesh::Vec3d&) override {}
  void set_color(FH, const OpenMesh::Vec3uc&) override {}
  void set_color(FH, const OpenMesh::Vec4uc&) override {}
  void set_color(FH, const OpenMesh::Vec3f&) override {}
  void set_color(FH, const OpenMesh::Vec4f&) override {}
  void set_status(FH, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}
  bool is_triangle_mesh() const override { return false; }
  void reserve(unsigned int, unsigned int, unsigned int) override {}  // counts are untrusted: no allocation
  size_t n_vertices() const override { return points.size(); }
  size_t n_faces() const override { return polygons; }
  size_t n_edges() const override { return 0; }

 private:
  size_t m_limit;
};

// RAII: silence OpenMesh's own stderr chatter while a reader runs (we report in one place).
struct QuietOpenMesh {
  QuietOpenMesh() {
    omerr().disable();
    omlog().disable();
    omout().disable();
  }
  ~QuietOpenMesh() {
    omerr().enable();
    omlog().enable();
    omout().enable();
  }
};

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

inline uint64_t edge_key(uint32_t a, uint32_t b) { return (uint64_t(std::min(a, b)) << 32) | std::max(a, b); }

struct PositionHash {
  size_t operator()(const glm::dvec3& p) const {
    uint64_t h = 1469598103934665603ull;
    for (double d : {p.x, p.y, p.z}) {
      if (d == 0.0) d = 0.0;  // +0 and -0 are the same position
      uint64_t bits;
      std::memcpy(&bits, &d, 8);
      h = (h ^ bits) * 1099511628211ull;
    }
    return size_t(h);
  }
};

double tri_area(const std::vector<glm::dvec3>& p, const std::array<uint32_t, 3>& t) {
  return 0.5 * glm::length(glm::cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]));
}

// Counts the soup's defects into `r` (before any repair).
void analyze_soup(const TriangleSoup& s, MeshReport& r) {
  const size_t nv = s.points.size(), nf = s.triangles.size();
  for (const auto& p : s.points)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) ++r.nonfinite_vertices;
  {
    std::unordered_set<glm::dvec3, PositionHash> seen;
    seen.reserve(nv);
    for (const auto& p : s.points)
      if (!seen.insert(p).second) ++r.duplicate_vertices;
  }
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const auto& p : s.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  const double diag2 = nv ? glm::dot(hi - lo, hi - lo) : 0.0;
  std::vector<uint8_t> used(nv, 0);
  {
    std::vector<std::array<uint32_t, 3>> sorted(nf);
    for (size_t i = 0; i < nf; ++i) {
      auto t = s.triangles[i];
      for (auto v : t) used[v] = 1;
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || tri_area(s.points, t) <= kDegenerateAreaRelative * diag2 ||
          !std::isfinite(tri_area(s.points, t)))
        ++r.degenerate_faces;
      std::sort(t.begin(), t.end());
      sorted[i] = t;
    }
    std::sort(sorted.begin(), sorted.end());
    for (size_t i = 1; i < nf; ++i)
      if (sorted[i] == sorted[i - 1]) ++r.duplicate_faces;
  }
  r.unreferenced_vertices = size_t(std::count(used.begin(), used.end(), uint8_t{0}));
}

// The expensive part: edge use counts, orientation agreement, vertex fans. Needed only when OpenMesh refused
// a face (a clean manifold mesh cannot have any of these) or before a repair.
void analyze_soup_edges(const TriangleSoup& s, MeshReport& r) {
  const size_t nv = s.points.size(), nf = s.triangles.size();
  // Edges: (key, +1 if a<b direction, face) sorted; groups give use counts and orientation agreement.
  struct E {
    uint64_t key;
    uint32_t face;
    int8_t dir;
  };
  std::vector<E> edges;
  edges.reserve(nf * 3);
  for (uint32_t f = 0; f < nf; ++f) {
    const auto& t = s.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (a == b) continue;
      edges.push_back({edge_key(a, b), f, int8_t(a < b ? 1 : -1)});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const E& x, const E& y) { return x.key < y.key; });
  std::vector<uint8_t> nonmanifold_vertex_flag(nv, 0);
  // Vertex fans: faces around a vertex joined through its manifold edges.
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    const size_t uses = j - i;
    if (uses > 2) {
      ++r.non_manifold_edges;
    } else if (uses == 2) {
      if (edges[i].dir == edges[i + 1].dir) ++r.inconsistent_edges;
    }
    i = j;
  }
  // A vertex is non-manifold when its incident faces split into more than one fan. Corners (face, vertex)
  // are joined across every edge used by exactly two faces; a vertex whose corners end in more than one
  // set is non-manifold. One union-find over 3·faces corners.
  UnionFind corners(nf * 3);
  auto corner_of = [&](uint32_t f, uint32_t v) {
    const auto& t = s.triangles[f];
    return uint32_t(f * 3 + (t[0] == v ? 0u : t[1] == v ? 1u : 2u));
  };
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    if (j - i == 2) {
      const uint32_t a = uint32_t(edges[i].key >> 32), b = uint32_t(edges[i].key & 0xffffffffu);
      const uint32_t f1 = edges[i].face, f2 = edges[i + 1].face;
      corners.unite(corner_of(f1, a), corner_of(f2, a));
      corners.unite(corner_of(f1, b), corner_of(f2, b));
    }
    i = j;
  }
  std::vector<uint32_t> first_root(nv, UINT32_MAX);
  for (uint32_t f = 0; f < nf; ++f)
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t v = s.triangles[f][k];
      if (k > 0 && s.triangles[f][k - 1] == v) continue;  // repeated corner (degenerate face)
      const uint32_t root = corners.find(f * 3 + k);
      if (first_root[v] == UINT32_MAX)
        first_root[v] = root;
      else if (first_root[v] != root)
        nonmanifold_vertex_flag[v] = 1;
    }
  r.non_manifold_vertices =
      size_t(std::count(nonmanifold_vertex_flag.begin(), nonmanifold_vertex_flag.end(), uint8_t{1}));
}

// Safe repairs, in order; each appends a line to r.repairs when it changed something.
void repair_soup(TriangleSoup& s, const LoadOptions& opt, MeshReport& r) {
  const size_t nv = s.points.size();
  auto finite = [](const glm::dvec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); };
  // 1. Drop faces touching non-finite vertices.
  {
    const size_t before = s.triangles.size();
    std::erase_if(s.triangles, [&](const auto& t) {
      return !finite(s.points[t[0]]) || !finite(s.points[t[1]]) || !finite(s.points[t[2]]);
    });
    if (before != s.triangles.size())
      r.repairs.push_back("dropped " + std::to_string(before - s.triangles.size()) +
                          " faces touching NaN/Inf vertices");
  }
  // 2. Weld vertices within the tolerance (grid hashing, 27 neighbour cells).
  {
    const double h = std::max(opt.weld_tolerance_mm, 1e-300);
    std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
    auto cell = [&](const glm::dvec3& p) { return glm::i64vec3(glm::floor(p / h)); };
    auto key = [](glm::i64vec3 c) {
      return (uint64_t(c.x) * 73856093ull) ^ (uint64_t(c.y) * 19349663ull) ^ (uint64_t(c.z) * 83492791ull);
    };
    std::vector<uint32_t> rep(nv);
    size_t welded = 0;
    for (uint32_t i = 0; i < nv; ++i) {
      rep[i] = i;
      const auto& p = s.points[i];
      if (!finite(p)) continue;
      const auto c = cell(p);
      bool found = false;
      for (int dx = -1; dx <= 1 && !found; ++dx)
        for (int dy = -1; dy <= 1 && !found; ++dy)
          for (int dz = -1; dz <= 1 && !found; ++dz) {
            auto it = grid.find(key(c + glm::i64vec3(dx, dy, dz)));
            if (it == grid.end()) continue;
            for (uint32_t j : it->second)
              if (glm::length(s.points[j] - p) <= opt.weld_tolerance_mm) {
                rep[i] = j;
                found = true;
                break;
              }
          }
      if (found)
        ++welded;
      else
        grid[key(c)].push_back(i);
    }
    if (welded) {
      for (auto& t : s.triangles)
        for (auto& v : t) v = rep[v];
      r.repairs.push_back("welded " + std::to_string(welded) + " vertices within " +
                          std::to_string(opt.weld_tolerance_mm) + " mm");
    }
  }
  // 3. Drop degenerate faces (repeated corner after welding, zero area).
  {
    glm::dvec3 lo(1e300), hi(-1e300);
    for (const auto& p : s.points)
      if (finite(p)) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
    const double diag2 = glm::dot(hi - lo, hi - lo);
    const size_t before = s.triangles.size();
    std::erase_if(s.triangles, [&](const auto& t) {
      return t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || tri_area(s.points, t) <= kDegenerateAreaRelative * diag2;
    });
    if (before != s.triangles.size())
      r.repairs.push_back("dropped " + std::to_string(before - s.triangles.size()) + " degenerate faces");
  }
  // 4. Drop duplicate faces (same three vertices, any order), keeping the first.
  {
    std::vector<std::array<uint32_t, 3>> kept;
    kept.reserve(s.triangles.size());
    std::set<std::array<uint32_t, 3>> exact;
    for (const auto& t : s.triangles) {
      auto k = t;
      std::sort(k.begin(), k.end());
      if (exact.insert(k).second) kept.push_back(t);
    }
    if (kept.size() != s.triangles.size())
      r.repairs.push_back("dropped " + std::to_string(s.triangles.size() - kept.size()) + " duplicate faces");
    s.triangles = std::move(kept);
  }
  // 5. Consistent orientation: breadth-first over manifold edges, flipping neighbours that disagree.
  {
    const size_t nf = s.triangles.size();
    struct E {
      uint64_t key;
      uint32_t face;
    };
    std::vector<E> edges;
    edges.reserve(nf * 3);
    for (uint32_t f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k)
        edges.push_back({edge_key(s.triangles[f][size_t(k)], s.triangles[f][size_t((k + 1) % 3)]), f});
    std::sort(edges.begin(), edges.end(),
              [](const E& a, const E& b) { return a.key < b.key || (a.key == b.key && a.face < b.face); });
    std::vector<std::vector<uint32_t>> adj(nf);
    for (size_t i = 0; i < edges.size();) {
      size_t j = i;
      while (j < edges.size() && edges[j].key == edges[i].key) ++j;
      if (j - i == 2) {
        adj[edges[i].face].push_back(edges[i + 1].face);
        adj[edges[i + 1].face].push_back(edges[i].face);
      }
      i = j;
    }
    auto has_directed = [&](const std::array<uint32_t, 3>& t, uint32_t a, uint32_t b) {
      for (int k = 0; k < 3; ++k)
        if (t[size_t(k)] == a && t[size_t((k + 1) % 3)] == b) return true;
      return false;
    };
    std::vector<uint8_t> seen(nf, 0);
    size_t flipped = 0;
    std::vector<uint32_t> queue;
    for (uint32_t seed = 0; seed < nf; ++seed) {
      if (seen[seed]) continue;
      seen[seed] = 1;
      queue.assign(1, seed);
      for (size_t qi = 0; qi < queue.size(); ++qi) {
        const uint32_t f = queue[qi];
        const auto& t = s.triangles[f];
        for (uint32_t g : adj[f]) {
          if (seen[g]) continue;
          seen[g] = 1;
          // Shared edge must run opposite ways in f and g.
          auto& u = s.triangles[g];
          bool agree = true;
          for (int k = 0; k < 3; ++k) {
            const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
            if (has_directed(u, a, b)) agree = false;
          }
          if (!agree) {
            std::swap(u[1], u[2]);
            ++flipped;
          }
          queue.push_back(g);
        }
      }
    }
    if (flipped) r.repairs.push_back("flipped " + std::to_string(flipped) + " faces to make orientation consistent");
  }
}

void finish_report(const PanelMesh& mesh, MeshReport& r) {
  r.vertices = mesh.n_vertices();
  r.faces = mesh.n_faces();
  UnionFind uf(mesh.n_faces());
  for (auto e : mesh.edges()) {
    auto h = mesh.halfedge_handle(e, 0);
    auto f0 = mesh.face_handle(h), f1 = mesh.face_handle(mesh.opposite_halfedge_handle(h));
    if (f0.is_valid() && f1.is_valid()) uf.unite(uint32_t(f0.idx()), uint32_t(f1.idx()));
  }
  size_t comps = 0;
  for (uint32_t f = 0; f < mesh.n_faces(); ++f)
    if (uf.find(f) == f) ++comps;
  r.components = comps;
  std::vector<uint8_t> seen(mesh.n_halfedges(), 0);
  size_t loops = 0;
  for (auto h : mesh.halfedges()) {
    if (!mesh.is_boundary(h) || seen[size_t(h.idx())]) continue;
    ++loops;
    auto c = h;
    size_t guard = 0;
    do {
      seen[size_t(c.idx())] = 1;
      c = mesh.next_halfedge_handle(c);
    } while (c != h && ++guard < mesh.n_halfedges());
  }
  r.boundary_loops = loops;
  r.area_mm2 = surface_area(mesh);
  r.bounds = bounding_box(mesh);
  if (r.non_manifold_edges)
    r.warnings.push_back(std::to_string(r.non_manifold_edges) + " non-manifold edges (used by more than two faces)");
  if (r.non_manifold_vertices) r.warnings.push_back(std::to_string(r.non_manifold_vertices) + " non-manifold vertices");
  if (r.faces_on_duplicated_vertices)
    r.warnings.push_back(std::to_string(r.faces_on_duplicated_vertices) +
                         " faces could not join their neighbours and were attached on duplicated vertices");
  if (r.degenerate_faces)
    r.warnings.push_back(std::to_string(r.degenerate_faces) + " degenerate faces (repeated corner or zero area)");
  if (r.duplicate_faces) r.warnings.push_back(std::to_string(r.duplicate_faces) + " duplicate faces");
  if (r.duplicate_vertices) r.warnings.push_back(std::to_string(r.duplicate_vertices) + " duplicate vertices");
  if (r.inconsistent_edges)
    r.warnings.push_back(std::to_string(r.inconsistent_edges) + " edges with inconsistent orientation");
  if (r.missing_vertex_faces)
    r.warnings.push_back(std::to_string(r.missing_vertex_faces) + " faces named missing vertices and were dropped");
  if (r.unreferenced_vertices)
    r.warnings.push_back(std::to_string(r.unreferenced_vertices) + " vertices are used by no face");
  if (r.nonfinite_vertices)
    r.warnings.push_back(std::to_string(r.nonfinite_vertices) + " vertices have NaN/Inf coordinates");
}

}  // namespace

tl::expected<LoadedMesh, std::string> build_mesh(TriangleSoup soup, const LoadOptions& options,
                                                 const std::string& name) {
  LoadedMesh out;
  auto r = build_mesh_into(std::move(soup), out.mesh, options, name);
  if (!r) return tl::unexpected(r.error());
  out.report = std::move(*r);
  return out;
}

tl::expected<MeshReport, std::string> build_mesh_into(TriangleSoup soup, PanelMesh& mesh, const LoadOptions& options,
                                                      const std::string& name) {
  assert(mesh.n_vertices() == 0 && mesh.n_faces() == 0);
  MeshReport out_report;
  MeshReport& r = out_report;
  r.path = name;
  if (r.file_vertices == 0) r.file_vertices = soup.points.size();
  if (r.file_faces == 0) r.file_faces = soup.triangles.size();
  for (const auto& t : soup.triangles)
    for (auto v : t)
      if (v >= soup.points.size())
        return tl::unexpected(name + ": a face names vertex " + std::to_string(v) + " of " +
                              std::to_string(soup.points.size()));
  analyze_soup(soup, r);
  if (options.repair) analyze_soup_edges(soup, r);  // on the input, before repair changes it
  if (r.nonfinite_vertices && !options.repair)
    return tl::unexpected(name + ": " + std::to_string(r.nonfinite_vertices) +
                          " vertices have NaN/Inf coordinates; load with --repair to drop them and their faces");
  if (options.repair) repair_soup(soup, options, r);

  QuietOpenMesh quiet;
  // Only referenced, finite vertices enter the mesh.
  std::vector<int> remap(soup.points.size(), -1);
  for (const auto& t : soup.triangles)
    for (auto v : t) remap[v] = 0;
  size_t used = 0;
  for (auto m : remap) used += m == 0;
  // Headroom so the first edits (a cut adds a few thousand elements) do not reallocate every array.
  const size_t nf = soup.triangles.size(), ne = nf * 3 / 2 + 3;
  mesh.reserve(used + used / 16 + 4096, ne + ne / 16 + 8192, nf + nf / 16 + 8192);
  for (size_t i = 0; i < soup.points.size(); ++i)
    if (remap[i] == 0) remap[i] = mesh.add_vertex(to_om(soup.points[i])).idx();
  for (const auto& t : soup.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // a repeated corner cannot be a face
    PanelMesh::VertexHandle a(remap[t[0]]), b(remap[t[1]]), c(remap[t[2]]);
    auto f = mesh.add_face(a, b, c);
    if (!f.is_valid()) {
      // Non-manifold or inconsistently oriented here: keep the face on its own copies of the corners.
      // Copies: add_vertex may reallocate the point array that mesh.point() refers into.
      const OpenMesh::Vec3d pa = mesh.point(a), pb = mesh.point(b), pc = mesh.point(c);
      auto a2 = mesh.add_vertex(pa), b2 = mesh.add_vertex(pb), c2 = mesh.add_vertex(pc);
      f = mesh.add_face(a2, b2, c2);
      assert(f.is_valid());
      ++r.faces_on_duplicated_vertices;
    }
    mesh.set_region(f, 0);
  }
  if (!options.repair) {
    if (r.faces_on_duplicated_vertices > 0) {
      analyze_soup_edges(soup, r);
    } else {
      // Every face joined cleanly: no non-manifold edge and no orientation conflict is possible; a vertex
      // can still be a bow-tie (two fans touching), which shows as two boundary gaps around it.
      std::vector<uint8_t> gaps(mesh.n_vertices(), 0);
      for (auto h : mesh.halfedges())
        if (mesh.is_boundary(h)) {
          auto& g = gaps[size_t(mesh.from_vertex_handle(h).idx())];
          if (g < 2) ++g;
        }
      r.non_manifold_vertices = size_t(std::count(gaps.begin(), gaps.end(), uint8_t{2}));
    }
  }
  for (auto e : mesh.edges()) mesh.set_feature(e, mesh.is_boundary(e) ? kEdgeOutline : 0);
  update_normals(mesh);
  finish_report(mesh, r);
  return out_report;
}

tl::expected<LoadedMesh, std::string> load_mesh(const std::string& path, const LoadOptions& options) {
  LoadedMesh out;
  auto r = load_mesh_into(path, out.mesh, options);
  if (!r) return tl::unexpected(r.error());
  out.report = std::move(*r);
  return out;
}

tl::expected<MeshReport, std::string> load_mesh_into(const std::string& path, PanelMesh& mesh,
                                                     const LoadOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return tl::unexpected(path + ": no such file");
  if (!fs::is_regular_file(path, ec)) return tl::unexpected(path + ": not a regular file");
  const uint64_t size = fs::file_size(path, ec);
  if (ec) return tl::unexpected(path + ": cannot read size (" + ec.message() + ")");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) return tl::unexpected(path + ": cannot open (" + std::string(std::strerror(errno)) + ")");
  }
  if (size == 0) return tl::unexpected(path + ": file is empty");
  if (size > options.max_file_bytes)
    return tl::unexpected(path + ": " + std::to_string(size) + " bytes is over the " +
                          std::to_string(options.max_file_bytes) + "-byte limit");
  const std::string ext = lower_ext(path);
  std::string format;
  if (ext == ".ply") {
    format = "ply";
    if (auto ok = check_ply_header(path, size); !ok) return tl::unexpected(ok.error());
  } else if (ext == ".off") {
    format = "off";
    if (auto ok = check_off_header(path, size); !ok) return tl::unexpected(ok.error());
  } else if (ext == ".stl" || ext == ".stla" || ext == ".stlb") {
    format = "stl";
    if (auto ok = check_stl(path, size); !ok) return tl::unexpected(ok.error());
  } else if (ext == ".obj") {
    format = "obj";
    if (auto ok = check_obj(path); !ok) return tl::unexpected(ok.error());
  } else {
    return tl::unexpected(path + ": unknown mesh format '" + ext + "' (use .obj, .ply, .stl or .off)");
  }
  const bool text = format == "obj" || format == "off" || (format == "ply" && ply_is_ascii(path)) ||
                    (format == "stl" && stl_is_ascii(path, size));
  if (text)
    if (auto ok = check_text_numbers(path); !ok) return tl::unexpected(ok.error());
  // No element can take less than one byte, so the file size bounds every count.
  SoupImporter importer(size_t(size) + 16);
  bool ok = false;
  {
    QuietOpenMesh quiet;
    OpenMesh::IO::Options opt;
    try {
      ok = OpenMesh::IO::IOManager().read(path, importer, opt);
    } catch (const std::exception& e) {
      return tl::unexpected(path + ": reader failed (" + e.what() + ")");
    }
  }
  if (!ok) return tl::unexpected(path + ": OpenMesh could not parse this " + format + " file (malformed or truncated)");
  if (importer.overflow) return tl::unexpected(path + ": more elements than the file size allows (malformed)");
  if (importer.triangles.empty())
    return tl::unexpected(path + ": no faces (" + std::to_string(importer.points.size()) + " vertices read)");
  TriangleSoup soup{std::move(importer.points), std::move(importer.triangles)};
  const size_t file_vertices = soup.points.size();
  auto built = build_mesh_into(std::move(soup), mesh, options, path);
  if (!built) {
    mesh.clear();
    return built;
  }
  built->format = format;
  built->file_vertices = file_vertices;
  built->file_faces = importer.polygons;
  built->polygons_triangulated = importer.polygons_triangulated;
  built->missing_vertex_faces = importer.missing_vertex_faces;
  if (importer.missing_vertex_faces)
    built->warnings.push_back(std::to_string(importer.missing_vertex_faces) +
                              " faces named missing vertices and were dropped");
  if (importer.polygons_triangulated)
    built->warnings.push_back(std::to_string(importer.polygons_triangulated) + " polygons were fan-triangulated");
  return built;
}

tl::expected<void, std::string> save_mesh(const PanelMesh& mesh_in, const std::string& path,
                                          const SaveOptions& options) {
  const std::string ext = lower_ext(path);
  if (ext != ".ply" && ext != ".stl" && ext != ".obj" && ext != ".off")
    return tl::unexpected(path + ": unknown mesh format '" + ext + "' (use .obj, .ply, .stl or .off)");
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return tl::unexpected(path + ": folder " + dir.string() + " does not exist");
  const fs::path tmp = dir / ("." + target.stem().string() + ".tmp-" + std::to_string(::getpid()) + ext);

  const PanelMesh* mesh = &mesh_in;
  PanelMesh compact;
  bool any_deleted = false;
  for (auto f : mesh_in.faces())
    if (mesh_in.status(f).deleted()) {
      any_deleted = true;
      break;
    }
  if (any_deleted) {
    compact = mesh_in;
    compact.garbage_collection();
    mesh = &compact;
  }
  OpenMesh::IO::Options opt;
  if (options.binary && (ext == ".ply" || ext == ".stl")) opt += OpenMesh::IO::Options::Binary;
  bool ok = false;
  {
    QuietOpenMesh quiet;
    ok = OpenMesh::IO::write_mesh(*mesh, tmp.string(), opt, 17);
  }
  if (!ok || !fs::exists(tmp, ec) || (mesh->n_faces() > 0 && fs::file_size(tmp, ec) == 0)) {
    fs::remove(tmp, ec);
    return tl::unexpected(path + ": write failed (disk full or no permission?)");
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return tl::unexpected(path + ": cannot move the written file into place (" + ec.message() + ")");
  }
  return {};
}

tl::expected<void, std::string> write_text_atomic(const std::string& path, const std::string& text) {
  const fs::path target(path);
  const fs::path tmp = (target.has_parent_path() ? target.parent_path() : fs::path(".")) /
                       ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) {
      std::error_code ignore;
      fs::remove(tmp, ignore);
      return tl::unexpected(path + ": write failed (disk full or no permission?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return tl::unexpected(path + ": cannot move the written file into place (" + ec.message() + ")");
  }
  return {};
}

std::string MeshReport::to_text() const {
  std::ostringstream os;
  os << path << " (" << format << ")\n"
     << "  vertices " << vertices << ", faces " << faces << " (file: " << file_vertices << " vertices, " << file_faces
     << " faces)\n"
     << "  components " << components << ", boundary loops " << boundary_loops << "\n"
     << "  area " << area_mm2 << " mm^2, bounds [" << bounds.min.x << ", " << bounds.min.y << ", " << bounds.min.z
     << "] .. [" << bounds.max.x << ", " << bounds.max.y << ", " << bounds.max.z << "] mm\n"
     << "  non-manifold edges " << non_manifold_edges << ", non-manifold vertices " << non_manifold_vertices << "\n"
     << "  degenerate faces " << degenerate_faces << ", duplicate faces " << duplicate_faces << ", duplicate vertices "
     << duplicate_vertices << ", NaN/Inf vertices " << nonfinite_vertices << "\n"
     << "  inconsistently oriented edges " << inconsistent_edges << ", unreferenced vertices " << unreferenced_vertices
     << "\n";
  for (const auto& w : warnings) os << "  warning: " << w << "\n";
  for (const auto& rp : repairs) os << "  repaired: " << rp << "\n";
  return os.str();
}

}  // namespace tapeline::geometry

namespace tapeline::geometry {
std::string MeshReport::to_json() const {
  nlohmann::ordered_json j;
  j["path"] = path;
  j["format"] = format;
  j["vertices"] = vertices;
  j["faces"] = faces;
  j["file_vertices"] = file_vertices;
  j["file_faces"] = file_faces;
  j["polygons_triangulated"] = polygons_triangulated;
  j["components"] = components;
  j["boundary_loops"] = boundary_loops;
  j["non_manifold_edges"] = non_manifold_edges;
  j["non_manifold_vertices"] = non_manifold_vertices;
  j["faces_on_duplicated_vertices"] = faces_on_duplicated_vertices;
  j["degenerate_faces"] = degenerate_faces;
  j["duplicate_faces"] = duplicate_faces;
  j["duplicate_vertices"] = duplicate_vertices;
  j["nonfinite_vertices"] = nonfinite_vertices;
  j["inconsistent_edges"] = inconsistent_edges;
  j["missing_vertex_faces"] = missing_vertex_faces;
  j["unreferenced_vertices"] = unreferenced_vertices;
  j["area_mm2"] = area_mm2;
  j["bounds_mm"] = {{bounds.min.x, bounds.min.y, bounds.min.z}, {bounds.max.x, bounds.max.y, bounds.max.z}};
  j["warnings"] = warnings;
  j["repairs"] = repairs;
  return j.dump(2);
}
}  // namespace tapeline::geometry
