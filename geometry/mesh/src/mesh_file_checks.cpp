// Mesh file checks (see mesh_file_checks.hpp).
#include "mesh_file_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace tapeline::geometry::mesh_steps {

// ---------------------------------------------------------------------------------------------------------
// Header checks: a declared element count must fit in the bytes the file has.
// PLY: the header is parsed into a schema and the whole body is walked (ASCII tokens or binary bytes)
// before OpenMesh's reader sees it: that reader loops forever or reads past the end on a body that does
// not match its header. Also enforces: known keywords, one format line, named typed properties,
// vertex x/y/z, face lists of at most kMaxPlyCorners.
constexpr uint64_t kMaxPlyCorners = 4096;

namespace {

enum class PlyFormat { ascii, le, be };
struct PlyProperty {
  bool list = false;
  int count_size = 0;
  int size = 0;
  bool is_float = false;
  std::string name;
};
struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
};
struct PlySchema {
  PlyFormat format = PlyFormat::ascii;
  std::vector<PlyElement> elements;
  uint64_t vertex_count = 0;
};

// The header after the magic line, into its schema: known keywords, one format line, named typed
// properties, then vertex x/y/z and one integer list per face.
tl::expected<PlySchema, std::string> parse_ply_header(const std::string& path, std::ifstream& in) {
  std::string line;
  PlySchema s;
  auto& elements = s.elements;
  auto& format = s.format;
  bool have_format = false;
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
      format = f == "ascii" ? PlyFormat::ascii : f == "binary_little_endian" ? PlyFormat::le : PlyFormat::be;
      have_format = true;
    } else if (word == "element") {
      PlyElement e;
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
      PlyProperty prop;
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
  for (const auto& e : elements)
    if (e.name == "vertex") s.vertex_count = e.count;
  return s;
}

// An ASCII body: every number parses, list lengths are sane, face indices are vertices.
tl::expected<void, std::string> walk_ply_ascii(const std::string& path, std::ifstream& in, const PlySchema& schema) {
  const auto& elements = schema.elements;
  const uint64_t vertex_count = schema.vertex_count;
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
          if (!next_number(!p.is_float, v)) return tl::unexpected(path + ": PLY body ends or has a bad number" + where);
          continue;
        }
        if (!next_number(true, v) || v < 0 || v > double(kMaxPlyCorners))
          return tl::unexpected(path + ": PLY list length is missing or out of range" + where);
        const uint64_t n = uint64_t(v);
        for (uint64_t k = 0; k < n; ++k) {
          if (!next_number(!p.is_float, v)) return tl::unexpected(path + ": PLY body ends or has a bad number" + where);
          if (e.name == "face" && (v < 0 || v >= double(vertex_count)))
            return tl::unexpected(path + ": PLY corner index " + std::to_string(int64_t(v)) + " is not a vertex" +
                                  where);
        }
      }
  return {};
}

tl::expected<void, std::string> walk_ply_binary(const std::string& path, std::ifstream& in, const PlySchema& schema,
                                                uint64_t file_size, uint64_t header_end) {
  const auto& elements = schema.elements;
  const uint64_t vertex_count = schema.vertex_count;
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
    for (int k = 0; k < size; ++k) out |= uint64_t(b[schema.format == PlyFormat::le ? k : size - 1 - k]) << (8 * k);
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

}  // namespace

tl::expected<void, std::string> check_ply_header(const std::string& path, uint64_t file_size) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r"))
    return tl::unexpected(path + ": not a PLY file (no 'ply' magic)");
  const auto schema = parse_ply_header(path, in);
  if (!schema) return tl::unexpected(schema.error());
  // Walk the body.
  const uint64_t header_end = uint64_t(in.tellg());
  if (schema->format == PlyFormat::ascii) return walk_ply_ascii(path, in, *schema);
  return walk_ply_binary(path, in, *schema, file_size, header_end);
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

}  // namespace tapeline::geometry::mesh_steps
