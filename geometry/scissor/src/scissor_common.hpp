// What the scissor's steps share: handle aliases, plane orientation, the planned seam location, face and
// angle helpers. Internal to geometry/scissor.
#pragma once

#include "tapeline/geometry/scissor/scissor.hpp"

#include <glm/glm.hpp>

#include <array>
#include <cstddef>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

namespace tapeline::geometry::scissor_steps {

using FH = PanelMesh::FaceHandle;
using VH = PanelMesh::VertexHandle;
using EH = PanelMesh::EdgeHandle;
using HH = PanelMesh::HalfedgeHandle;

// Orientation tests on the plane count values below this fraction of the squared local length as zero.
constexpr double kCollinearRelative = 1e-12;
// Barycentric slack when deciding that a point is inside a triangle.
constexpr double kInsideSlack = 1e-12;
// A seam point within this fraction of the local edge length of a vertex or an edge is on it: rounding, not a
// snap (1e-9 of a 10 mm edge is 1e-8 mm; the refinement could not grade towards a shorter piece in double
// precision anyway).
constexpr double kRoundingSnapRelative = 1e-9;
// Snapping never moves the loop by more than this fraction of its own local point spacing, so a densely
// drawn loop keeps its shape on coarse triangles (refinement takes care of the angles there).
constexpr double kLoopSpacingSnapFraction = 0.25;
// Upper bound on walk steps per loop segment, relative to the mesh size (guards against a cycling walk).
constexpr size_t kWalkStepsPerFace = 4;
constexpr double kPi = std::numbers::pi;

inline double orient(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

inline glm::dvec3 pos(const PanelMesh& m, VH v) { return to_glm(m.point(v)); }

inline std::array<VH, 3> face_vertices(const PanelMesh& m, FH f) {
  std::array<VH, 3> out;
  int k = 0;
  for (auto v : m.fv_range(f)) out[size_t(k++)] = v;
  return out;
}

// "(u, v)" with six significant digits, for messages.
std::string fmt_uv(glm::dvec2 p);

struct Location {
  enum Kind { kVertex, kEdge, kFace } kind = kFace;
  VH v;       // kVertex
  HH h;       // kEdge: the original halfedge, lambda measured from its from-vertex
  VH ea, eb;  // kEdge: that halfedge's from and to vertices (the original edge's ends)
  double lambda = 0.0;
  FH f;                // kFace: the original face
  glm::dvec2 uv{0.0};  // on the plane
  glm::dvec3 p{0.0};   // on the surface
  int loop_point = 0;  // loop segment this location belongs to (for messages)
};

bool same_location(const PanelMesh& m, const Location& a, const Location& b);

// Segments ab and cd cross or touch.
bool segments_cross(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 d);

// Every pair (i, j) of segments i -> i+1 and j -> j+1 of the closed polygon `pts` that cross or touch — neighbours
// only where they fold back onto each other — is passed to `visit`, which returns false to stop. Segments are swept
// by their smallest x; each is compared with those overlapping it in x.
void for_each_crossing(const std::vector<glm::dvec2>& pts, const std::function<bool(size_t, size_t)>& visit);

// Distance of q from segment ab (from a where the segment has no length).
double distance_to_segment(glm::dvec2 q, glm::dvec2 a, glm::dvec2 b);

// The halfedge of face f that does not touch vertex v (O(1); find_halfedge is O(valence)).
HH opposite_halfedge_in(const PanelMesh& m, FH f, VH v);

// Smallest corner angle of face f, degrees.
double min_angle_deg(const PanelMesh& m, FH f);
// The tangent of f's smallest angle (0 for a face without area): monotone in the angle, without atan2, for
// comparisons against a bound's tangent in the refinement's inner loop.
double min_angle_tan(const PanelMesh& m, FH f);

}  // namespace tapeline::geometry::scissor_steps
