// Mesh import/export: OBJ, PLY (ASCII/binary), STL (ASCII/binary) through OpenMesh's readers, ASCII OFF
// through our own (comments, colours; binary OFF is refused), all formats through OpenMesh's writers, with a
// validation report and opt-in safe repairs. OFF and OBJ positions are read in double precision
// (OpenMesh's readers, and so PLY and STL here, keep single precision: ~6e-8 of a coordinate).
//
// Supports: triangle and polygon faces (polygons are fan-triangulated and reported), non-manifold input
// (faces that cannot join the halfedge structure are kept on duplicated vertices and reported), exact
// and near duplicate vertices, degenerate/duplicate faces, NaN/Inf coordinates (a load error unless
// repair is asked for), inconsistent orientation. Headers that declare more elements than the file can
// hold are rejected before any allocation.
// Does not support: colours, texture coordinates, OpenMesh's .om format, files over `max_file_bytes`.
#pragma once

#include "tapeline/geometry/core/atomic_file.hpp"
#include "tapeline/geometry/mesh/mesh.hpp"

#include <tl/expected.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace tapeline::geometry {

// The length unit of a mesh file. Everything inside Tapeline is in mm: points are scaled as they are read.
enum class MeshUnit { mm, cm, m, in };
[[nodiscard]] double mm_per_unit(MeshUnit u);  // 1, 10, 1000, 25.4
[[nodiscard]] const char* to_string(MeshUnit u);
// "mm" | "cm" | "m" | "in"; the error names the accepted spellings.
tl::expected<MeshUnit, std::string> parse_mesh_unit(const std::string& s);

// The sizes an instrument-panel part can have (bounding-box diagonal): outside them the declared unit is
// probably wrong (fandisk as shipped is 1.45 units across; a panel exported in metres is about 1.5).
inline constexpr double kPlausiblePartMinMm = 20.0;    // mm
inline constexpr double kPlausiblePartMaxMm = 5000.0;  // mm

// One line naming the size and the likely unit when a mesh `diagonal_mm` across (read in `unit`) is implausible
// for an instrument-panel part; empty when it is plausible.
[[nodiscard]] std::string implausible_size_warning(double diagonal_mm, MeshUnit unit);

// Two faces across an edge bent by more than this lie nearly back to back: a fold, degrees. None of the 26 CAD meshes
// of CGAL's data set that the feature tests run has an edge bent that far; its remeshed ALSTOM_TEST4 has 12, all
// at sliver faces flipped over onto their neighbours.
constexpr double kFoldDeg = 150.0;

struct MeshReport {
  std::string path;
  MeshUnit unit = MeshUnit::mm;      // the file's unit (the mesh and every figure here are in mm)
  std::string format;                // "obj", "ply", "stl", "off"
  size_t file_vertices = 0;          // as read from the file
  size_t file_faces = 0;             // polygons as read from the file
  size_t polygons_triangulated = 0;  // faces with more than 3 corners, fan-triangulated
  size_t vertices = 0;               // in the loaded mesh
  size_t faces = 0;                  // triangles in the loaded mesh
  size_t components = 0;             // edge-connected face components
  size_t boundary_loops = 0;
  size_t non_manifold_edges = 0;            // edges used by more than two faces (input)
  size_t non_manifold_vertices = 0;         // vertices whose faces form more than one fan (input)
  size_t faces_on_duplicated_vertices = 0;  // faces that had to be attached on copies of their vertices
  size_t degenerate_faces = 0;              // repeated corner or zero area (input)
  size_t duplicate_faces = 0;               // same three vertices as an earlier face (input)
  size_t duplicate_vertices = 0;            // bit-identical position to an earlier vertex (input)
  size_t nonfinite_vertices = 0;            // NaN or Inf coordinates (input)
  size_t inconsistent_edges = 0;            // manifold edges whose two faces disagree on orientation (input)
  size_t missing_vertex_faces = 0;          // faces naming a vertex index the file does not have (dropped)
  size_t unreferenced_vertices = 0;         // vertices no face uses (input)
  size_t folded_edges = 0;  // interior edges of the loaded mesh whose two faces are bent back onto each other by more
                            //   than kFoldDeg (a face flipped over onto its neighbour)
  double area_mm2 = 0.0;    // of the loaded mesh
  BoundingBox bounds;
  std::string implausible_size;       // implausible_size_warning for this mesh in its unit (empty: plausible)
  std::vector<std::string> warnings;  // one line each, a person can act on it (implausible_size first, if any)
  std::vector<std::string> repairs;   // what --repair changed, one line each

  [[nodiscard]] std::string to_text() const;
  [[nodiscard]] std::string to_json() const;
};

struct LoadOptions {
  MeshUnit unit = MeshUnit::mm;             // the file's length unit; points are scaled to mm as they are read
  bool repair = false;                      // weld, drop degenerate/duplicate/non-finite faces, orient consistently
  double weld_tolerance_mm = 1e-6;          // mm; vertices closer than this are welded by repair
  size_t max_file_bytes = size_t(4) << 30;  // bytes; larger files are refused (no unbounded allocation)
};

struct LoadedMesh {
  PanelMesh mesh;
  MeshReport report;
};

// Loads `path` (format from the extension) into `out`, which must be empty, in mm (options.unit scales it); a
// size implausible for a panel part in that unit adds implausible_size_warning to the report's warnings. Errors name
// the file and the reason in one line; on error `out` is left empty. OpenMesh meshes cannot be moved (only copied), so
// this is the form to use for large meshes.
tl::expected<MeshReport, std::string> load_mesh_into(const std::string& path, PanelMesh& out,
                                                     const LoadOptions& options = {});
// Convenience: the same, returning mesh and report by value (one copy of the mesh).
tl::expected<LoadedMesh, std::string> load_mesh(const std::string& path, const LoadOptions& options = {});

struct SaveOptions {
  bool binary = true;  // PLY and STL: binary (default) or ASCII; ignored for OBJ and OFF
};

// Saves atomically (a temporary file beside `path`, then rename): a failed save leaves `path` untouched. OFF and
// OBJ keep every position to the bit (17 significant digits: load_mesh reads them back exactly); PLY and STL store
// single precision (binary by default), as those formats usually do.
tl::expected<void, std::string> save_mesh(const PanelMesh& mesh, const std::string& path,
                                          const SaveOptions& options = {});

// Polygon soup → mesh, with the same analysis load_mesh does; exposed for generators and tests.
struct TriangleSoup {
  std::vector<glm::dvec3> points;  // mm
  std::vector<std::array<uint32_t, 3>> triangles;
};
tl::expected<MeshReport, std::string> build_mesh_into(TriangleSoup soup, PanelMesh& out,
                                                      const LoadOptions& options = {},
                                                      const std::string& name = "<memory>");
tl::expected<LoadedMesh, std::string> build_mesh(TriangleSoup soup, const LoadOptions& options = {},
                                                 const std::string& name = "<memory>");

}  // namespace tapeline::geometry
