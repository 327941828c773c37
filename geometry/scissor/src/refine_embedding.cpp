// Refinement of the re-triangulated pieces (see embed_loop.hpp): a triangle with an angle under the target
// gets its circumcentre inserted when that lies in its original face (a Steiner point on the face's plane:
// the surface does not change); a circumcentre that would encroach a seam edge splits that seam edge at its
// midpoint instead (a point on the loop), one that would encroach a piece of an original edge splits that.
// Supports: any budget (max_steiner_per_seam_vertex × seam + 1000 points at most). Does not support:
// guaranteeing the angle where the original triangle itself is thinner (reported as smallest_new_angle_deg).
#include "embed_loop.hpp"

#include <algorithm>

namespace tapeline::geometry::scissor_steps {

bool Embedding::in_original(int o, glm::dvec2 q) const {
  const auto& t = m_original_uv.at(o);
  const double area = orient(t[0], t[1], t[2]);
  const double w0 = orient(t[1], t[2], q) / area, w1 = orient(t[2], t[0], q) / area, w2 = 1.0 - w0 - w1;
  constexpr double kMargin = 1e-6;  // keep Steiner points off the original edges
  return w0 > kMargin && w1 > kMargin && w2 > kMargin;
}

void Embedding::after_insert(VH v, std::deque<FH>& bad, size_t& steiner) {
  register_new_faces(v);
  for (auto f : m_mesh.vf_range(v)) push_edges(f);
  lawson();
  for (auto f : m_mesh.vf_range(v))
    if (min_angle_deg(m_mesh, f) < m_opt.refine_min_angle_deg) bad.push_back(f);
  ++steiner;
}

void Embedding::split_seam_edge(EH e, std::vector<VH>& seam, std::deque<FH>& bad, size_t& steiner) {
  auto& mesh = m_mesh;
  const HH h = mesh.halfedge_handle(e, 0);
  const VH p = mesh.from_vertex_handle(h), q = mesh.to_vertex_handle(h);
  const glm::dvec3 mid = 0.5 * (pos(mesh, p) + pos(mesh, q));
  const VH v = mesh.add_vertex(to_om(mid));
  mesh.split_copy(e, v);
  m_constrained.insert(mesh.edge_handle(mesh.find_halfedge(v, p)).idx());  // from v: its valence is small
  m_constrained.insert(mesh.edge_handle(mesh.find_halfedge(v, q)).idx());
  // Keep the seam list in loop order.
  for (size_t k = 0; k < seam.size(); ++k) {
    const size_t k1 = (k + 1) % seam.size();
    if ((seam[k] == p && seam[k1] == q) || (seam[k] == q && seam[k1] == p)) {
      seam.insert(seam.begin() + std::ptrdiff_t(k + 1), v);
      break;
    }
  }
  after_insert(v, bad, steiner);
}

void Embedding::refine_face(FH f, std::vector<VH>& seam, std::deque<FH>& bad, size_t& steiner) {
  auto& mesh = m_mesh;
  if (mesh.status(f).deleted() || min_angle_deg(mesh, f) >= m_opt.refine_min_angle_deg) return;
  const int o = mesh.property(m_origin, f);
  if (o == 0) return;
  const auto vs = face_vertices(mesh, f);
  const glm::dvec3 A = pos(mesh, vs[0]), ab = pos(mesh, vs[1]) - A, ac = pos(mesh, vs[2]) - A;
  const glm::dvec3 nrm = glm::cross(ab, ac);
  const double n2 = glm::dot(nrm, nrm);
  if (n2 == 0.0) return;
  const glm::dvec3 cc =
      A + (glm::dot(ac, ac) * glm::cross(nrm, ab) + glm::dot(ab, ab) * glm::cross(ac, nrm)) / (2.0 * n2);
  const glm::dvec2 cuv = m_plane.to_plane(cc);
  // Encroached seam edge among the pieces of this original face? Walk from the bad triangle to its
  // circumcentre inside the original face. A segment in the way, or one whose diametral circle holds the
  // circumcentre, is split at its midpoint instead (Ruppert): a seam edge at a point on the loop, a piece of
  // an original edge at a point on that edge (its neighbour is split with it, so the mesh stays conformal).
  auto segment = [&](EH e) { return m_constrained.count(e.idx()) > 0 || !flippable(e); };
  auto encroaches = [&](EH e) {
    const HH h = mesh.halfedge_handle(e, 0);
    const glm::dvec3 p = pos(mesh, mesh.from_vertex_handle(h)), q = pos(mesh, mesh.to_vertex_handle(h));
    return glm::length(cc - 0.5 * (p + q)) < 0.5 * glm::length(q - p);
  };
  const Located at = locate(f, cuv, segment);
  EH split_me;
  if (!at.face.is_valid()) {
    if (at.blocked.is_valid() && encroaches(at.blocked))
      split_me = at.blocked;
    else
      return;
  } else {
    for (auto e : mesh.fe_range(at.face))
      if (segment(e) && encroaches(e)) {
        split_me = e;
        break;
      }
  }
  if (split_me.is_valid()) {
    if (m_constrained.count(split_me.idx())) {
      split_seam_edge(split_me, seam, bad, steiner);
    } else {
      for (int side = 0; side < 2; ++side) {
        const FH g = mesh.face_handle(mesh.halfedge_handle(split_me, static_cast<unsigned>(side)));
        if (g.is_valid()) touch(g);
      }
      const HH h = mesh.halfedge_handle(split_me, 0);
      const glm::dvec3 mid = 0.5 * (pos(mesh, mesh.from_vertex_handle(h)) + pos(mesh, mesh.to_vertex_handle(h)));
      const VH v = mesh.add_vertex(to_om(mid));
      mesh.split_copy(split_me, v);
      after_insert(v, bad, steiner);
    }
    return;
  }
  if (!in_original(o, cuv)) return;
  const VH v = mesh.add_vertex(to_om(cc));
  split_piece(at.face, cuv, v);  // on an inner edge at most: segments were handled above
  after_insert(v, bad, steiner);
}

size_t Embedding::refine(std::vector<VH>& seam) {
  size_t steiner = 0;
  if (!m_opt.make_delaunay || !(m_opt.refine_min_angle_deg > 0)) return steiner;
  const size_t budget = m_opt.max_steiner_per_seam_vertex * seam.size() + 1000;
  std::deque<FH> bad;
  {
    std::vector<int> sorted(m_pieces.begin(), m_pieces.end());
    std::sort(sorted.begin(), sorted.end());  // deterministic
    for (int fi : sorted)
      if (min_angle_deg(m_mesh, FH(fi)) < m_opt.refine_min_angle_deg) bad.push_back(FH(fi));
  }
  while (!bad.empty() && steiner < budget) {
    const FH f = bad.front();
    bad.pop_front();
    refine_face(f, seam, bad, steiner);
  }
  return steiner;
}

}  // namespace tapeline::geometry::scissor_steps
