// The tables both extraction paths start from: per face its unit normal, area and vertices (gathered once,
// over the face list: circulators cost more than the rest together); per edge the dihedral's cosine, and
// the counts that decide between the exact and the scan path.
// Supports: deleted faces, faces that are not triangles and zero-area faces (all "not alive"), boundary and
// non-manifold edges (no dihedral: cosine 1). Does not support: non-finite vertices (checked before).
#pragma once

#include "tapeline/geometry/features/feature_curves.hpp"

#include <glm/glm.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tapeline::geometry::feature_steps {

struct FaceTables {
  std::vector<glm::dvec3> normal;                 // fn: unit normals (0 where not alive)
  std::vector<double> area;                       // fa: areas, mm²
  std::vector<std::array<uint32_t, 3>> vertices;  // fv: the triangle's vertex indices
  std::vector<char> alive;                        // a live triangle of non-zero area
};

FaceTables face_tables(const PanelMesh& mesh, int threads);

// An interior edge: live faces on both sides (those faces, or invalid handles).
std::array<PanelMesh::FaceHandle, 2> interior_faces(const PanelMesh& mesh, const std::vector<char>& alive,
                                                    PanelMesh::EdgeHandle e);

struct EdgeDihedrals {
  std::vector<double> cos;      // per edge: cosine of the dihedral angle (1: flat or not interior)
  std::size_t interior = 0;     // interior edges
  std::size_t below_exact = 0;  // interior edges under exact_median_dihedral_deg
  std::size_t flat = 0;         // interior edges flat to rounding (under kFlatToRoundingDeg): a CAD export's
                                //   planes and quads triangulated; a noisy scan has next to none
  double median_deg = 0.0;      // median dihedral of an even sample of kMedianSample interior edges, degrees
};

// A dihedral under this is flat to rounding (a plane of a CAD export, triangulated), degrees.
constexpr double kFlatToRoundingDeg = 0.01;

EdgeDihedrals edge_dihedrals(const PanelMesh& mesh, const FaceTables& faces, const FeatureOptions& o);

// The median edge length (a sample of the first 200,000 live faces' first edges; 1 for a mesh without faces), mm.
double median_edge_length(const PanelMesh& mesh, const FaceTables& faces);

}  // namespace tapeline::geometry::feature_steps
