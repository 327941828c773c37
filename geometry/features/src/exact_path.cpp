// The exact (CAD-like) extraction path: flat regions are exactly flat, so most dihedral angles are zero and
// features are chains of mesh edges, found exactly and fast by the bent-vertex rule (see feature_curves.hpp).
// Steps: vertex bends -> each edge's kind (in parallel; the crease step's edges are taken) -> chains per kind
// (spurs pruned) -> clean-up with the crease step's chains (crease_chains.hpp).
// Supports: non-manifold parts, holes (outline edges), several components. Does not support: fillets whose
// strips turn less than twice bend_angle_deg; features that do not run along mesh edges (the scan path).
#include "chains.hpp"
#include "exact_fillet_refinement.hpp"
#include "extraction_paths.hpp"
#include "feature_common.hpp"
#include "finish_curves.hpp"
#include "join_facing_ends.hpp"
#include "parallel_blocks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace tapeline::geometry::feature_steps {

using detail::parallel_blocks;

namespace {

// A vertex "turns across" an edge when that is at least this share of its largest turn (a fillet's rung
// edges see the fillet's gentle along-turn at their ends, not the tight across-turn).
constexpr double kAcrossShare = std::numbers::sqrt2 / 2;
// A face is flat beside itself when the dihedral to a neighbour is under this share of bend_angle_deg (a
// straight wall's rung: exactly 0; a rounded corner's cone facets kink by ~bend or more).
constexpr double kFlatBesideFraction = 0.1;
// A boundary edge's own vertices need only this share of bend_angle_deg. A vertex on a fillet's tangent line
// sees half the turn of the first strip's face (its other faces are flat), while the edge along it kinks by
// that whole turn: at half the angle both tests pass together (at the full angle, strips turning 1-2 degrees
// put the boundary one strip row into the fillet: 0.45 mm on the R 25 fillet at 4M faces). The sides are
// still told apart at the full angle.
constexpr double kTangentVertexShare = 0.5;

// Edge kinds, the index of their adjacency.
constexpr int8_t kNoFeature = -1, kSharp = 0, kFilletBoundary = 1, kOutline = 2;

// Per vertex: its area-weighted mean normal, how far its face normals deviate from it, whether that makes it
// bent (>= bend), and its live faces (vertex_faces[start[v] .. start[v + 1]]).
struct VertexBends {
  std::vector<char> bent;
  std::vector<glm::dvec3> mean;  // unit (0 for a vertex without live faces)
  std::vector<double> dev;       // largest deviation of a face normal from the mean, rad
  std::vector<uint32_t> start, vertex_faces;

  // How far the vertex's face normals turn across a direction t (about t), rad. A fillet's vertex turns
  // across the fillet's lines; a wall curving only along a feature (a cone in a rounded corner) turns its
  // normals along it, hardly across.
  [[nodiscard]] double turn_across(std::size_t v, const glm::dvec3& t, const std::vector<glm::dvec3>& fn) const {
    glm::dvec3 u = glm::cross(mean[v], t);
    const double ul = glm::length(u);
    if (!(ul > 1e-9)) return dev[v];
    u /= ul;
    double d = 0.0;
    for (uint32_t k = start[v]; k < start[v + 1]; ++k) d = std::max(d, std::abs(glm::dot(fn[vertex_faces[k]], u)));
    return std::asin(std::min(1.0, d));
  }
};

// Over the faces (not vertex circulators): area-weighted mean normals, then the smallest cosine.
VertexBends vertex_bends(const PanelMesh& mesh, const FaceTables& faces, double bend) {
  const auto& fn = faces.normal;
  const auto& fa = faces.area;
  const auto& fv = faces.vertices;
  const auto& alive = faces.alive;
  const std::size_t nf = fn.size(), nv = mesh.n_vertices();
  VertexBends b;
  b.bent.assign(nv, 0);
  b.mean.assign(nv, glm::dvec3(0.0));
  b.dev.assign(nv, 0.0);
  auto& vmean = b.mean;
  for (std::size_t i = 0; i < nf; ++i)
    if (alive[i])
      for (auto v : fv[i]) vmean[v] += fa[i] * fn[i];
  std::vector<double> min_cos(nv, 1.0);
  for (auto& m : vmean) {
    const double l = glm::length(m);
    m = l > 0 ? m / l : glm::dvec3(0.0);
  }
  for (std::size_t i = 0; i < nf; ++i)
    if (alive[i])
      for (auto v : fv[i]) min_cos[v] = std::min(min_cos[v], glm::dot(vmean[v], fn[i]));
  for (std::size_t v = 0; v < nv; ++v) {
    if (vmean[v] == glm::dvec3(0.0)) continue;
    b.dev[v] = std::acos(std::clamp(min_cos[v], -1.0, 1.0));
    b.bent[v] = b.dev[v] >= bend;
  }
  // Each vertex's live faces.
  auto& vf_start = b.start;
  vf_start.assign(nv + 1, 0);
  for (std::size_t i = 0; i < nf; ++i)
    if (alive[i])
      for (auto v : fv[i]) ++vf_start[v + 1];
  for (std::size_t v = 0; v < nv; ++v) vf_start[v + 1] += vf_start[v];
  b.vertex_faces.resize(vf_start.back());
  std::vector<uint32_t> fill(vf_start.begin(), vf_start.end() - 1);
  for (std::size_t i = 0; i < nf; ++i)
    if (alive[i])
      for (auto v : fv[i]) b.vertex_faces[fill[v]++] = uint32_t(i);
  return b;
}

// Each edge's kind: an outline (one live face), a crease, a fillet boundary, or none.
class EdgeClassifier {
 public:
  EdgeClassifier(const PanelMesh& mesh, const FaceTables& faces, const std::vector<double>& dihedral_cos,
                 const VertexBends& bends, const FeatureOptions& o)
      : m_mesh(mesh),
        m_faces(faces),
        m_dihedral_cos(dihedral_cos),
        m_bends(bends),
        m_o(o),
        m_bend(o.bend_angle_deg * kPi / 180.0),
        m_bend_cos_screen(std::cos(m_bend) + 1e-12),
        m_tangent_bend(kTangentVertexShare * m_bend),
        m_kink_min(o.kink_min_deg * kPi / 180.0) {}

  [[nodiscard]] int8_t kind(std::size_t ei) const {
    const auto& mesh = m_mesh;
    const auto& alive = m_faces.alive;
    const auto& vdev = m_bends.dev;
    const PanelMesh::EdgeHandle e{int(ei)};
    if (mesh.status(e).deleted()) return kNoFeature;
    const auto h = mesh.halfedge_handle(e, 0), ho = mesh.halfedge_handle(e, 1);
    const auto f0 = mesh.face_handle(h), f1 = mesh.face_handle(ho);
    const bool b0 = f0.is_valid() && alive[std::size_t(f0.idx())], b1 = f1.is_valid() && alive[std::size_t(f1.idx())];
    const int v0 = mesh.from_vertex_handle(h).idx(), v1 = mesh.to_vertex_handle(h).idx();
    const double dc = m_dihedral_cos[ei];
    // (The cosine screens out the flat edges; the angle itself decides.)
    const double dihedral = b0 && b1 && dc <= m_bend_cos_screen ? std::acos(dc) : 0.0;
    if (b0 != b1) return kOutline;
    if (!(b0 && b1 && dihedral >= m_bend && vdev[std::size_t(v0)] >= m_tangent_bend &&
          vdev[std::size_t(v1)] >= m_tangent_bend))
      return kNoFeature;
    const auto s0 = std::size_t(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)).idx());
    const auto s1 = std::size_t(mesh.to_vertex_handle(mesh.next_halfedge_handle(ho)).idx());
    const bool o0 = m_bends.bent[s0], o1 = m_bends.bent[s1];
    if (!o0 && !o1) {
      // A crease: the kink stands out from the bending around it (a fine cone's facets kink by about as
      // much as their vertices bend: no crease) and bends by kink_min_deg (a coarse curved surface's facets
      // kink by a few degrees with flat facets beside). Larger kinks are the crease step's.
      return dihedral >= m_kink_min && dihedral >= m_o.curvature_jump * std::max(vdev[s0], vdev[s1]) ? kSharp
                                                                                                     : kNoFeature;
    }
    return is_fillet_boundary(e, {f0, f1}, {v0, v1}, {s0, s1}) ? kFilletBoundary : kNoFeature;
  }

 private:
  // A fillet boundary: one side turns across the edge (a fillet), the other hardly does (flat, or bending
  // along the edge as a cone wall does in a rounded corner). Where both sides bend, the fillet side is the
  // one turning more per width of its face (a wall one face wide between two fillets turns at its far side, a
  // face width away; a fillet's strip is narrow); otherwise the bent one. Where both bend, it must turn
  // curvature_jump times more than the other side and mostly across the edge; always tighter than the
  // largest fillet: by at least half its face's width over max_fillet_radius_mm (a vertex inside a fillet
  // sees about half the turn of a face width; a fine cone's facets turn as a 60-170 mm radius does: their
  // ray edges are no features). f: the faces, v: the edge's vertices, s: the opposite vertices.
  [[nodiscard]] bool is_fillet_boundary(PanelMesh::EdgeHandle e, std::array<PanelMesh::FaceHandle, 2> f,
                                        std::array<int, 2> v, std::array<std::size_t, 2> s) const {
    const auto& mesh = m_mesh;
    const auto& fa = m_faces.area;
    const auto& vdev = m_bends.dev;
    const auto [f0, f1] = f;
    const auto [s0, s1] = s;
    const bool o0 = m_bends.bent[s0], o1 = m_bends.bent[s1];
    const glm::dvec3 d = g(mesh.point(PanelMesh::VertexHandle(v[1]))) - g(mesh.point(PanelMesh::VertexHandle(v[0])));
    const double len = glm::length(d);
    const glm::dvec3 t = d / len;
    const double w0 = 2.0 * fa[std::size_t(f0.idx())] / len, w1 = 2.0 * fa[std::size_t(f1.idx())] / len;
    const double a0 = m_bends.turn_across(s0, t, m_faces.normal), a1 = m_bends.turn_across(s1, t, m_faces.normal);
    const bool first = o0 != o1 ? o0 : a0 * w1 >= a1 * w0;  // both: a0 / w0 >= a1 / w1
    const double a_hi = first ? a0 : a1, a_lo = first ? a1 : a0, w_hi = first ? w0 : w1;
    // (Where only one side bends it is the fillet side and known to bend: the across-share and jump tests
    // there only dropped boundaries, in rounded corners and of large fillets finely meshed, whose per-vertex
    // turn is near a gently curved flat side's.)
    const bool one = o0 != o1;
    // Only one side bends, but the other's vertex is a tangent vertex itself (bent at the tangent share): the
    // boundary may be a strip further out; the jump decides.
    const bool lo_tangent = one && vdev[first ? s1 : s0] >= m_tangent_bend;
    const bool across = one || (a_hi >= m_bend && a_hi >= kAcrossShare * vdev[first ? s0 : s1]);
    // The jump per face width, too, where the other side's face is flat beside itself (a straight wall one
    // face wide, whose far vertex turns with the next fillet, a face width away).
    const double w_lo = first ? w1 : w0;
    const bool jump = (one && !lo_tangent) || a_lo * m_o.curvature_jump <= a_hi ||
                      (a_lo * w_hi * m_o.curvature_jump <= a_hi * w_lo && flat_beside(first ? f1 : f0, e));
    return across && jump && 2.0 * a_hi * m_o.max_fillet_radius_mm >= w_hi;
  }

  // Face f's dihedrals to its other neighbours (not across e) include one under kFlatBesideFraction × bend.
  [[nodiscard]] bool flat_beside(PanelMesh::FaceHandle f, PanelMesh::EdgeHandle e) const {
    double m = kInf;
    for (auto hh : m_mesh.fh_range(f))
      if (m_mesh.edge_handle(hh) != e)
        m = std::min(m, std::acos(m_dihedral_cos[std::size_t(m_mesh.edge_handle(hh).idx())]));
    return m < kFlatBesideFraction * m_bend;
  }

  const PanelMesh& m_mesh;
  const FaceTables& m_faces;
  const std::vector<double>& m_dihedral_cos;
  const VertexBends& m_bends;
  const FeatureOptions& m_o;
  double m_bend;             // rad
  double m_bend_cos_screen;  // edges with a larger cosine bend less than m_bend
  double m_tangent_bend;     // rad
  double m_kink_min;         // rad
};

// Per point of a fillet boundary chain: the direction into the fillet's side (its face whose far vertex bends the
// more) and the flat side's face normal, for the cross-section fit (exact_fillet_refinement.hpp).
void add_exact_frames(const PanelMesh& mesh, const FaceTables& faces, const VertexBends& bends, const FeatureOptions& o,
                      Chain& c) {
  const double span = o.tangent_span_factor * std::max(o.normal_radius_mm, 0.0);
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const auto e = PanelMesh::EdgeHandle(c.edges[std::min(i, c.edges.size() - 1)]);
    const auto h = mesh.halfedge_handle(e, 0), ho = mesh.halfedge_handle(e, 1);
    auto fcurved = mesh.face_handle(h), fflat = mesh.face_handle(ho);
    const auto s0 = std::size_t(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)).idx());
    const auto s1 = std::size_t(mesh.to_vertex_handle(mesh.next_halfedge_handle(ho)).idx());
    if (bends.dev[s1] > bends.dev[s0]) std::swap(fcurved, fflat);
    const glm::dvec3 a = g(mesh.point(mesh.from_vertex_handle(h))), b = g(mesh.point(mesh.to_vertex_handle(h)));
    const glm::dvec3 t = chain_tangent(c.points, c.closed, i, span, glm::normalize(b - a));
    const glm::dvec3 n = faces.normal[std::size_t(fflat.idx())];
    glm::dvec3 u = glm::cross(n, t);
    glm::dvec3 centroid(0.0);
    for (auto v : faces.vertices[std::size_t(fcurved.idx())])
      centroid += g(mesh.point(PanelMesh::VertexHandle(int(v))));
    if (glm::dot(u, centroid / 3.0 - 0.5 * (a + b)) < 0) u = -u;
    const double ul = glm::length(u);
    c.into_curved.push_back(ul > 0 ? u / ul : glm::dvec3(0.0));
    c.normal.push_back(n);
  }
}

}  // namespace

void extract_exact(const PanelMesh& mesh, const FaceTables& faces, const EdgeDihedrals& dihedrals,
                   const CreaseEdges& creases, const FeatureOptions& o, FeatureCurveSet& set) {
  const std::size_t ne = mesh.n_edges();
  const VertexBends bends = vertex_bends(mesh, faces, o.bend_angle_deg * kPi / 180.0);
  // Each edge's kind, in parallel; then the chains' adjacency in edge order.
  const EdgeClassifier classifier(mesh, faces, dihedrals.cos, bends, o);
  std::vector<int8_t> kinds(ne, kNoFeature);
  parallel_blocks(ne, o.threads, kFaceBlock, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t ei = begin; ei < end; ++ei) kinds[ei] = creases.crease[ei] ? kNoFeature : classifier.kind(ei);
  });
  EdgeAdjacency adj[3];  // sharp, fillet boundary, outline
  {
    std::size_t count[3] = {0, 0, 0};
    for (auto k : kinds)
      if (k >= 0) ++count[k];
    for (int k = 0; k < 3; ++k) adj[k].reserve(2 * count[k]);
  }
  for (std::size_t ei = 0; ei < ne; ++ei) {
    if (kinds[ei] < 0) continue;
    const auto h = mesh.halfedge_handle(PanelMesh::EdgeHandle(int(ei)), 0);
    auto& a = adj[kinds[ei]];
    a[mesh.from_vertex_handle(h).idx()].push_back(int(ei));
    a[mesh.to_vertex_handle(h).idx()].push_back(int(ei));
  }
  const FeatureCurveType types[3] = {FeatureCurveType::sharp, FeatureCurveType::fillet_boundary,
                                     FeatureCurveType::outline};
  std::vector<RawCurve> raw_curves = crease_curves(mesh, creases, o);  // the crease step's, merged first
  for (int k = 0; k < 2; ++k) prune_spurs(mesh, adj[k], o.min_length_mm);
  for (int k = 0; k < 3; ++k) {
    std::vector<Chain> chains = trace_chains(mesh, adj[k]);
    if (k == kFilletBoundary && o.refine && chains_zig_zag(chains)) {
      // The tessellation does not follow the fillets: their boundaries re-located across them.
      for (auto& c : chains) add_exact_frames(mesh, faces, bends, o, c);
      for (auto& c : refine_exact_fillet_boundaries(mesh, faces, chains, o)) raw_curves.push_back(std::move(c));
      continue;
    }
    std::vector<RawCurve> pieces;
    for (auto& chain : chains)
      pieces.push_back({chain.points, chain.closed, types[k], 0.0});  // exact: the mesh's own vertices
    if (k == kFilletBoundary) {
      // The per-edge rule misses an edge or two along some boundaries: pieces facing each other across that join.
      const double edge = median_edge_length(mesh, faces);
      pieces = join_facing_ends(std::move(pieces), std::max(o.bridge_gap_mm, o.bridge_gap_edges * edge), 2.0 * edge);
    }
    for (auto& c : pieces) raw_curves.push_back(std::move(c));
  }
  finish_curves(raw_curves, o, set, nullptr);
}

}  // namespace tapeline::geometry::feature_steps
