// Creases by dihedral angle with hysteresis (see crease_chains.hpp).
#include "crease_chains.hpp"

#include "chains.hpp"
#include "feature_common.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <tuple>
#include <unordered_map>

namespace tapeline::geometry::feature_steps {

namespace {

// The other vertex of edge e.
int other_vertex(const PanelMesh& mesh, int e, int v) {
  const auto h = mesh.halfedge_handle(PanelMesh::EdgeHandle(e), 0);
  const int a = mesh.from_vertex_handle(h).idx();
  return a == v ? mesh.to_vertex_handle(h).idx() : a;
}

glm::dvec3 vertex_point(const PanelMesh& mesh, int v) { return g(mesh.point(PanelMesh::VertexHandle(v))); }

// Grows the crease set from its chain ends through edges that bend by the continuation angle and keep the
// chain's direction. State: the set (per edge), the number of set edges at each vertex.
class Hysteresis {
 public:
  Hysteresis(const PanelMesh& mesh, const EdgeDihedrals& d, double continue_cos, double turn_cos,
             std::vector<char>& crease)
      : m_mesh(mesh),
        m_cos(d.cos),
        m_continue_cos(continue_cos),
        m_turn_cos(turn_cos),
        m_crease(crease),
        m_degree(mesh.n_vertices(), 0) {
    for (auto e : mesh.edges())
      if (crease[std::size_t(e.idx())]) {
        const auto h = mesh.halfedge_handle(e, 0);
        ++m_degree[std::size_t(mesh.from_vertex_handle(h).idx())];
        ++m_degree[std::size_t(mesh.to_vertex_handle(h).idx())];
      }
  }

  // Extends from every chain end (a vertex with one crease edge), in vertex order (deterministic).
  void grow() {
    const std::size_t nv = m_mesh.n_vertices();
    for (std::size_t v = 0; v < nv; ++v)
      if (m_degree[v] == 1) extend_from(int(v));
  }

 private:
  void extend_from(int v) {
    int e = crease_edge_at(v);
    // Each step adds an edge; at most every edge once.
    for (std::size_t guard = 0; e >= 0 && guard < m_crease.size(); ++guard) {
      const int from = other_vertex(m_mesh, e, v);
      const glm::dvec3 dir = glm::normalize(vertex_point(m_mesh, v) - vertex_point(m_mesh, from));
      int next = best_continuation(v, dir, m_continue_cos);
      if (next < 0) {
        // One weaker edge, where the crease goes on beyond it (its far vertex is on the set): bridged.
        const int bridge = best_continuation(v, dir, 1.0);
        if (bridge >= 0 && m_degree[std::size_t(other_vertex(m_mesh, bridge, v))] > 0) add(bridge);
        return;
      }
      add(next);
      v = other_vertex(m_mesh, next, v);
      if (m_degree[std::size_t(v)] > 1) return;  // met the set again: the gap is bridged
      e = next;
    }
  }

  [[nodiscard]] int crease_edge_at(int v) const {
    for (auto he : m_mesh.voh_range(PanelMesh::VertexHandle(v)))
      if (m_crease[std::size_t(m_mesh.edge_handle(he).idx())]) return m_mesh.edge_handle(he).idx();
    return -1;
  }

  // The edge at v whose dihedral cosine is at most max_cos and that turns least from dir (within the turn bound).
  [[nodiscard]] int best_continuation(int v, const glm::dvec3& dir, double max_cos) const {
    int best = -1;
    double best_dot = m_turn_cos;
    const glm::dvec3 pv = vertex_point(m_mesh, v);
    for (auto he : m_mesh.voh_range(PanelMesh::VertexHandle(v))) {
      const int e = m_mesh.edge_handle(he).idx();
      if (m_crease[std::size_t(e)] || m_cos[std::size_t(e)] > max_cos) continue;
      const glm::dvec3 d = vertex_point(m_mesh, m_mesh.to_vertex_handle(he).idx()) - pv;
      const double l = glm::length(d);
      if (!(l > 0.0)) continue;
      const double c = glm::dot(d / l, dir);
      if (c > best_dot) {
        best_dot = c;
        best = e;
      }
    }
    return best;
  }

  void add(int e) {
    assert(!m_crease[std::size_t(e)]);
    m_crease[std::size_t(e)] = 1;
    const auto h = m_mesh.halfedge_handle(PanelMesh::EdgeHandle(e), 0);
    ++m_degree[std::size_t(m_mesh.from_vertex_handle(h).idx())];
    ++m_degree[std::size_t(m_mesh.to_vertex_handle(h).idx())];
  }

  const PanelMesh& m_mesh;
  const std::vector<double>& m_cos;
  double m_continue_cos, m_turn_cos;
  std::vector<char>& m_crease;
  std::vector<int> m_degree;
};

// Chains of the crease edges that pass straight through junctions: a chain arriving at a vertex with more than
// two crease edges goes on through the unused edge that turns least (at most turn_deg); the other edges start
// chains of their own there (three creases meeting at a polyhedral corner all end; a T keeps its bar). Chains
// start at ends (a vertex with one edge) first, then at junctions, then round loops, in vertex order
// (deterministic). A coarse or remeshed crease that zig-zags, with a side edge at every other vertex, stays one
// long chain instead of falling into pieces between junctions.
class CreaseTracer {
 public:
  CreaseTracer(const PanelMesh& mesh, const EdgeAdjacency& adj, double turn_cos)
      : m_mesh(mesh), m_adj(adj), m_turn_cos(turn_cos), m_used(mesh.n_edges(), 0) {}

  std::vector<Chain> trace() {
    std::vector<int> keys;
    keys.reserve(m_adj.size());
    for (const auto& [v, es] : m_adj) keys.push_back(v);
    std::sort(keys.begin(), keys.end());
    std::vector<Chain> chains;
    for (const bool junctions : {false, true})
      for (int v : keys) {
        const std::size_t degree = m_adj.at(v).size();
        if (junctions ? degree <= 2 : degree != 1) continue;
        for (int e : m_adj.at(v))
          if (!m_used[std::size_t(e)]) chains.push_back(walk(v, e));
      }
    for (int v : keys)
      for (int e : m_adj.at(v))
        if (!m_used[std::size_t(e)]) chains.push_back(walk(v, e));
    return chains;
  }

 private:
  // At junction v, arrived along `from` (unit, towards v): the unused edge turning least, within the bound.
  [[nodiscard]] int straightest(int v, const glm::dvec3& from) const {
    int best = -1;
    double best_cos = m_turn_cos;
    const glm::dvec3 pv = vertex_point(m_mesh, v);
    for (int e : m_adj.at(v)) {
      if (m_used[std::size_t(e)]) continue;
      const glm::dvec3 d = vertex_point(m_mesh, other_vertex(m_mesh, e, v)) - pv;
      const double l = glm::length(d);
      if (!(l > 0.0)) continue;
      const double c = glm::dot(d / l, from);
      if (c > best_cos || (c == best_cos && best >= 0 && e < best)) {
        best_cos = c;
        best = e;
      }
    }
    return best;
  }

  Chain walk(int v, int e) {
    Chain c;
    const int start = v;
    c.vertices.push_back(v);
    c.points.push_back(vertex_point(m_mesh, v));
    while (e >= 0 && !m_used[std::size_t(e)]) {
      m_used[std::size_t(e)] = 1;
      c.edges.push_back(e);
      const int prev = v;
      v = other_vertex(m_mesh, e, v);
      if (v == start) {
        c.closed = m_adj.at(v).size() == 2;  // a loop through a junction is an open chain from it back to it
        if (!c.closed) {
          c.vertices.push_back(v);
          c.points.push_back(vertex_point(m_mesh, v));
        }
        break;
      }
      c.vertices.push_back(v);
      c.points.push_back(vertex_point(m_mesh, v));
      const auto& es = m_adj.at(v);
      const int arrived = e;
      e = -1;
      if (es.size() == 2) {
        e = es[0] == arrived ? es[1] : es[0];
      } else if (es.size() > 2) {
        const glm::dvec3 d = vertex_point(m_mesh, v) - vertex_point(m_mesh, prev);
        if (glm::length(d) > 0.0) e = straightest(v, glm::normalize(d));
      }
    }
    return c;
  }

  const PanelMesh& m_mesh;
  const EdgeAdjacency& m_adj;
  double m_turn_cos;
  std::vector<char> m_used;
};

// Per edge of the adjacency: the total length of the crease network (connected edges) it belongs to, mm.
std::unordered_map<int, double> network_lengths(const PanelMesh& mesh, const EdgeAdjacency& adj) {
  std::unordered_map<int, double> out;
  std::vector<int> keys;
  for (const auto& [v, es] : adj) keys.push_back(v);
  std::sort(keys.begin(), keys.end());
  std::unordered_map<int, char> seen;
  for (int root : keys) {
    if (seen[root]) continue;
    std::vector<int> stack{root}, edges;
    seen[root] = 1;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int e : adj.at(v)) {
        const int w = other_vertex(mesh, e, v);
        if (v < w) edges.push_back(e);  // each edge once
        if (!seen[w]) {
          seen[w] = 1;
          stack.push_back(w);
        }
      }
    }
    double total = 0.0;
    for (int e : edges) total += mesh.calc_edge_length(PanelMesh::EdgeHandle(e));
    for (int e : edges) out[e] = total;
  }
  return out;
}

}  // namespace

bool noisy_scan(const EdgeDihedrals& d, const FeatureOptions& o) {
  if (d.interior == 0) return false;
  const double crease_cos = std::cos(o.crease_angle_deg * kPi / 180.0);
  std::size_t under = 0;  // interior edges bending less than a crease
  for (double c : d.cos) under += c > crease_cos;
  under -= std::min(under, d.cos.size() - d.interior);  // (cos 1: the edges without a dihedral)
  return double(d.flat) < kCadFlatShare * double(d.interior) && 2 * under > d.interior;
}

CreaseEdges crease_edges(const PanelMesh& mesh, const EdgeDihedrals& dihedrals, const FeatureOptions& o, bool noisy) {
  CreaseEdges out;
  const std::size_t ne = mesh.n_edges();
  out.crease.assign(ne, 0);
  out.on = !noisy && o.crease_angle_deg < 180.0;
  if (!out.on) return out;
  const double continue_deg = std::min(o.crease_continue_deg, o.crease_angle_deg);
  const double seed_cos = std::cos(o.crease_angle_deg * kPi / 180.0);
  // (cos 1 marks edges without a dihedral: boundary, non-manifold, next to a dead face.)
  for (std::size_t e = 0; e < ne; ++e) out.crease[e] = dihedrals.cos[e] <= seed_cos;
  Hysteresis(mesh, dihedrals, std::cos(continue_deg * kPi / 180.0), std::cos(o.crease_turn_deg * kPi / 180.0),
             out.crease)
      .grow();
  return out;
}

std::vector<RawCurve> crease_curves(const PanelMesh& mesh, const CreaseEdges& creases, const FeatureOptions& o) {
  EdgeAdjacency adj;
  for (auto e : mesh.edges()) {
    if (!creases.crease[std::size_t(e.idx())]) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    adj[mesh.from_vertex_handle(h).idx()].push_back(e.idx());
    adj[mesh.to_vertex_handle(h).idx()].push_back(e.idx());
  }
  prune_spurs(mesh, adj, o.min_length_mm);
  for (auto it = adj.begin(); it != adj.end();) it = it->second.empty() ? adj.erase(it) : std::next(it);
  const auto network = network_lengths(mesh, adj);
  std::vector<RawCurve> out;
  for (auto& chain : CreaseTracer(mesh, adj, std::cos(o.crease_turn_deg * kPi / 180.0)).trace()) {
    RawCurve c{chain.points, chain.closed, FeatureCurveType::sharp, 0.0};
    c.exact = true;
    c.network_mm = network.at(chain.edges.front());
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace tapeline::geometry::feature_steps
