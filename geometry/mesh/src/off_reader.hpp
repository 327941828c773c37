// ASCII OFF, read by hand into an OpenMesh importer (the loader's SoupImporter), so OFF faces meet the same soup
// checks as every other format's. OpenMesh's own OFF reader was the wrong tool for files from elsewhere:
//  - it knows no comments: 9 of CGAL's 138 OFF meshes (sphere966, mpi_triang, mesh_with_colors, ...) failed to
//    load, and two (prim, cube_poly) loaded with no faces;
//  - on a plain OFF it reads faces as one token stream, so values after a face's corners become the next face
//    (a colour, or a typo): every later face shifts, and a number it cannot hold grows one face without bound
//    (the fuzzer found 1.2 GB from a 190-byte file);
//  - it reads positions in single precision (a panel in metres loses ~3e-5 mm per point at 500 mm).
// Supports: the Geomview/Princeton OFF header variants OFF, COFF, NOFF, CNOFF, STOFF and their combinations
// ([ST][C][N]OFF), counts on the magic line or the next one, '#' comments anywhere, blank lines, one element per
// line: a vertex "x y z ..." (what follows x y z, normals/colours/texture coordinates, is skipped), a face
// "n i1 .. in [colour]" with 3 <= n <= kMaxOffCorners and a colour of at most kMaxOffColourValues numbers.
// Positions in double precision, finite and within single precision's range (what the renderer can hold).
// Does not support: binary OFF (refused with a message: OpenMesh's reader assumes the wrong byte order for it),
// 4OFF and nOFF (vertices of other dimensions), elements spread over several lines.
#pragma once

#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <tl/expected.hpp>

#include <cstdint>
#include <string>

namespace tapeline::geometry::mesh_steps {

inline constexpr uint64_t kMaxOffCorners = 4096;       // corners of one polygon
inline constexpr std::size_t kMaxOffColourValues = 4;  // r g b [a], or one colour-map index

// Reads the OFF file at `path` (`file_size` bytes) into `importer`: its vertices in file order (add_vertex with
// double positions), then its faces (add_face with the file's corner indices). The declared counts must fit in
// the file's bytes. On a malformed file: an error naming the file, the line and the reason; the importer may then
// hold part of the file (the caller discards it).
tl::expected<void, std::string> read_off(const std::string& path, uint64_t file_size,
                                         OpenMesh::IO::BaseImporter& importer);

}  // namespace tapeline::geometry::mesh_steps
