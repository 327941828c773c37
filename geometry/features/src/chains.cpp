// Chains of mesh edges (see chains.hpp).
#include "chains.hpp"

#include "feature_common.hpp"

#include <algorithm>
#include <cmath>

namespace tapeline::geometry::feature_steps {

double polyline_length(const std::vector<glm::dvec3>& p, bool closed) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) l += glm::length(p[i] - p[i - 1]);
  if (closed && p.size() > 2) l += glm::length(p.front() - p.back());
  return l;
}

Chain resample_chain(const Chain& c, double spacing) {
  Chain out;
  out.closed = c.closed;
  out.outline = c.outline;
  std::vector<glm::dvec3> pts = c.points;
  std::vector<std::size_t> src(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) src[i] = i;
  if (c.closed && !pts.empty()) {
    pts.push_back(pts.front());
    src.push_back(0);
  }
  if (pts.size() < 2) return c;
  std::vector<double> s(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) s[i] = s[i - 1] + glm::length(pts[i] - pts[i - 1]);
  const double total = s.back();
  const std::size_t n = std::max<std::size_t>(2, std::size_t(std::ceil(total / spacing)) + 1);
  std::size_t j = 1;
  for (std::size_t k = 0; k < n; ++k) {
    if (c.closed && k == n - 1) break;  // no repeated point
    const double t = total * double(k) / double(n - 1);
    while (j + 1 < pts.size() && s[j] < t) ++j;
    const double span = s[j] - s[j - 1];
    const double w = span > 0 ? std::clamp((t - s[j - 1]) / span, 0.0, 1.0) : 0.0;
    out.points.push_back(glm::mix(pts[j - 1], pts[j], w));
    const std::size_t a = src[w < 0.5 ? j - 1 : j];
    if (!c.into_curved.empty()) {
      out.into_curved.push_back(c.into_curved[a]);
      out.normal.push_back(c.normal[a]);
    }
  }
  return out;
}

std::vector<Chain> trace_chains(const PanelMesh& mesh, EdgeAdjacency& adj) {
  std::vector<Chain> chains;
  std::vector<char> used(mesh.n_edges(), 0);
  auto other = [&](int e, int v) {
    const auto h = mesh.halfedge_handle(PanelMesh::EdgeHandle(e), 0);
    const int a = mesh.from_vertex_handle(h).idx();
    return a == v ? mesh.to_vertex_handle(h).idx() : a;
  };
  auto walk = [&](int v, int e) {
    Chain c;
    const int start = v;
    c.vertices.push_back(v);
    c.points.push_back(g(mesh.point(PanelMesh::VertexHandle(v))));
    while (e >= 0 && !used[std::size_t(e)]) {
      used[std::size_t(e)] = 1;
      c.edges.push_back(e);
      v = other(e, v);
      if (v == start) {
        c.closed = true;
        break;
      }
      c.vertices.push_back(v);
      c.points.push_back(g(mesh.point(PanelMesh::VertexHandle(v))));
      const auto& es = adj[v];
      e = -1;
      if (es.size() == 2)
        for (int x : es)
          if (!used[std::size_t(x)]) e = x;
    }
    return c;
  };
  // Deterministic order: sorted vertex ids.
  std::vector<int> keys;
  keys.reserve(adj.size());
  for (const auto& [v, es] : adj) keys.push_back(v);
  std::sort(keys.begin(), keys.end());
  for (int v : keys)
    if (adj[v].size() != 2)
      for (int e : adj[v])
        if (!used[std::size_t(e)]) chains.push_back(walk(v, e));
  for (int v : keys)
    for (int e : adj[v])
      if (!used[std::size_t(e)]) chains.push_back(walk(v, e));
  return chains;
}

void prune_spurs(const PanelMesh& mesh, EdgeAdjacency& adj, double max_length_mm) {
  auto other = [&](int e, int v) {
    const auto h = mesh.halfedge_handle(PanelMesh::EdgeHandle(e), 0);
    const int a = mesh.from_vertex_handle(h).idx();
    return a == v ? mesh.to_vertex_handle(h).idx() : a;
  };
  auto length = [&](int e) { return mesh.calc_edge_length(PanelMesh::EdgeHandle(e)); };
  auto erase = [&](int v, int e) {
    auto& es = adj[v];
    es.erase(std::remove(es.begin(), es.end(), e), es.end());
  };
  std::vector<int> keys;
  for (int pass = 0; pass < 8; ++pass) {
    keys.clear();
    for (const auto& [v, es] : adj)
      if (es.size() == 1) keys.push_back(v);
    std::sort(keys.begin(), keys.end());
    bool removed = false;
    std::vector<int> path;
    for (int start : keys) {
      if (adj[start].size() != 1) continue;
      path.clear();
      int v = start, e = adj[start][0];
      double l = 0.0;
      bool junction = false;
      while (l < max_length_mm) {
        path.push_back(e);
        l += length(e);
        v = other(e, v);
        const auto& es = adj[v];
        if (es.size() != 2) {
          junction = es.size() > 2;
          break;
        }
        e = es[0] == e ? es[1] : es[0];
        if (v == start) break;
      }
      if (!junction || l >= max_length_mm) continue;
      int w = start;
      for (int pe : path) {
        const int x = other(pe, w);
        erase(w, pe);
        erase(x, pe);
        w = x;
      }
      removed = true;
    }
    if (!removed) break;
  }
}

glm::dvec3 chain_tangent(const std::vector<glm::dvec3>& points, bool closed, std::size_t i, double span_mm,
                         const glm::dvec3& edge_direction) {
  // Walk back and ahead along the chain (round a closed one, at most half of it each way).
  const std::size_t np = points.size();
  auto walk = [&](bool ahead) {
    std::size_t at = i;
    double travelled = 0.0;
    for (std::size_t steps = 0; travelled < span_mm && steps < (closed ? np / 2 : np); ++steps) {
      std::size_t next = at;
      if (closed)
        next = ahead ? (at + 1) % np : (at + np - 1) % np;
      else if (ahead ? at + 1 < np : at > 0)
        next = ahead ? at + 1 : at - 1;
      if (next == at) break;
      travelled += glm::length(points[next] - points[at]);
      at = next;
    }
    return points[at];
  };
  glm::dvec3 t = walk(true) - walk(false);
  t = glm::length(t) > 1e-9 ? glm::normalize(t) : edge_direction;
  if (glm::dot(t, edge_direction) < 0) t = -t;
  return t;
}

}  // namespace tapeline::geometry::feature_steps
