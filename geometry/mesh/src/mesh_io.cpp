// Mesh import/export. See mesh_io.hpp for what is supported.
//
// Reading goes through OpenMesh's readers (OFF: our own, off_reader.cpp) into a polygon soup (SoupImporter),
// so that the file's own faces can be checked before any halfedge structure exists: OpenMesh silently refuses
// non-manifold faces, which would mangle a scan without a word. Headers are checked against the file size
// first so a lying header cannot make a reader loop or allocate without bound.
#include "tapeline/geometry/mesh/mesh_io.hpp"

#include "mesh_file_checks.hpp"
#include "mesh_repair.hpp"
#include "off_reader.hpp"
#include "text_mesh_writer.hpp"
#include "text_vertices.hpp"

#include <OpenMesh/Core/IO/importer/BaseImporter.hh>

#include <unistd.h>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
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
using mesh_steps::analyze_soup;
using mesh_steps::analyze_soup_edges;
using mesh_steps::check_obj;
using mesh_steps::check_ply_header;
using mesh_steps::check_stl;
using mesh_steps::check_text_numbers;
using mesh_steps::finish_report;
using mesh_steps::ply_is_ascii;
using mesh_steps::repair_soup;
using mesh_steps::stl_is_ascii;

namespace {

std::string lower_ext(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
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

double mm_per_unit(MeshUnit u) {
  switch (u) {
    case MeshUnit::mm: return 1.0;
    case MeshUnit::cm: return 10.0;
    case MeshUnit::m: return 1000.0;
    case MeshUnit::in: return 25.4;
  }
  return 1.0;
}

const char* to_string(MeshUnit u) {
  switch (u) {
    case MeshUnit::mm: return "mm";
    case MeshUnit::cm: return "cm";
    case MeshUnit::m: return "m";
    case MeshUnit::in: return "in";
  }
  return "?";
}

tl::expected<MeshUnit, std::string> parse_mesh_unit(const std::string& s) {
  for (const MeshUnit u : {MeshUnit::mm, MeshUnit::cm, MeshUnit::m, MeshUnit::in})
    if (s == to_string(u)) return u;
  return tl::unexpected("unknown unit '" + s + "' (use mm, cm, m or in)");
}

std::string implausible_size_warning(double diagonal_mm, MeshUnit unit) {
  if (!(diagonal_mm < kPlausiblePartMinMm || diagonal_mm > kPlausiblePartMaxMm)) return {};
  // The unit that makes the file's numbers the most typical part size (half a metre, on a log scale).
  const double raw = diagonal_mm / mm_per_unit(unit);
  const MeshUnit* best = nullptr;
  static constexpr MeshUnit kUnits[] = {MeshUnit::mm, MeshUnit::cm, MeshUnit::m, MeshUnit::in};
  double best_score = 0.0;
  for (const MeshUnit& u : kUnits) {
    const double size = raw * mm_per_unit(u);
    if (size < kPlausiblePartMinMm || size > kPlausiblePartMaxMm) continue;
    const double score = std::abs(std::log(size / 500.0));
    if (!best || score < best_score) {
      best = &u;
      best_score = score;
    }
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "the mesh is %.4g %s across", raw, to_string(unit));
  std::string w = buf;
  if (unit != MeshUnit::mm) {
    std::snprintf(buf, sizeof buf, " (%.4g mm)", diagonal_mm);
    w += buf;
  }
  w += " (bounding-box diagonal), implausible for an instrument-panel part";
  if (best && *best != unit)
    w += std::string(": if the file is in ") + to_string(*best) + ", read it with --units " + to_string(*best);
  else
    w += " in any of mm, cm, m, in";
  return w;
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
    format = "off";  // read by off_reader.cpp below, not by OpenMesh
  } else if (ext == ".stl" || ext == ".stla" || ext == ".stlb") {
    format = "stl";
    if (auto ok = check_stl(path, size); !ok) return tl::unexpected(ok.error());
  } else if (ext == ".obj") {
    format = "obj";
    if (auto ok = check_obj(path); !ok) return tl::unexpected(ok.error());
  } else {
    return tl::unexpected(path + ": unknown mesh format '" + ext + "' (use .obj, .ply, .stl or .off)");
  }
  // (OFF: off_reader refuses non-finite values itself, with the line, in its one pass.)
  const bool text =
      format == "obj" || (format == "ply" && ply_is_ascii(path)) || (format == "stl" && stl_is_ascii(path, size));
  if (text)
    if (auto ok = check_text_numbers(path); !ok) return tl::unexpected(ok.error());
  // No element can take less than one byte, so the file size bounds every count.
  SoupImporter importer(size_t(size) + 16);
  if (format == "off") {
    if (auto read = mesh_steps::read_off(path, size, importer); !read) return tl::unexpected(read.error());
  } else {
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
    if (!ok)
      return tl::unexpected(path + ": OpenMesh could not parse this " + format + " file (malformed or truncated)");
  }
  if (importer.overflow) return tl::unexpected(path + ": more elements than the file size allows (malformed)");
  if (importer.triangles.empty())
    return tl::unexpected(path + ": no faces (" + std::to_string(importer.points.size()) + " vertices read)");
  // OBJ: the positions in double precision (OpenMesh's reader keeps single; off_reader reads double).
  if (format == "obj")
    if (auto exact = mesh_steps::read_text_vertices(path, format, importer.points.size()))
      importer.points = std::move(*exact);
  TriangleSoup soup{std::move(importer.points), std::move(importer.triangles)};
  const size_t file_vertices = soup.points.size();
  if (const double s = mm_per_unit(options.unit); s != 1.0)
    for (auto& p : soup.points) p *= s;
  auto built = build_mesh_into(std::move(soup), mesh, options, path);
  if (!built) {
    mesh.clear();
    return built;
  }
  built->format = format;
  built->unit = options.unit;
  built->file_vertices = file_vertices;
  built->implausible_size = implausible_size_warning(glm::length(built->bounds.max - built->bounds.min), options.unit);
  if (!built->implausible_size.empty()) built->warnings.insert(built->warnings.begin(), built->implausible_size);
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
  if (!any_deleted)
    for (auto v : mesh_in.vertices())
      if (mesh_in.status(v).deleted()) {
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
  if (ext == ".off" || ext == ".obj") {
    ok = mesh_steps::write_text_mesh(*mesh, tmp.string(), ext == ".obj");  // double precision (OpenMesh: single)
  } else {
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

std::string MeshReport::to_text() const {
  std::ostringstream os;
  os << path << " (" << format << (unit == MeshUnit::mm ? "" : std::string(", in ") + to_string(unit) + ", read as mm")
     << ")\n"
     << "  vertices " << vertices << ", faces " << faces << " (file: " << file_vertices << " vertices, " << file_faces
     << " faces)\n"
     << "  components " << components << ", boundary loops " << boundary_loops << "\n"
     << "  area " << area_mm2 << " mm^2, bounds [" << bounds.min.x << ", " << bounds.min.y << ", " << bounds.min.z
     << "] .. [" << bounds.max.x << ", " << bounds.max.y << ", " << bounds.max.z << "] mm\n"
     << "  non-manifold edges " << non_manifold_edges << ", non-manifold vertices " << non_manifold_vertices << "\n"
     << "  degenerate faces " << degenerate_faces << ", duplicate faces " << duplicate_faces << ", duplicate vertices "
     << duplicate_vertices << ", NaN/Inf vertices " << nonfinite_vertices << "\n"
     << "  inconsistently oriented edges " << inconsistent_edges << ", unreferenced vertices " << unreferenced_vertices
     << ", folded edges " << folded_edges << "\n";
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
  j["file_unit"] = to_string(unit);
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
  j["folded_edges"] = folded_edges;
  j["area_mm2"] = area_mm2;
  j["bounds_mm"] = {{bounds.min.x, bounds.min.y, bounds.min.z}, {bounds.max.x, bounds.max.y, bounds.max.z}};
  j["warnings"] = warnings;
  j["repairs"] = repairs;
  return j.dump(2);
}
}  // namespace tapeline::geometry
