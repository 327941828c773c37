// What the scan path knows of the mesh after its first two steps: per face its centroid, longest edge,
// neighbours, normal averaged over the normal radius, and whether it is curved (bends tighter than
// max_radius_mm, above the noise); the median edge and the averaging radius.
#pragma once

#include "face_tables.hpp"

#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace tapeline::geometry::feature_steps {

struct ScanTables {
  std::vector<glm::dvec3> centroid;                // fc, mm
  std::vector<double> longest_edge;                // fl, mm
  std::vector<std::array<int32_t, 3>> neighbours;  // ff: face across each edge (-1: none), halfedge order
  std::vector<glm::dvec3> averaged_normal;         // sn: unit
  std::vector<char> curved;                        // a curved (feature) face
  double median_edge = 1.0;                        // mm (a sample of each face's first edge)
  double rho = 0.0;                                // the normal averaging radius, mm
};

// Face centroids and longest edges, the median edge (a sample of each face's first edge) and the averaging radius.
void scan_face_geometry(const PanelMesh& mesh, const FaceTables& faces, const FeatureOptions& o, ScanTables& s);

}  // namespace tapeline::geometry::feature_steps
