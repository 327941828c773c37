// Applying a planned cut (see embed_loop.hpp): point insertion, seam recovery, constrained Delaunay.
#include "embed_loop.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace tapeline::geometry::scissor_steps {

namespace {
// Cotangent sums this close to zero count as cocircular (no flip): rounding, not a better triangle.
constexpr double kDelaunayCotSlack = 1e-12;
}  // namespace

Embedding::Embedding(PanelMesh& mesh, const ImagingPlane& plane, const ScissorOptions& opt)
    : m_mesh(mesh), m_plane(plane), m_opt(opt), m_origin(mesh.scratch()), m_first_new_face(int(mesh.n_faces())) {}

void Embedding::touch(FH f) {
  if (m_mesh.property(m_origin, f) == 0) {
    assert(f.idx() < m_first_new_face);  // new faces are pieces already
    const auto vs = face_vertices(m_mesh, f);
    m_touched.push_back({f,
                         {m_plane.to_plane(pos(m_mesh, vs[0])), m_plane.to_plane(pos(m_mesh, vs[1])),
                          m_plane.to_plane(pos(m_mesh, vs[2]))},
                         min_angle_deg(m_mesh, f),
                         min_angle_tan(m_mesh, f)});
    m_mesh.property(m_origin, f) = int(m_touched.size());
  }
}

Embedding::Located Embedding::locate(FH start, glm::dvec2 q, bool stop_at_segments) const {
  const auto& mesh = m_mesh;
  FH cur = start;
  for (int step = 0; step < 1000000; ++step) {
    const auto vs = face_vertices(mesh, cur);
    const glm::dvec2 P[3] = {uv(vs[0]), uv(vs[1]), uv(vs[2])};
    const double area = orient(P[0], P[1], P[2]);
    const double w[3] = {orient(P[1], P[2], q) / area, orient(P[2], P[0], q) / area, orient(P[0], P[1], q) / area};
    int worst = -1;
    for (int k = 0; k < 3; ++k)
      if (w[k] < -kInsideSlack && (worst < 0 || w[k] < w[worst])) worst = k;
    if (worst < 0) return {cur, EH()};
    const HH h = opposite_halfedge_in(mesh, cur, vs[size_t(worst)]);
    const EH e = mesh.edge_handle(h);
    const FH next = mesh.face_handle(mesh.opposite_halfedge_handle(h));
    if (!next.is_valid() || (stop_at_segments && is_segment(e)) ||
        mesh.property(m_origin, next) != mesh.property(m_origin, cur))
      return {FH(), e};
    cur = next;
  }
  return {FH(), EH()};
}

// Constrained Delaunay (in 3D, inside each original triangle): Lawson flips.
bool Embedding::flippable(EH e) const {
  if (is_seam(e) || m_mesh.is_boundary(e)) return false;
  const FH f0 = m_mesh.face_handle(m_mesh.halfedge_handle(e, 0)), f1 = m_mesh.face_handle(m_mesh.halfedge_handle(e, 1));
  return m_mesh.property(m_origin, f0) > 0 && m_mesh.property(m_origin, f0) == m_mesh.property(m_origin, f1);
}

void Embedding::push_edges(FH f) {
  for (auto e2 : m_mesh.fe_range(f))
    if (flippable(e2)) m_queue.push_back(e2);
}

double Embedding::angle_at(VH apex, VH x, VH y) const {
  const glm::dvec3 u = pos(m_mesh, x) - pos(m_mesh, apex), w = pos(m_mesh, y) - pos(m_mesh, apex);
  return std::atan2(glm::length(glm::cross(u, w)), glm::dot(u, w));
}

// The angles at r and s opposite edge pq sum to at most π (to kDelaunayCotSlack): cot α + cot β ≥ 0, without atan2.
bool Embedding::locally_delaunay(VH r, VH s, VH p, VH q) const {
  auto cot_at = [&](VH apex) {
    const glm::dvec3 u = pos(m_mesh, p) - pos(m_mesh, apex), w = pos(m_mesh, q) - pos(m_mesh, apex);
    return glm::dot(u, w) / glm::length(glm::cross(u, w));
  };
  const double sum = cot_at(r) + cot_at(s);
  return !(sum < -kDelaunayCotSlack);  // a degenerate corner (NaN) is left alone
}

void Embedding::lawson() {
  auto& mesh = m_mesh;
  size_t flips = 0;
  const size_t max_flips = 50 * m_queue.size() + 1000;
  m_flipped.clear();
  while (!m_queue.empty() && flips < max_flips) {
    const EH e = m_queue.front();
    m_queue.pop_front();
    if (!flippable(e)) continue;
    const HH h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
    const VH p = mesh.to_vertex_handle(h0), q = mesh.to_vertex_handle(h1);
    const VH r = mesh.to_vertex_handle(mesh.next_halfedge_handle(h0)),
             s2 = mesh.to_vertex_handle(mesh.next_halfedge_handle(h1));
    if (locally_delaunay(r, s2, p, q)) continue;
    if (orient(uv(r), uv(s2), uv(p)) * orient(uv(r), uv(s2), uv(q)) >= 0) continue;  // not convex
    // Both faces are pieces of one planar original triangle and the quad is strictly convex, so the new
    // diagonal cannot already exist (OpenMesh's is_flip_ok would check that in O(valence)).
    if (r == s2) continue;
    mesh.flip(e);
    ++flips;
    m_flipped.push_back(mesh.face_handle(h0));
    m_flipped.push_back(mesh.face_handle(h1));
    push_edges(mesh.face_handle(h0));
    push_edges(mesh.face_handle(h1));
  }
  m_queue.clear();
}

// After each inserted point the triangulation is made Delaunay again around it (incremental Delaunay), so
// consecutive loop points are almost always neighbours already and seam recovery needs few flips.
void Embedding::settle(VH v) {
  if (!m_opt.make_delaunay) return;
  for (auto f : m_mesh.vf_range(v)) push_edges(f);
  lawson();
}

// OpenMesh's split_copy gives every new edge at v the split edge's properties, the two edges across the faces
// (v to the opposite corners) too: those are inner edges of an original face and carry no feature flags.
void Embedding::split_edge(EH e, VH v) {
  const HH h = m_mesh.halfedge_handle(e, 0);
  const VH p = m_mesh.from_vertex_handle(h), q = m_mesh.to_vertex_handle(h);
  m_mesh.split_copy(e, v);
  for (auto vh : m_mesh.voh_range(v)) {
    const VH w = m_mesh.to_vertex_handle(vh);
    if (w != p && w != q) m_mesh.set_feature(m_mesh.edge_handle(vh), 0);
  }
}

void Embedding::split_piece(FH piece, glm::dvec2 at, VH v) {
  const auto vs = face_vertices(m_mesh, piece);
  const glm::dvec2 a = uv(vs[0]), b = uv(vs[1]), c = uv(vs[2]);
  const double area = orient(a, b, c);
  const double w[3] = {orient(b, c, at) / area, orient(c, a, at) / area, orient(a, b, at) / area};
  // On an inner edge of the piece (from an earlier split)? Split that edge instead.
  int on_edge = -1;
  for (int k = 0; k < 3; ++k)
    if (w[k] <= 1e-9) on_edge = k;
  if (on_edge >= 0) {
    const HH he = opposite_halfedge_in(m_mesh, piece, vs[size_t(on_edge)]);
    split_edge(m_mesh.edge_handle(he), v);
  } else {
    m_mesh.split_copy(piece, v);
  }
}

VH Embedding::insert_edge_point(const Location& l, std::map<std::pair<int, int>, std::map<double, VH>>& edge_points) {
  auto& mesh = m_mesh;
  const bool lower_first = l.ea.idx() < l.eb.idx();
  const VH a = lower_first ? l.ea : l.eb, b = lower_first ? l.eb : l.ea;
  const double lam = lower_first ? l.lambda : 1.0 - l.lambda;
  auto& pts_on = edge_points[{a.idx(), b.idx()}];
  if (auto it = pts_on.find(lam); it != pts_on.end()) return it->second;
  auto hi = pts_on.upper_bound(lam);
  const VH v_lo = hi == pts_on.begin() ? a : std::prev(hi)->second;
  const VH v_hi = hi == pts_on.end() ? b : hi->second;
  const HH sub = mesh.find_halfedge(v_lo, v_hi);
  assert(sub.is_valid());
  for (auto f : {mesh.face_handle(sub), mesh.face_handle(mesh.opposite_halfedge_handle(sub))})
    if (f.is_valid()) touch(f);
  const VH v = mesh.add_vertex(to_om(l.p));
  split_edge(mesh.edge_handle(sub), v);
  settle(v);
  pts_on.emplace(lam, v);
  return v;
}

// Inside an original face: locate the piece containing it.
VH Embedding::insert_face_point(const Location& l) {
  touch(l.f);
  const Located at = locate(l.f, l.uv, false);
  assert(at.face.is_valid());
  const VH v = m_mesh.add_vertex(to_om(l.p));
  split_piece(at.face, l.uv, v);
  settle(v);
  return v;
}

std::vector<VH> Embedding::insert_points(const std::vector<Location>& plan) {
  // original edge (its two end vertices, lower index first) -> lambda from the lower end -> vertex
  std::map<std::pair<int, int>, std::map<double, VH>> edge_points;
  std::vector<VH> seam;
  seam.reserve(plan.size());
  for (const auto& l : plan) {
    if (l.kind == Location::kVertex)
      seam.push_back(l.v);
    else if (l.kind == Location::kEdge)
      seam.push_back(insert_edge_point(l, edge_points));
    else
      seam.push_back(insert_face_point(l));
  }
  return seam;
}

bool Embedding::flip_towards(VH a, VH b) {
  auto& mesh = m_mesh;
  const glm::dvec2 A = uv(a), B = uv(b);
  // Edges that properly cross AB, among the faces around a and along the way.
  std::deque<EH> crossing;
  std::unordered_set<int> seen;
  for (auto f : mesh.vf_range(a)) {
    for (auto he : mesh.fh_range(f)) {
      const EH e = mesh.edge_handle(he);
      const VH p = mesh.from_vertex_handle(he), q = mesh.to_vertex_handle(he);
      if (p == a || q == a || p == b || q == b) continue;
      if (segments_cross(A, B, uv(p), uv(q)) && seen.insert(e.idx()).second) crossing.push_back(e);
    }
  }
  // Extend along the segment through the faces beyond each crossing edge.
  for (size_t i = 0; i < crossing.size(); ++i) {
    const EH e = crossing[i];
    for (int s = 0; s < 2; ++s) {
      const FH f = mesh.face_handle(mesh.halfedge_handle(e, static_cast<unsigned>(s)));
      if (!f.is_valid()) continue;
      for (auto he : mesh.fh_range(f)) {
        const EH e2 = mesh.edge_handle(he);
        const VH p = mesh.from_vertex_handle(he), q = mesh.to_vertex_handle(he);
        if (p == a || q == a || p == b || q == b) continue;
        if (segments_cross(A, B, uv(p), uv(q)) && seen.insert(e2.idx()).second) crossing.push_back(e2);
      }
    }
  }
  for (EH e : crossing) {
    if (is_seam(e)) continue;
    const HH h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
    const FH f0 = mesh.face_handle(h0), f1 = mesh.face_handle(h1);
    if (!f0.is_valid() || !f1.is_valid() || mesh.property(m_origin, f0) == 0 ||
        mesh.property(m_origin, f0) != mesh.property(m_origin, f1))
      continue;
    const VH p = mesh.to_vertex_handle(h0), q = mesh.to_vertex_handle(h1);
    const VH r = mesh.to_vertex_handle(mesh.next_halfedge_handle(h0)),
             s = mesh.to_vertex_handle(mesh.next_halfedge_handle(h1));
    // Convex quad p r q s: the new diagonal r-s must cross p-q.
    if (orient(uv(r), uv(s), uv(p)) * orient(uv(r), uv(s), uv(q)) >= 0) continue;
    if (orient(uv(p), uv(q), uv(r)) * orient(uv(p), uv(q), uv(s)) >= 0) continue;
    if (!mesh.is_flip_ok(e)) continue;
    mesh.flip(e);
    return true;
  }
  return false;
}

// Recover every seam edge (Sloan): flip edges crossing it until it exists.
tl::expected<void, ScissorError> Embedding::recover_seam(const std::vector<VH>& seam) {
  auto& mesh = m_mesh;
  const size_t n = seam.size();
  for (size_t k = 0; k < n; ++k) {
    const VH a = seam[k], b = seam[(k + 1) % n];
    HH h = mesh.find_halfedge(a, b);
    if (!h.is_valid()) {
      for (int guard = 0; guard < 100000 && !h.is_valid(); ++guard) {
        const bool flipped = flip_towards(a, b);
        h = mesh.find_halfedge(a, b);
        if (!flipped && !h.is_valid()) break;
      }
      assert(h.is_valid());
      if (!h.is_valid()) {
        // Cannot happen for a valid plan; leave a clear trace rather than a broken region.
        reset();
        return tl::unexpected(ScissorError{
            "internal error: could not recover seam edge " + std::to_string(k) + " (the mesh was modified; reload it)",
            int(k)});
      }
    }
    m_constrained.insert(mesh.edge_handle(h).idx());
    mesh.set_feature(mesh.edge_handle(h), uint8_t(mesh.feature(mesh.edge_handle(h)) | kEdgeSeam));
  }
  return {};
}

void Embedding::make_delaunay() {
  if (!m_opt.make_delaunay) return;
  for_each_piece([&](FH f) { push_edges(f); });
  lawson();
}

Embedding::AngleStats Embedding::angle_stats(double bound_deg) const {
  AngleStats s;
  for_each_piece([&](FH f) {
    const double a = min_angle_deg(m_mesh, f);
    s.smallest_deg = std::min(s.smallest_deg, a);
    s.under_bound += a < bound_deg;
  });
  return s;
}

size_t Embedding::thin_originals(double bound_deg, std::vector<ScissorResult::TightSpot>& spots) const {
  std::vector<int> origins;
  for_each_piece([&](FH f) {
    if (min_angle_deg(m_mesh, f) >= bound_deg) return;
    const int o = m_mesh.property(m_origin, f);
    if (original(o).angle_deg < bound_deg) origins.push_back(o);
  });
  const size_t faces = origins.size();
  std::sort(origins.begin(), origins.end());
  origins.erase(std::unique(origins.begin(), origins.end()), origins.end());
  for (int o : origins) {
    const auto& t = original(o).uv;
    spots.push_back({(t[0] + t[1] + t[2]) / 3.0, original(o).angle_deg, -1});
  }
  return faces;
}

void Embedding::finish(VisibilityIndex& index, const std::vector<VH>& seam, const std::vector<VH>& copies) {
  auto& mesh = m_mesh;
  // New faces go into the index. The touched originals are there already (the plan found them there), over
  // cells their pieces lie within.
  for_each_piece([&](FH f) {
    if (f.idx() >= m_first_new_face && !mesh.status(f).deleted()) index.insert(mesh, f);
  });
  for (size_t k = 0; k < seam.size(); ++k) {
    for (VH w : {seam[k], copies[k]}) {
      OpenMesh::Vec3d nsum(0, 0, 0);
      for (auto f : mesh.vf_range(w)) nsum += mesh.calc_face_normal(f);
      mesh.set_normal(w, nsum.norm() > 0 ? nsum / nsum.norm() : nsum);
    }
  }
  for_each_piece([&](FH f) {
    if (!mesh.status(f).deleted()) mesh.set_normal(f, mesh.calc_face_normal(f));
  });
  reset();
}

void Embedding::reset() {
  for_each_piece([&](FH f) { m_mesh.property(m_origin, f) = 0; });
}

}  // namespace tapeline::geometry::scissor_steps
