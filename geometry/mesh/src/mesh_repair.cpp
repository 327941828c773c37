// Soup analysis and repair (see mesh_repair.hpp).
#include "mesh_repair.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <numeric>
#include <set>
#include <unordered_map>
#include <unordered_set>

namespace tapeline::geometry::mesh_steps {

namespace {

// A triangle whose area is below this fraction of the squared bounding-box diagonal counts as degenerate
// (double precision cannot tell its orientation apart from noise).
constexpr double kDegenerateAreaRelative = 1e-16;

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

inline uint64_t edge_key(uint32_t a, uint32_t b) { return (uint64_t(std::min(a, b)) << 32) | std::max(a, b); }

struct PositionHash {
  size_t operator()(const glm::dvec3& p) const {
    uint64_t h = 1469598103934665603ull;
    for (double d : {p.x, p.y, p.z}) {
      if (d == 0.0) d = 0.0;  // +0 and -0 are the same position
      uint64_t bits;
      std::memcpy(&bits, &d, 8);
      h = (h ^ bits) * 1099511628211ull;
    }
    return size_t(h);
  }
};

double tri_area(const std::vector<glm::dvec3>& p, const std::array<uint32_t, 3>& t) {
  return 0.5 * glm::length(glm::cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]));
}

// Counts the soup's defects into `r` (before any repair).
}  // namespace

void analyze_soup(const TriangleSoup& s, MeshReport& r) {
  const size_t nv = s.points.size(), nf = s.triangles.size();
  for (const auto& p : s.points)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) ++r.nonfinite_vertices;
  {
    std::unordered_set<glm::dvec3, PositionHash> seen;
    seen.reserve(nv);
    for (const auto& p : s.points)
      if (!seen.insert(p).second) ++r.duplicate_vertices;
  }
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const auto& p : s.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  const double diag2 = nv ? glm::dot(hi - lo, hi - lo) : 0.0;
  std::vector<uint8_t> used(nv, 0);
  {
    std::vector<std::array<uint32_t, 3>> sorted(nf);
    for (size_t i = 0; i < nf; ++i) {
      auto t = s.triangles[i];
      for (auto v : t) used[v] = 1;
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || tri_area(s.points, t) <= kDegenerateAreaRelative * diag2 ||
          !std::isfinite(tri_area(s.points, t)))
        ++r.degenerate_faces;
      std::sort(t.begin(), t.end());
      sorted[i] = t;
    }
    std::sort(sorted.begin(), sorted.end());
    for (size_t i = 1; i < nf; ++i)
      if (sorted[i] == sorted[i - 1]) ++r.duplicate_faces;
  }
  r.unreferenced_vertices = size_t(std::count(used.begin(), used.end(), uint8_t{0}));
}

// The expensive part: edge use counts, orientation agreement, vertex fans. Needed only when OpenMesh refused
// a face (a clean manifold mesh cannot have any of these) or before a repair.
void analyze_soup_edges(const TriangleSoup& s, MeshReport& r) {
  const size_t nv = s.points.size(), nf = s.triangles.size();
  // Edges: (key, +1 if a<b direction, face) sorted; groups give use counts and orientation agreement.
  struct E {
    uint64_t key;
    uint32_t face;
    int8_t dir;
  };
  std::vector<E> edges;
  edges.reserve(nf * 3);
  for (uint32_t f = 0; f < nf; ++f) {
    const auto& t = s.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (a == b) continue;
      edges.push_back({edge_key(a, b), f, int8_t(a < b ? 1 : -1)});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const E& x, const E& y) { return x.key < y.key; });
  std::vector<uint8_t> nonmanifold_vertex_flag(nv, 0);
  // Vertex fans: faces around a vertex joined through its manifold edges.
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    const size_t uses = j - i;
    if (uses > 2) {
      ++r.non_manifold_edges;
    } else if (uses == 2) {
      if (edges[i].dir == edges[i + 1].dir) ++r.inconsistent_edges;
    }
    i = j;
  }
  // A vertex is non-manifold when its incident faces split into more than one fan. Corners (face, vertex)
  // are joined across every edge used by exactly two faces; a vertex whose corners end in more than one
  // set is non-manifold. One union-find over 3·faces corners.
  UnionFind corners(nf * 3);
  auto corner_of = [&](uint32_t f, uint32_t v) {
    const auto& t = s.triangles[f];
    return uint32_t(f * 3 + (t[0] == v ? 0u : t[1] == v ? 1u : 2u));
  };
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    if (j - i == 2) {
      const uint32_t a = uint32_t(edges[i].key >> 32), b = uint32_t(edges[i].key & 0xffffffffu);
      const uint32_t f1 = edges[i].face, f2 = edges[i + 1].face;
      corners.unite(corner_of(f1, a), corner_of(f2, a));
      corners.unite(corner_of(f1, b), corner_of(f2, b));
    }
    i = j;
  }
  std::vector<uint32_t> first_root(nv, UINT32_MAX);
  for (uint32_t f = 0; f < nf; ++f)
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t v = s.triangles[f][k];
      if (k > 0 && s.triangles[f][k - 1] == v) continue;  // repeated corner (degenerate face)
      const uint32_t root = corners.find(f * 3 + k);
      if (first_root[v] == UINT32_MAX)
        first_root[v] = root;
      else if (first_root[v] != root)
        nonmanifold_vertex_flag[v] = 1;
    }
  r.non_manifold_vertices =
      size_t(std::count(nonmanifold_vertex_flag.begin(), nonmanifold_vertex_flag.end(), uint8_t{1}));
}

// Safe repairs, in order; each appends a line to r.repairs when it changed something.
void repair_soup(TriangleSoup& s, const LoadOptions& opt, MeshReport& r) {
  const size_t nv = s.points.size();
  auto finite = [](const glm::dvec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); };
  // 1. Drop faces touching non-finite vertices.
  {
    const size_t before = s.triangles.size();
    std::erase_if(s.triangles, [&](const auto& t) {
      return !finite(s.points[t[0]]) || !finite(s.points[t[1]]) || !finite(s.points[t[2]]);
    });
    if (before != s.triangles.size())
      r.repairs.push_back("dropped " + std::to_string(before - s.triangles.size()) +
                          " faces touching NaN/Inf vertices");
  }
  // 2. Weld vertices within the tolerance (grid hashing, 27 neighbour cells).
  {
    const double h = std::max(opt.weld_tolerance_mm, 1e-300);
    std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
    // Cells beyond ±2^62 (coordinates ~1e28 at the default tolerance) share the outermost ones, so the cast and the
    // ±1 neighbour steps stay within int64; the distance test below still decides every weld.
    constexpr double kMaxCell = 4611686018427387904.0;  // 2^62
    auto cell = [&](const glm::dvec3& p) {
      return glm::i64vec3(glm::clamp(glm::floor(p / h), glm::dvec3(-kMaxCell), glm::dvec3(kMaxCell)));
    };
    auto key = [](glm::i64vec3 c) {
      return (uint64_t(c.x) * 73856093ull) ^ (uint64_t(c.y) * 19349663ull) ^ (uint64_t(c.z) * 83492791ull);
    };
    std::vector<uint32_t> rep(nv);
    size_t welded = 0;
    for (uint32_t i = 0; i < nv; ++i) {
      rep[i] = i;
      const auto& p = s.points[i];
      if (!finite(p)) continue;
      const auto c = cell(p);
      bool found = false;
      for (int dx = -1; dx <= 1 && !found; ++dx)
        for (int dy = -1; dy <= 1 && !found; ++dy)
          for (int dz = -1; dz <= 1 && !found; ++dz) {
            auto it = grid.find(key(c + glm::i64vec3(dx, dy, dz)));
            if (it == grid.end()) continue;
            for (uint32_t j : it->second)
              if (glm::length(s.points[j] - p) <= opt.weld_tolerance_mm) {
                rep[i] = j;
                found = true;
                break;
              }
          }
      if (found)
        ++welded;
      else
        grid[key(c)].push_back(i);
    }
    if (welded) {
      for (auto& t : s.triangles)
        for (auto& v : t) v = rep[v];
      r.repairs.push_back("welded " + std::to_string(welded) + " vertices within " +
                          std::to_string(opt.weld_tolerance_mm) + " mm");
    }
  }
  // 3. Drop degenerate faces (repeated corner after welding, zero area).
  {
    glm::dvec3 lo(1e300), hi(-1e300);
    for (const auto& p : s.points)
      if (finite(p)) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
    const double diag2 = glm::dot(hi - lo, hi - lo);
    const size_t before = s.triangles.size();
    std::erase_if(s.triangles, [&](const auto& t) {
      return t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || tri_area(s.points, t) <= kDegenerateAreaRelative * diag2;
    });
    if (before != s.triangles.size())
      r.repairs.push_back("dropped " + std::to_string(before - s.triangles.size()) + " degenerate faces");
  }
  // 4. Drop duplicate faces (same three vertices, any order), keeping the first.
  {
    std::vector<std::array<uint32_t, 3>> kept;
    kept.reserve(s.triangles.size());
    std::set<std::array<uint32_t, 3>> exact;
    for (const auto& t : s.triangles) {
      auto k = t;
      std::sort(k.begin(), k.end());
      if (exact.insert(k).second) kept.push_back(t);
    }
    if (kept.size() != s.triangles.size())
      r.repairs.push_back("dropped " + std::to_string(s.triangles.size() - kept.size()) + " duplicate faces");
    s.triangles = std::move(kept);
  }
  // 5. Consistent orientation: breadth-first over manifold edges, flipping neighbours that disagree.
  {
    const size_t nf = s.triangles.size();
    struct E {
      uint64_t key;
      uint32_t face;
    };
    std::vector<E> edges;
    edges.reserve(nf * 3);
    for (uint32_t f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k)
        edges.push_back({edge_key(s.triangles[f][size_t(k)], s.triangles[f][size_t((k + 1) % 3)]), f});
    std::sort(edges.begin(), edges.end(),
              [](const E& a, const E& b) { return a.key < b.key || (a.key == b.key && a.face < b.face); });
    std::vector<std::vector<uint32_t>> adj(nf);
    for (size_t i = 0; i < edges.size();) {
      size_t j = i;
      while (j < edges.size() && edges[j].key == edges[i].key) ++j;
      if (j - i == 2) {
        adj[edges[i].face].push_back(edges[i + 1].face);
        adj[edges[i + 1].face].push_back(edges[i].face);
      }
      i = j;
    }
    auto has_directed = [&](const std::array<uint32_t, 3>& t, uint32_t a, uint32_t b) {
      for (int k = 0; k < 3; ++k)
        if (t[size_t(k)] == a && t[size_t((k + 1) % 3)] == b) return true;
      return false;
    };
    std::vector<uint8_t> seen(nf, 0);
    size_t flipped = 0;
    std::vector<uint32_t> queue;
    for (uint32_t seed = 0; seed < nf; ++seed) {
      if (seen[seed]) continue;
      seen[seed] = 1;
      queue.assign(1, seed);
      for (size_t qi = 0; qi < queue.size(); ++qi) {
        const uint32_t f = queue[qi];
        const auto& t = s.triangles[f];
        for (uint32_t g : adj[f]) {
          if (seen[g]) continue;
          seen[g] = 1;
          // Shared edge must run opposite ways in f and g.
          auto& u = s.triangles[g];
          bool agree = true;
          for (int k = 0; k < 3; ++k) {
            const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
            if (has_directed(u, a, b)) agree = false;
          }
          if (!agree) {
            std::swap(u[1], u[2]);
            ++flipped;
          }
          queue.push_back(g);
        }
      }
    }
    if (flipped) r.repairs.push_back("flipped " + std::to_string(flipped) + " faces to make orientation consistent");
  }
}

namespace {

// Interior edges whose two faces are bent back onto each other by more than kFoldDeg; the first one's midpoint.
struct Folds {
  size_t edges = 0;
  glm::dvec3 first{0.0};
};
Folds find_folds(const PanelMesh& mesh) {
  Folds out;
  const double fold_cos = std::cos(kFoldDeg * std::numbers::pi / 180.0);
  // The face normals update_normals left (unit, double); zero where one is not (a degenerate face folds nothing:
  // its zero normal's dot is 0, never below fold_cos).
  auto normal = [&](PanelMesh::FaceHandle f) {
    const auto& m = mesh.normal(f);
    const glm::dvec3 n(m[0], m[1], m[2]);
    const double l = glm::length(n);
    return std::isfinite(l) && std::abs(l - 1.0) < 1e-6 ? n : glm::dvec3(0.0);
  };
  for (auto e : mesh.edges()) {
    const auto h = mesh.halfedge_handle(e, 0);
    const auto f0 = mesh.face_handle(h), f1 = mesh.opposite_face_handle(h);
    if (!f0.is_valid() || !f1.is_valid()) continue;
    if (glm::dot(normal(f0), normal(f1)) >= fold_cos) continue;
    if (out.edges++ == 0) {
      const auto a = mesh.point(mesh.from_vertex_handle(h)), b = mesh.point(mesh.to_vertex_handle(h));
      out.first = 0.5 * glm::dvec3(a[0] + b[0], a[1] + b[1], a[2] + b[2]);
    }
  }
  return out;
}

}  // namespace

void finish_report(const PanelMesh& mesh, MeshReport& r) {
  r.vertices = mesh.n_vertices();
  r.faces = mesh.n_faces();
  UnionFind uf(mesh.n_faces());
  for (auto e : mesh.edges()) {
    auto h = mesh.halfedge_handle(e, 0);
    auto f0 = mesh.face_handle(h), f1 = mesh.face_handle(mesh.opposite_halfedge_handle(h));
    if (f0.is_valid() && f1.is_valid()) uf.unite(uint32_t(f0.idx()), uint32_t(f1.idx()));
  }
  size_t comps = 0;
  for (uint32_t f = 0; f < mesh.n_faces(); ++f)
    if (uf.find(f) == f) ++comps;
  r.components = comps;
  std::vector<uint8_t> seen(mesh.n_halfedges(), 0);
  size_t loops = 0;
  for (auto h : mesh.halfedges()) {
    if (!mesh.is_boundary(h) || seen[size_t(h.idx())]) continue;
    ++loops;
    auto c = h;
    size_t guard = 0;
    do {
      seen[size_t(c.idx())] = 1;
      c = mesh.next_halfedge_handle(c);
    } while (c != h && ++guard < mesh.n_halfedges());
  }
  r.boundary_loops = loops;
  r.area_mm2 = surface_area(mesh);
  r.bounds = bounding_box(mesh);
  if (r.non_manifold_edges)
    r.warnings.push_back(std::to_string(r.non_manifold_edges) + " non-manifold edges (used by more than two faces)");
  if (r.non_manifold_vertices) r.warnings.push_back(std::to_string(r.non_manifold_vertices) + " non-manifold vertices");
  if (r.faces_on_duplicated_vertices)
    r.warnings.push_back(std::to_string(r.faces_on_duplicated_vertices) +
                         " faces could not join their neighbours and were attached on duplicated vertices");
  if (r.degenerate_faces)
    r.warnings.push_back(std::to_string(r.degenerate_faces) + " degenerate faces (repeated corner or zero area)");
  if (r.duplicate_faces) r.warnings.push_back(std::to_string(r.duplicate_faces) + " duplicate faces");
  if (r.duplicate_vertices) r.warnings.push_back(std::to_string(r.duplicate_vertices) + " duplicate vertices");
  if (r.inconsistent_edges)
    r.warnings.push_back(std::to_string(r.inconsistent_edges) + " edges with inconsistent orientation");
  if (r.missing_vertex_faces)
    r.warnings.push_back(std::to_string(r.missing_vertex_faces) + " faces named missing vertices and were dropped");
  if (r.unreferenced_vertices)
    r.warnings.push_back(std::to_string(r.unreferenced_vertices) + " vertices are used by no face");
  if (r.nonfinite_vertices)
    r.warnings.push_back(std::to_string(r.nonfinite_vertices) + " vertices have NaN/Inf coordinates");
  const Folds folds = find_folds(mesh);
  r.folded_edges = folds.edges;
  if (folds.edges) {
    char at[96];
    std::snprintf(at, sizeof at, "(%.3f, %.3f, %.3f) mm", folds.first.x, folds.first.y, folds.first.z);
    r.warnings.push_back(
        std::to_string(folds.edges) + " folded edges (their two faces bent back onto each other by over " +
        std::to_string(int(kFoldDeg)) + " degrees: a face flipped over onto its neighbour), the first at " + at);
  }
}

}  // namespace tapeline::geometry::mesh_steps
