// What the feature-curve steps share: constants, the OpenMesh-to-GLM point, polyline length.
#pragma once

#include "tapeline/geometry/mesh/mesh.hpp"

#include <glm/glm.hpp>

#include <cstddef>
#include <limits>
#include <numbers>
#include <vector>

namespace tapeline::geometry::feature_steps {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// A ramp turning less than this is no feature (flat noise the smoothing let through).
constexpr double kMinTurnRad = 5.0 * kPi / 180.0;
// Faces (and edges) handed to a thread at a time by the per-face and per-edge passes.
constexpr std::size_t kFaceBlock = 4096;
// Interior edges sampled (evenly) for a median dihedral angle.
constexpr std::size_t kMedianSample = 4096;

inline glm::dvec3 g(const OpenMesh::Vec3d& p) { return {p[0], p[1], p[2]}; }

// Length of a 3-D polyline, mm (closed: with the closing segment).
double polyline_length(const std::vector<glm::dvec3>& p, bool closed);

}  // namespace tapeline::geometry::feature_steps
