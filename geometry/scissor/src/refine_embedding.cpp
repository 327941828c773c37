// Refinement of the re-triangulated pieces (see embed_loop.hpp): a triangle with an angle under the target
// gets its circumcentre inserted, or its off-centre (Üngör) when the circumcentre is farther from the shortest edge
// than the point that sees it at the target angle — so a needle beside a short seam piece gets a point a few of
// its short edge away, inside the original face, and the points grade towards short pieces — when that lies in its
// original face (a Steiner point on the face's plane: the surface does not change); a point that would encroach a
// seam edge splits that seam edge instead (a point on the loop), one that would encroach a piece of an original
// edge splits that, and so does a segment hiding the point from its triangle when a corner of the triangle encroaches
// it (Ruppert); after a segment split the triangle comes round again. A segment with one end at an input vertex
// splits at a power-of-two distance from it (Shewchuk's concentric shells), else at its midpoint. A triangle whose
// smallest angle lies between two segments (an input angle), or is no smaller than its original face's own, is left
// as it is: no point widens it, and trying only cascades into the mesh's own slivers.
// Supports: any budget (max_steiner_per_seam_vertex × seam + 1000 points at most). Does not support:
// guaranteeing the angle where the original triangle itself is thinner (counted: faces_under_bound; of those in
// such faces: faces_in_thin_originals), or at a tight spot of the seam (tight_spots.cpp).
#include "embed_loop.hpp"

#include <algorithm>

namespace tapeline::geometry::scissor_steps {

namespace {
// A corner on a segment's diametral circle to within this share of its radius does not encroach it: rounding (a
// right angle at the corner), not a reason to split.
constexpr double kCornerEncroachSlack = 1e-12;
}  // namespace

bool Embedding::in_original(int o, glm::dvec2 q) const {
  const auto& t = original(o).uv;
  const double area = orient(t[0], t[1], t[2]);
  const double w0 = orient(t[1], t[2], q) / area, w1 = orient(t[2], t[0], q) / area, w2 = 1.0 - w0 - w1;
  constexpr double kMargin = 1e-6;  // keep Steiner points off the original edges
  return w0 > kMargin && w1 > kMargin && w2 > kMargin;
}

// The faces around v and every face a flip changed on the way (flips spread beyond v's star) are checked again.
void Embedding::after_insert(VH v, std::deque<FH>& bad, size_t& steiner) {
  for (auto f : m_mesh.vf_range(v)) push_edges(f);
  lawson();
  for (auto f : m_mesh.vf_range(v))
    if (min_angle_tan(m_mesh, f) < m_refine_tan) bad.push_back(f);
  for (FH f : m_flipped)
    if (min_angle_tan(m_mesh, f) < m_refine_tan) bad.push_back(f);
  ++steiner;
}

void Embedding::split_seam_edge(EH e, std::vector<VH>& seam, std::deque<FH>& bad, size_t& steiner) {
  auto& mesh = m_mesh;
  const HH h = mesh.halfedge_handle(e, 0);
  const VH p = mesh.from_vertex_handle(h), q = mesh.to_vertex_handle(h);
  const glm::dvec3 mid = split_point(e);
  const VH v = mesh.add_vertex(to_om(mid));
  split_edge(e, v);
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

// Üngör's off-centre: on the perpendicular bisector of the triangle's shortest edge pq, the point that sees pq at
// exactly the target angle, when the circumcentre lies beyond it. A needle's circumcentre is far away (often
// beyond the original face, where nothing can be inserted); its off-centre stays a few |pq| from the short edge, so
// the points grade towards short pieces instead.
glm::dvec3 Embedding::off_centre(FH f, glm::dvec3 circumcentre) const {
  const auto vs = face_vertices(m_mesh, f);
  size_t k = 0;  // the shortest edge is vs[k] -> vs[k+1]
  double shortest = 1e300;
  for (size_t i = 0; i < 3; ++i) {
    const double len = glm::length(pos(m_mesh, vs[(i + 1) % 3]) - pos(m_mesh, vs[i]));
    if (len < shortest) {
      shortest = len;
      k = i;
    }
  }
  const glm::dvec3 p = pos(m_mesh, vs[k]), q = pos(m_mesh, vs[(k + 1) % 3]), r = pos(m_mesh, vs[(k + 2) % 3]);
  const glm::dvec3 mid = 0.5 * (p + q);
  const double to_cc = glm::length(circumcentre - mid);
  const double h = 0.5 * shortest / std::tan(0.5 * m_opt.refine_min_angle_deg * kPi / 180.0);
  if (!(to_cc > h) || shortest == 0.0) return circumcentre;
  glm::dvec3 d = glm::cross(glm::cross(q - p, r - p), q - p);  // in the face's plane, perpendicular to pq
  if (glm::dot(d, r - mid) < 0) d = -d;
  const double dl = glm::length(d);
  return dl > 0 ? mid + (h / dl) * d : circumcentre;
}

// The smallest angle of f lies between two segments (seam edges or pieces of original edges): an input angle (a
// thin original triangle, a shallow crossing) that no inserted point can widen; refining there only cascades.
bool Embedding::angle_between_segments(FH f) const {
  const auto& mesh = m_mesh;
  double best = 1e300;
  HH at;  // the halfedge into the vertex with the smallest angle
  for (auto h : mesh.fh_range(f)) {
    const VH v = mesh.to_vertex_handle(h);
    const double a = angle_at(v, mesh.from_vertex_handle(h), mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    if (a < best) {
      best = a;
      at = h;
    }
  }
  return is_segment(mesh.edge_handle(at)) && is_segment(mesh.edge_handle(mesh.next_halfedge_handle(at)));
}

// Where a segment splits: at its midpoint, or, when exactly one end is an input vertex (the mesh's own, the
// seam's crossings and corners), at the power of two (mm) within [1/3, 2/3] of its length from that end
// (Shewchuk's concentric shells): splits on two segments meeting at a small angle then lie on common circles,
// the triangles between them are isosceles and the refinement does not cascade into the angle.
glm::dvec3 Embedding::split_point(EH e) const {
  const HH h = m_mesh.halfedge_handle(e, 0);
  const VH p = m_mesh.from_vertex_handle(h), q = m_mesh.to_vertex_handle(h);
  const glm::dvec3 P = pos(m_mesh, p), Q = pos(m_mesh, q);
  const bool ip = p.idx() < m_first_steiner, iq = q.idx() < m_first_steiner;
  const double len = glm::length(Q - P);
  if (ip == iq || !(len > 0)) return 0.5 * (P + Q);
  const double t = std::clamp(std::exp2(std::ceil(std::log2(len / 3.0))) / len, 1.0 / 3.0, 2.0 / 3.0);
  return ip ? P + t * (Q - P) : Q + t * (P - Q);
}

void Embedding::refine_face(FH f, std::vector<VH>& seam, std::deque<FH>& bad, size_t& steiner) {
  auto& mesh = m_mesh;
  if (mesh.status(f).deleted()) return;
  const double smallest = min_angle_tan(mesh, f);
  if (smallest >= m_refine_tan) return;
  const int o = mesh.property(m_origin, f);
  if (o == 0) return;
  // No better than its original face asks for: a piece as wide as the face's own smallest angle is as the mesh was.
  if (smallest >= original(o).angle_tan || angle_between_segments(f)) return;
  const auto vs = face_vertices(mesh, f);
  const glm::dvec3 A = pos(mesh, vs[0]), ab = pos(mesh, vs[1]) - A, ac = pos(mesh, vs[2]) - A;
  const glm::dvec3 nrm = glm::cross(ab, ac);
  const double n2 = glm::dot(nrm, nrm);
  if (n2 == 0.0) return;
  const glm::dvec3 circumcentre =
      A + (glm::dot(ac, ac) * glm::cross(nrm, ab) + glm::dot(ab, ab) * glm::cross(ac, nrm)) / (2.0 * n2);
  const glm::dvec3 cc = off_centre(f, circumcentre);
  const glm::dvec2 cuv = m_plane.to_plane(cc);
  // Encroached seam edge among the pieces of this original face? Walk from the bad triangle to its
  // circumcentre inside the original face. A segment in the way, or one whose diametral circle holds the
  // circumcentre, is split at its midpoint instead (Ruppert): a seam edge at a point on the loop, a piece of
  // an original edge at a point on that edge (its neighbour is split with it, so the mesh stays conformal).
  // x lies inside the diametral circle of segment e, shrunk by `shrink` of its radius.
  auto in_diametral_circle = [&](EH e, glm::dvec3 x, double shrink) {
    const HH h = mesh.halfedge_handle(e, 0);
    const glm::dvec3 p = pos(mesh, mesh.from_vertex_handle(h)), q = pos(mesh, mesh.to_vertex_handle(h));
    return glm::length(x - 0.5 * (p + q)) < 0.5 * glm::length(q - p) * (1 - shrink);
  };
  auto encroaches = [&](EH e) { return in_diametral_circle(e, cc, 0.0); };
  // Ruppert: a segment hiding the circumcentre from its triangle is encroached by a corner of the triangle (within
  // its diametral circle, beyond rounding) — split it then too, or the triangle could never be refined.
  auto encroached_by_corner = [&](EH e) {
    return std::any_of(vs.begin(), vs.end(),
                       [&](VH w) { return in_diametral_circle(e, pos(mesh, w), kCornerEncroachSlack); });
  };
  const Located at = locate(f, cuv, true);
  EH split_me;
  if (!at.face.is_valid()) {
    if (at.blocked.is_valid() && (encroaches(at.blocked) || encroached_by_corner(at.blocked)))
      split_me = at.blocked;
    else
      return;
  } else {
    for (auto e : mesh.fe_range(at.face))
      if (is_segment(e) && encroaches(e)) {
        split_me = e;
        break;
      }
  }
  if (split_me.is_valid()) {
    if (is_seam(split_me)) {
      split_seam_edge(split_me, seam, bad, steiner);
    } else {
      for (int side = 0; side < 2; ++side) {
        const FH g = mesh.face_handle(mesh.halfedge_handle(split_me, static_cast<unsigned>(side)));
        if (g.is_valid()) touch(g);
      }
      const glm::dvec3 mid = split_point(split_me);
      const VH v = mesh.add_vertex(to_om(mid));
      split_edge(split_me, v);
      after_insert(v, bad, steiner);
    }
    // The segment split may lie beyond f (f unchanged): f comes round again, with the new point in view.
    bad.push_back(f);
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
  m_first_steiner = int(m_mesh.n_vertices());
  // Every smallest angle is at most 60°: a target at or above it refines every piece, as its tangent does.
  m_refine_tan = std::tan(std::min(m_opt.refine_min_angle_deg, 89.0) * kPi / 180.0);
  std::deque<FH> bad;
  for_each_piece([&](FH f) {
    if (min_angle_tan(m_mesh, f) < m_refine_tan) bad.push_back(f);
  });
  while (!bad.empty() && steiner < budget) {
    const FH f = bad.front();
    bad.pop_front();
    refine_face(f, seam, bad, steiner);
  }
  return steiner;
}

}  // namespace tapeline::geometry::scissor_steps
