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
#include <map>
#include <unordered_set>

namespace tapeline::geometry::scissor_steps {

class Embedding {
 public:
  // Uses the mesh's scratch face property (0 everywhere between algorithms) for each piece's original face
  // (1 + its place among the touched faces); reset() puts it back to 0.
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
  // Over the touched faces: the smallest angle (degrees) and how many faces have an angle under bound_deg.
  struct AngleStats {
    double smallest_deg = 180.0;
    size_t under_bound = 0;
  };
  [[nodiscard]] AngleStats angle_stats(double bound_deg) const;
  // Appends a tight spot (centroid on the plane, the face's own smallest angle, loop segment -1) for each original
  // face that was already under `bound_deg` and has a piece under it now: the mesh's own sliver, not the cut's.
  // Returns how many pieces under the bound lie in such faces.
  size_t thin_originals(double bound_deg, std::vector<ScissorResult::TightSpot>& spots) const;
  // The pieces into the index, their normals and the seam vertices' normals (seam and copies) recomputed,
  // the scratch property reset.
  void finish(VisibilityIndex& index, const std::vector<VH>& seam, const std::vector<VH>& copies);
  void reset();

  [[nodiscard]] const std::unordered_set<int>& constrained() const { return m_constrained; }

  // Every piece once: the touched original faces, then every face made since the embedding began (splits make
  // faces only inside touched faces; flips make none).
  template <class Fn>
  void for_each_piece(Fn&& fn) const {
    for (const Original& o : m_touched) fn(o.face);
    for (int i = m_first_new_face; i < int(m_mesh.n_faces()); ++i) fn(FH(i));
  }

 private:
  // Walks from `start` towards q through faces of the same origin. Returns the face holding q, or the
  // first edge in the way that leaves the origin or, with `stop_at_segments`, is a segment (is_segment).
  struct Located {
    FH face;
    EH blocked;
  };
  Located locate(FH start, glm::dvec2 q, bool stop_at_segments) const;
  // A seam edge or a piece of an original edge: refinement splits it, never flips it.
  [[nodiscard]] bool is_segment(EH e) const { return is_seam(e) || !flippable(e); }
  void touch(FH f);
  [[nodiscard]] glm::dvec2 uv(VH v) const { return m_plane.to_plane(pos(m_mesh, v)); }
  // A seam edge (recover_seam flags it kEdgeSeam; a split seam edge's halves keep the flag).
  [[nodiscard]] bool is_seam(EH e) const { return (m_mesh.feature(e) & kEdgeSeam) != 0; }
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
  // A touched original face; its pieces carry 1 + its index in m_touched in the scratch property (m_origin).
  struct Original {
    FH face;
    std::array<glm::dvec2, 3> uv;  // its corners on the plane, mm
    double angle_deg = 0.0;        // its smallest angle
    double angle_tan = 0.0;        // and that angle's tangent
  };
  [[nodiscard]] const Original& original(int o) const { return m_touched.at(size_t(o - 1)); }
  // The pieces of touched original faces: the originals themselves (OpenMesh's splits and flips keep face
  // handles, so an original face's own handle always stays one of its pieces) and every face from
  // m_first_new_face on (see for_each_piece).
  std::vector<Original> m_touched;
  int m_first_new_face = 0;
  std::unordered_set<int> m_constrained;  // seam edges, for separate_region (the steps here ask is_seam)
  std::deque<EH> m_queue;                 // edges to check for Lawson flips (an edge may be queued twice)
  std::vector<FH> m_flipped;              // faces the last lawson() changed by flips
  int m_first_steiner = 0;    // vertices before refinement: those below are input vertices (refine_embedding.cpp)
  double m_refine_tan = 0.0;  // tan(refine_min_angle_deg): a piece with a smaller min_angle_tan is refined
};

}  // namespace tapeline::geometry::scissor_steps
