// Applying a planned cut to the mesh, the steps after planning: insert the seam's points (OpenMesh edge and
// face splits, each followed by local Delaunay flips), recover every seam edge by flips inside its original
// triangle (Sloan), make the re-triangulated faces constrained Delaunay (Lawson flips), refine them
// (Ruppert-style Steiner points, refine_embedding.cpp), and at the end put the touched faces into the index
// with fresh normals. The faces of one original triangle are its "pieces"; flips and Steiner points stay
// inside an original triangle, on its plane, so the surface does not change.
// Supports: any valid plan (plan_loop.hpp). Does not support: being undone (the caller refuses bad loops in
// planning, before anything changes).
#pragma once

#include "scissor_common.hpp"

#include <tl/expected.hpp>

#include <deque>
#include <functional>
#include <map>
#include <unordered_map>
#include <unordered_set>

namespace tapeline::geometry::scissor_steps {

class Embedding {
 public:
  // Uses the mesh's scratch face property (0 everywhere between algorithms) for each piece's original face
  // (1 + its index); reset() puts it back to 0.
  Embedding(PanelMesh& mesh, const ImagingPlane& plane, const ScissorOptions& opt);

  // The seam's vertices in loop order, new ones inserted where the plan has edge or face points.
  std::vector<VH> insert_points(const std::vector<Location>& plan);
  // Every seam edge exists afterwards (flips); on failure (an invalid plan) the scratch property is reset.
  tl::expected<void, ScissorError> recover_seam(const std::vector<VH>& seam);
  // All touched faces flipped to constrained Delaunay.
  void make_delaunay();
  // Steiner points until no piece has an angle under refine_min_angle_deg (within the budget); seam-edge
  // midpoints join `seam` in loop order. Returns how many points went in.
  size_t refine(std::vector<VH>& seam);
  // Smallest angle over the touched faces, degrees.
  [[nodiscard]] double smallest_angle_deg() const;
  [[nodiscard]] size_t faces_under_deg(double bound_deg) const;
  // Appends a tight spot (centroid on the plane, the face's own smallest angle, loop segment -1) for each original
  // face that was already under `bound_deg` and has a piece under it now: the mesh's own sliver, not the cut's.
  // Returns how many pieces under the bound lie in such faces.
  size_t thin_originals(double bound_deg, std::vector<ScissorResult::TightSpot>& spots) const;
  // The pieces into the index, their normals and the seam vertices' normals (seam and copies) recomputed,
  // the scratch property reset.
  void finish(VisibilityIndex& index, const std::vector<VH>& seam, const std::vector<VH>& copies);
  void reset();

  [[nodiscard]] const std::unordered_set<int>& constrained() const { return m_constrained; }

 private:
  // Walks from `start` towards q through faces of the same origin. Returns the face holding q, or the
  // first edge in the way that leaves the origin or is a seam edge (when `stop_at` says so).
  struct Located {
    FH face;
    EH blocked;
  };
  Located locate(FH start, glm::dvec2 q, const std::function<bool(EH)>& stop_at) const;
  void touch(FH f);
  void register_new_faces(VH v);
  [[nodiscard]] glm::dvec2 uv(VH v) const { return m_plane.to_plane(pos(m_mesh, v)); }
  [[nodiscard]] bool flippable(EH e) const;
  void push_edges(FH f);
  [[nodiscard]] double angle_at(VH apex, VH x, VH y) const;
  // Edge pq, with r and s the corners opposite it, needs no flip.
  [[nodiscard]] bool locally_delaunay(VH r, VH s, VH p, VH q) const;
  void lawson();
  void settle(VH v);
  // Splits edge e at v (conformal: the faces on both sides too); the halves keep e's flags, the new inner edges none.
  void split_edge(EH e, VH v);
  // Splits `piece` at v (on one of its edges when within 1e-9 of it, in barycentric terms).
  void split_piece(FH piece, glm::dvec2 at, VH v);
  VH insert_edge_point(const Location& l, std::map<std::pair<int, int>, std::map<double, VH>>& edge_points);
  VH insert_face_point(const Location& l);
  // One round of flips towards seam edge a-b; false when no edge could be flipped.
  bool flip_towards(VH a, VH b);
  // Refinement steps (refine_embedding.cpp).
  [[nodiscard]] bool in_original(int o, glm::dvec2 q) const;
  [[nodiscard]] glm::dvec3 off_centre(FH f, glm::dvec3 circumcentre) const;
  [[nodiscard]] bool angle_between_segments(FH f) const;
  [[nodiscard]] glm::dvec3 split_point(EH e) const;
  void after_insert(VH v, std::deque<FH>& bad, size_t& steiner);
  void split_seam_edge(EH e, std::vector<VH>& seam, std::deque<FH>& bad, size_t& steiner);
  void refine_face(FH f, std::vector<VH>& seam, std::deque<FH>& bad, size_t& steiner);

  PanelMesh& m_mesh;
  const ImagingPlane& m_plane;
  const ScissorOptions& m_opt;
  const OpenMesh::FPropHandleT<int> m_origin;
  // Every face that is a piece of a touched original face. An original face's own handle always stays one
  // of its pieces (OpenMesh's splits and flips keep face handles), so FH(o) is where walks start.
  std::unordered_set<int> m_pieces;
  std::unordered_map<int, std::array<glm::dvec2, 3>> m_original_uv;  // original face -> its corners on the plane
  std::unordered_map<int, double> m_original_angle;                  // original face -> its smallest angle, degrees
  std::unordered_set<int> m_constrained;                             // seam edges (never flipped)
  std::deque<EH> m_queue;                                            // edges to check for Lawson flips
  std::unordered_set<int> m_queued;
  std::vector<FH> m_flipped;  // faces the last lawson() changed by flips
  int m_first_steiner = 0;    // vertices before refinement: those below are input vertices (refine_embedding.cpp)
};

}  // namespace tapeline::geometry::scissor_steps
