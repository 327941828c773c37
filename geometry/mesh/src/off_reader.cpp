// ASCII OFF reader (see off_reader.hpp for what it supports and why it exists).
#include "off_reader.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <regex>
#include <string_view>
#include <vector>

namespace tapeline::geometry::mesh_steps {

namespace {

// The fewest bytes a vertex ("0 0 0\n") and a face ("3 0 1 2\n") can take: a header declaring more than the file
// can hold is refused before anything is read.
constexpr uint64_t kMinVertexBytes = 6;
constexpr uint64_t kMinFaceBytes = 8;

bool parse_uint(std::string_view t, uint64_t& out) {
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
  return ec == std::errc() && end == t.data() + t.size();
}

// A coordinate or colour value: the whole token a finite number single precision can hold.
bool parse_real(std::string_view t, double& out) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);  // from_chars takes no '+'; strtod-style writers emit it
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
  return ec == std::errc() && end == t.data() + t.size() && std::abs(out) <= double(std::numeric_limits<float>::max());
}

// The file's lines as tokens, comments and blank lines skipped; knows its line number for messages.
class OffLines {
 public:
  explicit OffLines(const std::string& path) : m_path(path), m_in(path, std::ios::binary) {}

  bool is_open() const { return bool(m_in); }

  // The next line with any content, split at whitespace; false at the end of the file.
  bool next() {
    while (std::getline(m_in, m_line)) {
      ++m_lineno;
      if (const auto hash = m_line.find('#'); hash != std::string::npos) m_line.resize(hash);
      split();
      if (!m_tokens.empty()) return true;
    }
    return false;
  }
  const std::vector<std::string_view>& tokens() const { return m_tokens; }

  std::string error(const std::string& what) const {
    return m_path + ": line " + std::to_string(m_lineno) + ": " + what;
  }
  // A token quoted in a message, cut to a readable length.
  static std::string quote(std::string_view t) { return "'" + std::string(t.substr(0, 24)) + "'"; }

 private:
  void split() {
    m_tokens.clear();
    const char* s = m_line.data();
    const std::size_t n = m_line.size();
    for (std::size_t i = 0; i < n;) {
      while (i < n && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
      std::size_t j = i;
      while (j < n && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
      if (j > i) m_tokens.emplace_back(s + i, j - i);
      i = j;
    }
  }

  std::string m_path;
  std::ifstream m_in;
  std::string m_line;
  std::size_t m_lineno = 0;
  std::vector<std::string_view> m_tokens;
};

struct OffCounts {
  uint64_t vertices = 0;
  uint64_t faces = 0;
};

// The magic word and the element counts (on the magic line or the next line with content).
tl::expected<OffCounts, std::string> read_header(OffLines& lines, const std::string& path, uint64_t file_size) {
  static const std::regex kSupported("^(ST)?C?N?OFF$");
  static const std::regex kOtherDimension("^(ST)?C?N?(4|n|4n)OFF$");
  if (!lines.next()) return tl::unexpected(path + ": not an OFF file (empty)");
  const std::string magic(lines.tokens()[0]);
  if (std::regex_match(magic, kOtherDimension))
    return tl::unexpected(path + ": OFF variant '" + magic + "' is not supported (vertices must be x y z)");
  if (!std::regex_match(magic, kSupported)) return tl::unexpected(path + ": not an OFF file (no 'OFF' magic)");
  std::vector<std::string_view> counts(lines.tokens().begin() + 1, lines.tokens().end());
  if (!counts.empty() && counts[0] == "BINARY")
    return tl::unexpected(path + ": binary OFF is not supported (write ASCII OFF, or PLY)");
  if (counts.empty()) {
    if (!lines.next()) return tl::unexpected(path + ": OFF counts are missing");
    counts = lines.tokens();
  }
  OffCounts c;
  uint64_t edges = 0;
  if (counts.size() < 2 || counts.size() > 3 || !parse_uint(counts[0], c.vertices) || !parse_uint(counts[1], c.faces) ||
      (counts.size() == 3 && !parse_uint(counts[2], edges)))
    return tl::unexpected(lines.error("OFF counts must be 'vertices faces [edges]'"));
  if (c.faces == 0) return tl::unexpected(path + ": no faces (the OFF header declares 0)");
  // No element takes less than kMin*Bytes: the file size bounds both counts.
  if (c.vertices > uint64_t(std::numeric_limits<int>::max()) || c.vertices > file_size / kMinVertexBytes ||
      c.faces > file_size / kMinFaceBytes || c.vertices * kMinVertexBytes + c.faces * kMinFaceBytes > file_size)
    return tl::unexpected(path + ": OFF header declares " + std::to_string(c.vertices) + " vertices and " +
                          std::to_string(c.faces) + " faces, more than the " + std::to_string(file_size) +
                          "-byte file can hold (truncated?)");
  return c;
}

tl::expected<void, std::string> read_vertex(OffLines& lines, OpenMesh::IO::BaseImporter& importer) {
  const auto& t = lines.tokens();
  OpenMesh::Vec3d p;
  if (t.size() < 3) return tl::unexpected(lines.error("a vertex needs three numbers x y z"));
  for (std::size_t k = 0; k < 3; ++k)
    if (!parse_real(t[k], p[k]))
      return tl::unexpected(
          lines.error("coordinate " + OffLines::quote(t[k]) + " is non-finite or beyond single precision's range"));
  importer.add_vertex(p);
  return {};
}

tl::expected<void, std::string> read_face(OffLines& lines, uint64_t vertex_count,
                                          OpenMesh::IO::BaseImporter::VHandles& corners,
                                          OpenMesh::IO::BaseImporter& importer) {
  const auto& t = lines.tokens();
  uint64_t n = 0;
  if (!parse_uint(t[0], n))
    return tl::unexpected(lines.error("face corner count " + OffLines::quote(t[0]) + " is not a number"));
  if (n < 3 || n > kMaxOffCorners || t.size() < n + 1)
    return tl::unexpected(
        lines.error("a face needs 3.." + std::to_string(kMaxOffCorners) + " corner indices after its count"));
  corners.clear();
  for (uint64_t k = 1; k <= n; ++k) {
    uint64_t index = 0;
    if (!parse_uint(t[k], index) || index >= vertex_count)
      return tl::unexpected(lines.error("corner index " + OffLines::quote(t[k]) + " is not a vertex (0.." +
                                        std::to_string(vertex_count) + ")"));
    corners.emplace_back(int(index));
  }
  const std::size_t extra = t.size() - (n + 1);
  double value = 0;
  bool colour = extra <= kMaxOffColourValues;
  for (std::size_t k = n + 1; colour && k < t.size(); ++k) colour = parse_real(t[k], value);
  if (!colour)
    return tl::unexpected(lines.error(std::to_string(extra) + " values after the face's " + std::to_string(n) +
                                      " corners are not a colour (at most " + std::to_string(kMaxOffColourValues) +
                                      " numbers)"));
  importer.add_face(corners);
  return {};
}

}  // namespace

tl::expected<void, std::string> read_off(const std::string& path, uint64_t file_size,
                                         OpenMesh::IO::BaseImporter& importer) {
  OffLines lines(path);
  if (!lines.is_open()) return tl::unexpected(path + ": cannot open");
  const auto counts = read_header(lines, path, file_size);
  if (!counts) return tl::unexpected(counts.error());
  for (uint64_t i = 0; i < counts->vertices; ++i) {
    if (!lines.next())
      return tl::unexpected(path + ": OFF ends after " + std::to_string(i) + " of " + std::to_string(counts->vertices) +
                            " vertices (truncated?)");
    if (auto ok = read_vertex(lines, importer); !ok) return ok;
  }
  OpenMesh::IO::BaseImporter::VHandles corners;
  for (uint64_t i = 0; i < counts->faces; ++i) {
    if (!lines.next())
      return tl::unexpected(path + ": OFF ends after " + std::to_string(i) + " of " + std::to_string(counts->faces) +
                            " faces (truncated?)");
    if (auto ok = read_face(lines, counts->vertices, corners, importer); !ok) return ok;
  }
  return {};
}

}  // namespace tapeline::geometry::mesh_steps
