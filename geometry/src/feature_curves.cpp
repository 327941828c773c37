// Feature-curve extraction, import and projection (see the header for the method).
#include "tapeline/geometry/feature_curves.hpp"

#include "format.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <thread>
#include <unordered_map>

namespace tapeline::geometry {

using detail::fmt;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// A ramp turning less than this is no feature (flat noise the smoothing let through).
constexpr double kMinTurnRad = 5.0 * kPi / 180.0;
// Scan path: curvature below this many times the averaged normals' median roughness is noise.
constexpr double kNoiseFloorFactor = 3.0;
// Scan path: the cross-section is redone across the feature's axis when the border's direction is off it
// by more than this (a degree or two changes little; zig-zag borders are off by 10-30°).
constexpr double kSectionTiltDeg = 2.0;
// Scan path: ramps narrower than this many sharp widths (or median edges, whichever is more) are checked
// for a crease by the position fit (a crease smears over about one face).
constexpr double kCreaseCheckFactor = 3.0;
// Scan path: a narrow ramp is a fillet only when the arc fits its section significantly better than a sharp
// corner: F statistic above this (F(1, n) at 99%: 6.6). Noise lets a crease's fit choose a radius of a
// millimetre or two at 2 mm edges.
constexpr double kArcSignificance = 6.6;
// Scan path: an arc no longer than this many of the local faces' longest edges cannot be told from a crease
// bevelled by the faces that straddle it.
constexpr double kBevelEdges = 2.0;
// Scan path: a fillet found across a flat from a far boundary is a new one when it starts at least this far
// from it, mm (nearer, it is the far boundary found again).
constexpr double kPlateauMinMm = 1.0;
// Scan path: border points (and faces, for the normal averaging) handed to a thread at a time.
constexpr std::size_t kRefineBlock = 64;
constexpr std::size_t kFaceBlock = 4096;
// Exact path: a vertex "turns across" an edge when that is at least this share of its largest turn (a
// fillet's rung edges see the fillet's gentle along-turn at their ends, not the tight across-turn).
constexpr double kAcrossShare = std::numbers::sqrt2 / 2;
// Exact path: a face is flat beside itself when the dihedral to a neighbour is under this share of
// bend_angle_deg (a straight wall's rung: exactly 0; a rounded corner's cone facets kink by ~bend or more).
constexpr double kFlatBesideFraction = 0.1;
// Exact path: a boundary edge's own vertices need only this share of bend_angle_deg. A vertex on a fillet's
// tangent line sees half the turn of the first strip's face (its other faces are flat), while the edge
// along it kinks by that whole turn: at half the angle both tests pass together (at the full angle, strips
// turning 1-2 degrees put the boundary one strip row into the fillet: 0.45 mm on the R 25 fillet at 4M
// faces). The sides are still told apart at the full angle.
constexpr double kTangentVertexShare = 0.5;
// Interior edges sampled (evenly) for the reported median dihedral angle.
constexpr std::size_t kMedianSample = 4096;

glm::dvec3 g(const OpenMesh::Vec3d& p) { return {p[0], p[1], p[2]}; }

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
glm::dvec3 closest_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Work over [0, n) in blocks of `block` items on up to `threads` threads (0: the hardware's), the caller's
// included: f(worker, begin, end), worker < worker_count(...), so that callers can keep per-worker
// storage. Which worker does a block is unspecified; results must not depend on it. f must not throw.
std::size_t worker_count(std::size_t n, int threads, std::size_t block) {
  const std::size_t want = threads > 0 ? std::size_t(threads) : std::max(1u, std::thread::hardware_concurrency());
  return std::max<std::size_t>(1, std::min(want, (n + block - 1) / block));
}
template <typename F>
void parallel_blocks(std::size_t n, int threads, std::size_t block, F&& f) {
  const std::size_t workers = worker_count(n, threads, block);
  std::atomic<std::size_t> next{0};
  auto work = [&](std::size_t worker) {
    for (;;) {
      const std::size_t b = next.fetch_add(block);
      if (b >= n) return;
      f(worker, b, std::min(n, b + block));
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
}

// Uniform 3-D grid of items with bounding boxes.
struct Grid3 {
  glm::dvec3 lo{0.0};
  double cell = 1.0;
  int nx = 1, ny = 1, nz = 1;
  std::vector<uint32_t> start, items;
  [[nodiscard]] int ix(double v, double o) const { return int(std::floor((v - o) / cell)); }
  [[nodiscard]] glm::ivec3 at(const glm::dvec3& p) const {
    return {std::clamp(ix(p.x, lo.x), 0, nx - 1), std::clamp(ix(p.y, lo.y), 0, ny - 1), std::clamp(ix(p.z, lo.z), 0, nz - 1)};
  }
  [[nodiscard]] std::size_t id(int x, int y, int z) const { return (std::size_t(z) * std::size_t(ny) + std::size_t(y)) * std::size_t(nx) + std::size_t(x); }
  template <typename Box>
  void build(std::size_t n, const glm::dvec3& bmin, const glm::dvec3& bmax, double c, Box&& box) {
    lo = bmin;
    const glm::dvec3 ext = bmax - bmin;
    // At most ~2M cells.
    cell = std::max({c, std::cbrt(std::max(ext.x * ext.y * ext.z, 1e-9) / 2e6), 1e-9});
    nx = std::max(1, int(ext.x / cell) + 1);
    ny = std::max(1, int(ext.y / cell) + 1);
    nz = std::max(1, int(ext.z / cell) + 1);
    start.assign(std::size_t(nx) * std::size_t(ny) * std::size_t(nz) + 1, 0);
    auto each = [&](std::size_t i, auto&& f) {
      glm::dvec3 a, b;
      box(i, a, b);
      const glm::ivec3 ca = at(a), cb = at(b);
      for (int z = ca.z; z <= cb.z; ++z)
        for (int y = ca.y; y <= cb.y; ++y)
          for (int x = ca.x; x <= cb.x; ++x) f(id(x, y, z));
    };
    for (std::size_t i = 0; i < n; ++i) each(i, [&](std::size_t k) { ++start[k + 1]; });
    for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
    items.resize(start.back());
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) each(i, [&](std::size_t k) { items[fill[k]++] = uint32_t(i); });
  }
};

}  // namespace

const char* to_string(FeatureCurveType t) {
  switch (t) {
    case FeatureCurveType::sharp: return "sharp";
    case FeatureCurveType::fillet_boundary: return "fillet_boundary";
    case FeatureCurveType::outline: return "outline";
    case FeatureCurveType::imported: return "imported";
  }
  return "?";
}

// ---- closest point --------------------------------------------------------------------------------------
struct ClosestPointIndex::Impl {
  std::vector<std::array<glm::dvec3, 3>> tris;
  std::vector<int> face_ids;
  Grid3 grid;
};

ClosestPointIndex::ClosestPointIndex(const PanelMesh& mesh) : m_impl(std::make_unique<Impl>()) {
  glm::dvec3 lo(kInf), hi(-kInf);
  double edge_sum = 0.0;
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted()) continue;
    std::array<glm::dvec3, 3> t;
    int k = 0;
    for (auto v : mesh.fv_range(f)) t[std::size_t(k++)] = g(mesh.point(v));
    for (const auto& p : t) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    edge_sum += glm::length(t[1] - t[0]);
    m_impl->tris.push_back(t);
    m_impl->face_ids.push_back(f.idx());
  }
  if (m_impl->tris.empty()) return;
  const double mean_edge = edge_sum / double(m_impl->tris.size());
  m_impl->grid.build(m_impl->tris.size(), lo, hi, std::max(2.0 * mean_edge, 1e-6), [&](std::size_t i, glm::dvec3& a, glm::dvec3& b) {
    const auto& t = m_impl->tris[i];
    a = glm::min(glm::min(t[0], t[1]), t[2]);
    b = glm::max(glm::max(t[0], t[1]), t[2]);
  });
}
ClosestPointIndex::~ClosestPointIndex() = default;
ClosestPointIndex::ClosestPointIndex(ClosestPointIndex&&) noexcept = default;
ClosestPointIndex& ClosestPointIndex::operator=(ClosestPointIndex&&) noexcept = default;

ClosestPointIndex::Hit ClosestPointIndex::closest(const glm::dvec3& p) const {
  Hit best{.point = p, .distance_mm = kInf, .face = -1};
  const auto& gr = m_impl->grid;
  if (m_impl->tris.empty()) return best;
  const glm::ivec3 c = gr.at(p);
  // Distance from p to the grid box (p may be outside).
  const glm::dvec3 hi = gr.lo + gr.cell * glm::dvec3(double(gr.nx), double(gr.ny), double(gr.nz));
  const double outside = glm::length(glm::max(glm::dvec3(0.0), glm::max(gr.lo - p, p - hi)));
  const int max_ring = std::max({gr.nx, gr.ny, gr.nz});
  for (int r = 0; r <= max_ring; ++r) {
    for (int z = c.z - r; z <= c.z + r; ++z) {
      if (z < 0 || z >= gr.nz) continue;
      for (int y = c.y - r; y <= c.y + r; ++y) {
        if (y < 0 || y >= gr.ny) continue;
        for (int x = c.x - r; x <= c.x + r; ++x) {
          if (x < 0 || x >= gr.nx) continue;
          if (std::max({std::abs(x - c.x), std::abs(y - c.y), std::abs(z - c.z)}) != r) continue;
          const std::size_t k = gr.id(x, y, z);
          for (auto i = gr.start[k]; i < gr.start[k + 1]; ++i) {
            const auto& t = m_impl->tris[gr.items[i]];
            const glm::dvec3 q = closest_on_triangle(p, t[0], t[1], t[2]);
            const double d = glm::length(q - p);
            if (d < best.distance_mm) best = {.point = q, .distance_mm = d, .face = m_impl->face_ids[gr.items[i]]};
          }
        }
      }
    }
    // Everything not yet visited lies in cells at least r + 1 rings out: at least r cells (plus the gap to
    // the grid when p is outside it) away.
    if (best.distance_mm <= double(r) * gr.cell + outside) break;
  }
  return best;
}

// ---- extraction -----------------------------------------------------------------------------------------
namespace {

struct Chain {
  std::vector<int> vertices;             // mesh vertices along the chain
  std::vector<int> edges;                // edges[i] joins vertices[i] and vertices[i + 1] (closed: last joins to first)
  std::vector<glm::dvec3> points;
  std::vector<glm::dvec3> into_curved;  // per point: unit direction from the flat side into the curved side
  std::vector<glm::dvec3> normal;       // per point: the flat side's surface normal
  bool closed = false;
  bool outline = false;
};

double polyline_length(const std::vector<glm::dvec3>& p, bool closed) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) l += glm::length(p[i] - p[i - 1]);
  if (closed && p.size() > 2) l += glm::length(p.front() - p.back());
  return l;
}

// Even re-sampling of a 3-D polyline (closed: around the loop), keeping per-point attributes by nearest.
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


// Chains of edges through vertices (adjacency: vertex -> its chain edges), split where a vertex has a
// number of chain edges other than two (ends and junctions); the rest are closed loops.
std::vector<Chain> trace_chains(const PanelMesh& mesh, std::unordered_map<int, std::vector<int>>& adj) {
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

// Spurs: a branch that leaves a junction and ends within max_length_mm would become a fragment shorter than
// min_length once chains split at the junction, and would split the curve it hangs off for nothing. They are
// removed (repeatedly: removing one can turn a junction into a plain point of a longer spur). Isolated
// chains are left for the length filter.
void prune_spurs(const PanelMesh& mesh, std::unordered_map<int, std::vector<int>>& adj, double max_length_mm) {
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

// Cross-section fit in positions: the section's points (s across the border, h along the flat side's
// normal, w weight) are fitted by line – circular arc – line, tangent-continuous (a fillet of radius r
// between two flat sides; r = 0 is a crease). Normals, being derivatives of noisy positions, place the
// breakpoints to about a face width; the positions place them to a fraction of the noise. Started from the
// normal profile's breakpoints e1 < e2 (the ramp). Lines are total-least-squares fits of the points
// before T1 and after T2 within `reach` of them; r minimises the summed squared distances over the window
// (coarse scan, then golden section), and the lines are refitted with the new tangent points.
struct SectionFit {
  bool ok = false;
  glm::dvec2 t1{0.0}, t2{0.0}, corner{0.0};  // tangent points and the lines' intersection, (s, h) mm
  double radius = 0.0;                        // mm
  double turn = 0.0;                          // angle between the lines, rad
  double corner_gain = 0.0;                   // F statistic of the arc over a sharp corner (r = 0): the drop
                                              //   in squared residuals per the residual variance; small when
                                              //   the arc explains the section no better than the corner
};

SectionFit fit_section(const std::vector<glm::dvec3>& pts, double e1, double e2, double reach) {
  SectionFit out;
  struct Line {
    glm::dvec2 c{0.0}, d{1.0, 0.0};
    bool ok = false;
  };
  auto fit_line = [&](auto&& take) {
    Line l;
    double w = 0, sx = 0, sy = 0;
    int n = 0;
    double lo = kInf, hi = -kInf;
    for (const auto& q : pts)
      if (take(q)) {
        w += q.z;
        sx += q.z * q.x;
        sy += q.z * q.y;
        ++n;
      }
    if (n < 4 || !(w > 0)) return l;
    l.c = {sx / w, sy / w};
    double cxx = 0, cxy = 0, cyy = 0;
    for (const auto& q : pts)
      if (take(q)) {
        const double dx = q.x - l.c.x, dy = q.y - l.c.y;
        cxx += q.z * dx * dx;
        cxy += q.z * dx * dy;
        cyy += q.z * dy * dy;
      }
    const double ang = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
    l.d = {std::cos(ang), std::sin(ang)};
    for (const auto& q : pts)
      if (take(q)) {
        const double a = glm::dot(glm::dvec2(q.x, q.y) - l.c, l.d);
        lo = std::min(lo, a);
        hi = std::max(hi, a);
      }
    l.ok = hi - lo >= 0.25 * reach;
    return l;
  };
  glm::dvec2 T1(e1, 0.0), T2(e2, 0.0);
  glm::dvec2 d2_prev(0.0);
  bool have_t2_dir = false;
  for (int iter = 0; iter < 3; ++iter) {
    const glm::dvec2 t1 = T1, t2 = T2, d2p = d2_prev;
    const bool use_dir = have_t2_dir;
    const Line L1 = fit_line([&](const glm::dvec3& q) { return q.x <= t1.x && q.x >= t1.x - reach; });
    const Line L2 = fit_line([&](const glm::dvec3& q) {
      if (!use_dir) return q.x >= t2.x && q.x <= t2.x + reach;
      const double a = glm::dot(glm::dvec2(q.x, q.y) - t2, d2p);
      return a >= 0 && a <= reach;
    });
    if (!L1.ok || !L2.ok) return out;
    // Intersection X of the two lines.
    const double den = L1.d.x * L2.d.y - L1.d.y * L2.d.x;
    if (std::abs(den) < std::sin(kMinTurnRad)) return out;
    const glm::dvec2 w = L2.c - L1.c;
    const double a1 = (w.x * L2.d.y - w.y * L2.d.x) / den;
    const glm::dvec2 X = L1.c + a1 * L1.d;
    glm::dvec2 d1 = L1.d;
    if (glm::dot(X - L1.c, d1) < 0) d1 = -d1;  // towards the corner
    glm::dvec2 d2 = L2.d;
    if (glm::dot(L2.c - X, d2) < 0) d2 = -d2;  // away from it
    const double turn = std::acos(std::clamp(glm::dot(d1, d2), -1.0, 1.0));
    if (turn < kMinTurnRad || turn > kPi - kMinTurnRad) return out;
    glm::dvec2 n1(-d1.y, d1.x);
    if (glm::dot(n1, d2) < 0) n1 = -n1;
    const double tan_half = std::tan(0.5 * turn);
    // Over the window of radius r_window (the same points for every r compared).
    auto cost_in = [&](double r, double r_window, double* weight, int* count) {
      const double dt = r * tan_half, dw = r_window * tan_half;
      const glm::dvec2 A = X - dt * d1, B = X + dt * d2, C = A + r * n1;
      const glm::dvec2 Aw = X - dw * d1, Bw = X + dw * d2;
      double sum = 0.0;
      for (const auto& q : pts) {
        const glm::dvec2 P(q.x, q.y);
        if (q.x < Aw.x - reach || glm::dot(P - Bw, d2) > reach) continue;
        if (weight) *weight += q.z;
        if (count) ++*count;
        double dist;
        if (glm::dot(P - A, d1) <= 0) dist = glm::dot(P - A, n1);
        else if (glm::dot(P - B, d2) >= 0) dist = glm::cross(glm::dvec3(d2, 0.0), glm::dvec3(P - B, 0.0)).z;
        else dist = glm::length(P - C) - r;
        sum += q.z * dist * dist;
      }
      return sum;
    };
    auto cost = [&](double r) { return cost_in(r, r, nullptr, nullptr); };
    const double r_max = std::max(2.0 * (e2 - e1) / std::max(turn, kMinTurnRad), 1.0);
    constexpr int kScan = 24;
    double best_r = 0.0, best_c = kInf;
    for (int k = 0; k <= kScan; ++k) {
      const double r = r_max * double(k) / kScan;
      const double c = cost(r);
      if (c < best_c) {
        best_c = c;
        best_r = r;
      }
    }
    double lo = std::max(0.0, best_r - r_max / kScan), hi = best_r + r_max / kScan;
    constexpr double kGolden = 0.6180339887498949;
    double x1 = hi - kGolden * (hi - lo), x2 = lo + kGolden * (hi - lo), c1 = cost(x1), c2 = cost(x2);
    for (int it = 0; it < 20; ++it) {
      if (c1 < c2) {
        hi = x2;
        x2 = x1;
        c2 = c1;
        x1 = hi - kGolden * (hi - lo);
        c1 = cost(x1);
      } else {
        lo = x1;
        x1 = x2;
        c1 = c2;
        x2 = lo + kGolden * (hi - lo);
        c2 = cost(x2);
      }
    }
    const double r = 0.5 * (lo + hi);
    const double dt = r * tan_half;
    T1 = X - dt * d1;
    T2 = X + dt * d2;
    d2_prev = d2;
    have_t2_dir = true;
    // The arc's one parameter against the corner, on the same points: F = (SSE_0 - SSE_r) / (SSE_r / (n - 5))
    // (two lines and r: five parameters), with area weights normalised to a mean of one.
    double wsum = 0.0;
    int n = 0;
    const double sse_r = cost_in(r, r, &wsum, &n), sse_0 = cost_in(0.0, r, nullptr, nullptr);
    double gain = kInf;
    if (n > 6 && wsum > 0 && sse_r > 0) gain = (sse_0 - sse_r) / (sse_r / double(n - 5));
    out = {.ok = true, .t1 = T1, .t2 = T2, .corner = X, .radius = r, .turn = turn, .corner_gain = gain};
  }
  return out;
}

struct RawCurve {
  std::vector<glm::dvec3> points;
  bool closed = false;
  FeatureCurveType type = FeatureCurveType::fillet_boundary;
  double radius = 0.0;
};

// Clean-up: optional smoothing (re-projected onto the mesh), duplicates merged, short fragments dropped.
void finish_curves(std::vector<RawCurve>& curves, const FeatureOptions& o, FeatureCurveSet& set,
                   const ClosestPointIndex* closest) {
  if (closest) {
    for (auto& c : curves) {
      if (c.type == FeatureCurveType::outline) continue;
      for (int it = 0; it < o.smoothing_iterations; ++it) {
        std::vector<glm::dvec3> next = c.points;
        const std::size_t n = c.points.size();
        for (std::size_t i = 0; i < n; ++i) {
          if (!c.closed && (i == 0 || i + 1 == n)) continue;
          const auto& a = c.points[(i + n - 1) % n];
          const auto& b = c.points[(i + 1) % n];
          next[i] = closest->closest(0.25 * a + 0.5 * c.points[i] + 0.25 * b).point;
        }
        c.points = std::move(next);
      }
    }
  }
  // Outlines first, then longest first; stretches of a curve within merge distance of accepted ones go.
  std::vector<double> lengths(curves.size());
  std::vector<std::size_t> order(curves.size());
  for (std::size_t i = 0; i < curves.size(); ++i) {
    lengths[i] = polyline_length(curves[i].points, curves[i].closed);
    order[i] = i;
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const bool oa = curves[a].type == FeatureCurveType::outline, ob = curves[b].type == FeatureCurveType::outline;
    if (oa != ob) return oa;
    return lengths[a] > lengths[b];
  });
  std::vector<glm::dvec3> accepted_pts;
  std::unordered_map<int64_t, std::vector<uint32_t>> hash;
  // Cells twice the merge distance: a point's neighbours within it lie in the 2 x 2 x 2 cells on its nearer
  // sides.
  const double hc = 2.0 * std::max(o.merge_distance_mm, 1e-6);
  auto cell = [&](const glm::dvec3& p) {
    return glm::i64vec3(int64_t(std::floor(p.x / hc)), int64_t(std::floor(p.y / hc)), int64_t(std::floor(p.z / hc)));
  };
  auto key = [](glm::i64vec3 c) { return (c.x * 73856093) ^ (c.y * 19349663) ^ (c.z * 83492791); };
  auto near_accepted = [&](const glm::dvec3& p) {
    const auto c = cell(p);
    glm::i64vec3 side;  // the nearer neighbouring cell per axis
    for (int a = 0; a < 3; ++a) side[a] = p[a] - double(c[a]) * hc < 0.5 * hc ? -1 : 1;
    for (int k = 0; k < 8; ++k) {
      const auto it = hash.find(key(c + glm::i64vec3(k & 1 ? side.x : 0, k & 2 ? side.y : 0, k & 4 ? side.z : 0)));
      if (it == hash.end()) continue;
      for (auto i : it->second)
        if (glm::length(accepted_pts[i] - p) <= o.merge_distance_mm) return true;
    }
    return false;
  };
  int next_id = int(set.curves.size());
  for (std::size_t ci : order) {
    auto& c = curves[ci];
    if (lengths[ci] < o.min_length_mm) continue;
    // Runs of points not covered by accepted curves, each reaching to the covered point beside it (a
    // boundary that ends on the outline keeps its last edge).
    const std::size_t n = c.points.size();
    std::vector<char> cov(n, 0);
    std::size_t covered = 0;
    if (c.type != FeatureCurveType::outline)
      for (std::size_t i = 0; i < n; ++i) {
        cov[i] = near_accepted(c.points[i]);
        covered += cov[i] ? 1u : 0u;
      }
    std::vector<std::vector<glm::dvec3>> pieces;
    std::vector<double> own_lengths;  // of the uncovered run alone: what min_length_mm applies to
    for (std::size_t i = 0; i < n;) {
      if (cov[i]) {
        ++i;
        continue;
      }
      auto& piece = pieces.emplace_back();
      if (i > 0) piece.push_back(c.points[i - 1]);
      const std::size_t first = i;
      double own = 0.0;
      for (; i < n && !cov[i]; ++i) {
        if (i > first) own += glm::length(c.points[i] - c.points[i - 1]);
        piece.push_back(c.points[i]);
      }
      if (i < n) piece.push_back(c.points[i]);
      own_lengths.push_back(own);
    }
    const bool whole = covered == 0;
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      auto& piece = pieces[k];
      const bool closed = whole && c.closed;
      const double l = polyline_length(piece, closed);
      if ((whole ? l : own_lengths[k]) < o.min_length_mm || piece.size() < 2) continue;
      for (const auto& p : piece) {
        hash[key(cell(p))].push_back(uint32_t(accepted_pts.size()));
        accepted_pts.push_back(p);
      }
      set.curves.push_back({.id = next_id++, .type = c.type, .closed = closed, .points = std::move(piece), .length_mm = l,
                            .fillet_radius_mm = c.radius});
    }
  }
}
}  // namespace

tl::expected<FeatureCurveSet, std::string> extract_feature_curves(const PanelMesh& mesh, const FeatureOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t nf = mesh.n_faces();
  if (nf == 0) return tl::unexpected(std::string("the mesh has no faces"));
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      return tl::unexpected(fmt("vertex %d is not finite", v.idx()));
  }
  // Face normals, areas and vertices, over the face list (circulators cost more than the rest together).
  std::vector<glm::dvec3> fn(nf, glm::dvec3(0.0));
  std::vector<double> fa(nf, 0.0);  // areas, mm²
  std::vector<std::array<uint32_t, 3>> fv(nf, {0, 0, 0});
  std::vector<char> alive(nf, 0);
  parallel_blocks(nf, o.threads, kFaceBlock, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const PanelMesh::FaceHandle f{int(i)};
      if (mesh.status(f).deleted()) continue;
      uint32_t vi[3] = {0, 0, 0};
      int k = 0;
      for (auto v : mesh.fv_range(f)) {
        if (k < 3) vi[k] = uint32_t(v.idx());
        ++k;
      }
      if (k != 3) continue;
      const glm::dvec3 p0 = g(mesh.point(PanelMesh::VertexHandle(int(vi[0]))));
      const glm::dvec3 n = glm::cross(g(mesh.point(PanelMesh::VertexHandle(int(vi[1])))) - p0,
                                      g(mesh.point(PanelMesh::VertexHandle(int(vi[2])))) - p0);
      const double a2 = glm::length(n);
      fv[i] = {vi[0], vi[1], vi[2]};
      fa[i] = 0.5 * a2;
      fn[i] = a2 > 0 ? n / a2 : glm::dvec3(0.0);
      alive[i] = a2 > 0;
    }
  });
  FeatureCurveSet set;

  // Exact (CAD-like) meshes: flat regions are exactly flat, so most dihedral angles are zero and features
  // are chains of mesh edges. There the bent-vertex rule below finds them exactly and fast; noisy scans
  // take the scale-aware path. Dihedrals are kept as cosines (1: flat or a boundary edge); the angle is
  // taken only where it is needed.
  const std::size_t ne = mesh.n_edges();
  std::vector<double> dihedral_cos(ne, 1.0);
  const double exact_cos = std::cos(o.exact_median_dihedral_deg * kPi / 180.0);
  // Per worker: interior edges, and those under exact_median_dihedral_deg.
  // An interior edge: live faces on both sides (those faces, or invalid handles).
  auto interior_faces = [&](PanelMesh::EdgeHandle e) -> std::array<PanelMesh::FaceHandle, 2> {
    const std::array<PanelMesh::FaceHandle, 2> none{PanelMesh::FaceHandle(), PanelMesh::FaceHandle()};
    if (mesh.status(e).deleted()) return none;
    const auto h = mesh.halfedge_handle(e, 0);
    const PanelMesh::FaceHandle f0 = mesh.face_handle(h), f1 = mesh.opposite_face_handle(h);
    if (!f0.is_valid() || !f1.is_valid() || !alive[std::size_t(f0.idx())] || !alive[std::size_t(f1.idx())]) return none;
    return {f0, f1};
  };
  std::vector<std::array<std::size_t, 2>> edge_counts(worker_count(ne, o.threads, kFaceBlock), {0, 0});
  parallel_blocks(ne, o.threads, kFaceBlock, [&](std::size_t worker, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const auto [f0, f1] = interior_faces(PanelMesh::EdgeHandle{int(i)});
      if (!f0.is_valid()) continue;
      const double c = std::clamp(glm::dot(fn[std::size_t(f0.idx())], fn[std::size_t(f1.idx())]), -1.0, 1.0);
      dihedral_cos[i] = c;
      ++edge_counts[worker][0];
      edge_counts[worker][1] += c > exact_cos;
    }
  });
  std::size_t interior = 0, below_exact = 0;
  for (const auto& c : edge_counts) {
    interior += c[0];
    below_exact += c[1];
  }
  // The median for the report, from an even sample of the interior edges (the decision counts them all).
  {
    std::vector<double> sample;
    const std::size_t stride = std::max<std::size_t>(1, interior / kMedianSample);
    std::size_t seen = 0;
    for (std::size_t i = 0; i < ne; ++i)
      if (interior_faces(PanelMesh::EdgeHandle{int(i)})[0].is_valid() && seen++ % stride == 0)
        sample.push_back(std::acos(dihedral_cos[i]));
    if (!sample.empty()) {
      std::nth_element(sample.begin(), sample.begin() + std::ptrdiff_t(sample.size() / 2), sample.end());
      set.median_dihedral_deg = sample[sample.size() / 2] * 180.0 / kPi;
    }
  }
  // Median below the threshold <=> more than half of the interior edges are.
  set.exact_mesh = o.mode == FeatureMode::exact ||
                   (o.mode == FeatureMode::automatic && interior > 0 && 2 * below_exact > interior);
  const double bend = o.bend_angle_deg * kPi / 180.0;
  if (set.exact_mesh) {
    // Bent vertices: some incident face normal deviates from the vertex's mean normal by >= bend.
    std::vector<char> bent(mesh.n_vertices(), 0);
    std::vector<glm::dvec3> vmean(mesh.n_vertices(), glm::dvec3(0.0));
    std::vector<double> vdev(mesh.n_vertices(), 0.0);  // largest deviation of a face normal from the mean, rad
    {
      // Over the faces (not vertex circulators): area-weighted mean normals, then the smallest cosine.
      for (std::size_t i = 0; i < nf; ++i)
        if (alive[i])
          for (auto v : fv[i]) vmean[v] += fa[i] * fn[i];
      std::vector<double> min_cos(mesh.n_vertices(), 1.0);
      for (auto& m : vmean) {
        const double l = glm::length(m);
        m = l > 0 ? m / l : glm::dvec3(0.0);
      }
      for (std::size_t i = 0; i < nf; ++i)
        if (alive[i])
          for (auto v : fv[i]) min_cos[v] = std::min(min_cos[v], glm::dot(vmean[v], fn[i]));
      for (std::size_t v = 0; v < mesh.n_vertices(); ++v) {
        if (vmean[v] == glm::dvec3(0.0)) continue;
        vdev[v] = std::acos(std::clamp(min_cos[v], -1.0, 1.0));
        bent[v] = vdev[v] >= bend;
      }
    }
    // Of a bent vertex: how far its face normals turn across a direction t (about t), rad. A fillet's
    // vertex turns across the fillet's lines; a wall curving only along a feature (a cone in a rounded
    // corner) turns its normals along it, hardly across.
    // Each vertex's live faces (vertex_faces[vf_start[v] .. vf_start[v + 1]]).
    std::vector<uint32_t> vf_start(mesh.n_vertices() + 1, 0), vertex_faces;
    for (std::size_t i = 0; i < nf; ++i)
      if (alive[i])
        for (auto v : fv[i]) ++vf_start[v + 1];
    for (std::size_t v = 0; v < mesh.n_vertices(); ++v) vf_start[v + 1] += vf_start[v];
    vertex_faces.resize(vf_start.back());
    {
      std::vector<uint32_t> fill(vf_start.begin(), vf_start.end() - 1);
      for (std::size_t i = 0; i < nf; ++i)
        if (alive[i])
          for (auto v : fv[i]) vertex_faces[fill[v]++] = uint32_t(i);
    }
    auto turn_across = [&](std::size_t v, const glm::dvec3& t) {
      glm::dvec3 u = glm::cross(vmean[v], t);
      const double ul = glm::length(u);
      if (!(ul > 1e-9)) return vdev[v];
      u /= ul;
      double d = 0.0;
      for (uint32_t k = vf_start[v]; k < vf_start[v + 1]; ++k) d = std::max(d, std::abs(glm::dot(fn[vertex_faces[k]], u)));
      return std::asin(std::min(1.0, d));
    };
    // Each edge's kind (-1: none, else sharp, fillet boundary, outline), in parallel; then the chains'
    // adjacency in edge order.
    const double bend_cos_screen = std::cos(bend) + 1e-12;
    const double tangent_bend = kTangentVertexShare * bend;  // rad
    std::vector<int8_t> kinds(ne, -1);
    parallel_blocks(ne, o.threads, kFaceBlock, [&](std::size_t, std::size_t begin, std::size_t end) {
      for (std::size_t ei = begin; ei < end; ++ei) {
        const PanelMesh::EdgeHandle e{int(ei)};
        if (mesh.status(e).deleted()) continue;
        const auto h = mesh.halfedge_handle(e, 0), ho = mesh.halfedge_handle(e, 1);
        const auto f0 = mesh.face_handle(h), f1 = mesh.face_handle(ho);
        const bool b0 = f0.is_valid() && alive[std::size_t(f0.idx())], b1 = f1.is_valid() && alive[std::size_t(f1.idx())];
        const int v0 = mesh.from_vertex_handle(h).idx(), v1 = mesh.to_vertex_handle(h).idx();
        int kind = -1;
        const double dc = dihedral_cos[ei];
        // (The cosine screens out the flat edges; the angle itself decides.)
        const double dihedral = b0 && b1 && dc <= bend_cos_screen ? std::acos(dc) : 0.0;
        if (b0 != b1) {
          kind = 2;
        } else if (b0 && b1 && dihedral >= bend && vdev[std::size_t(v0)] >= tangent_bend &&
                   vdev[std::size_t(v1)] >= tangent_bend) {
          const auto s0 = std::size_t(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)).idx());
          const auto s1 = std::size_t(mesh.to_vertex_handle(mesh.next_halfedge_handle(ho)).idx());
          const bool o0 = bent[s0], o1 = bent[s1];
          const glm::dvec3 d = g(mesh.point(PanelMesh::VertexHandle(v1))) - g(mesh.point(PanelMesh::VertexHandle(v0)));
          const double len = glm::length(d);
          const glm::dvec3 t = d / len;
          const double w0 = 2.0 * fa[std::size_t(f0.idx())] / len, w1 = 2.0 * fa[std::size_t(f1.idx())] / len;
          if (!o0 && !o1) {
            // A crease: the kink stands out from the bending around it (a fine cone's facets kink by about
            // as much as their vertices bend: no crease).
            if (dihedral >= o.curvature_jump * std::max(vdev[s0], vdev[s1])) kind = 0;
          } else {
            // A fillet boundary: one side turns across the edge (a fillet), the other hardly does (flat, or
            // bending along the edge as a cone wall does in a rounded corner). Where both sides bend, the
            // fillet side is the one turning more per width of its face (a wall one face wide between two
            // fillets turns at its far side, a face width away; a fillet's strip is narrow); otherwise the
            // bent one. Where both bend, it must turn curvature_jump times more than the other side and mostly
            // across the edge; always tighter than the largest fillet: by at least half its face's width over
            // max_fillet_radius_mm (a vertex inside a fillet sees about half the turn of a face width; a fine
            // cone's facets turn as a 60-170 mm radius does: their ray edges are no features).
            const double a0 = turn_across(s0, t), a1 = turn_across(s1, t);
            const bool first = o0 != o1 ? o0 : a0 * w1 >= a1 * w0;  // both: a0 / w0 >= a1 / w1
            const double a_hi = first ? a0 : a1, a_lo = first ? a1 : a0, w_hi = first ? w0 : w1;
            // (Where only one side bends it is the fillet side and known to bend: the across-share and jump
            // tests there only dropped boundaries, in rounded corners and of large fillets finely meshed,
            // whose per-vertex turn is near a gently curved flat side's.)
            const bool one = o0 != o1;
            // Only one side bends, but the other's vertex is a tangent vertex itself (bent at the tangent
            // share): the boundary may be a strip further out; the jump decides.
            const bool lo_tangent = one && vdev[first ? s1 : s0] >= tangent_bend;
            const bool across = one || (a_hi >= bend && a_hi >= kAcrossShare * vdev[first ? s0 : s1]);
            // The jump per face width, too, where the other side's face is flat beside itself (a straight
            // wall one face wide, whose far vertex turns with the next fillet, a face width away).
            const double w_lo = first ? w1 : w0;
            auto flat_beside = [&] {
              double m = kInf;
              for (auto hh : mesh.fh_range(first ? f1 : f0))
                if (mesh.edge_handle(hh) != e) m = std::min(m, std::acos(dihedral_cos[std::size_t(mesh.edge_handle(hh).idx())]));
              return m < kFlatBesideFraction * bend;
            };
            const bool jump = (one && !lo_tangent) || a_lo * o.curvature_jump <= a_hi ||
                              (a_lo * w_hi * o.curvature_jump <= a_hi * w_lo && flat_beside());
            if (across && jump && 2.0 * a_hi * o.max_fillet_radius_mm >= w_hi)
              kind = 1;
          }
        }
        kinds[ei] = int8_t(kind);
      }
    });
    std::unordered_map<int, std::vector<int>> adj[3];  // sharp, fillet boundary, outline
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
    const FeatureCurveType types[3] = {FeatureCurveType::sharp, FeatureCurveType::fillet_boundary, FeatureCurveType::outline};
    std::vector<RawCurve> raw_curves;
    for (int k = 0; k < 2; ++k) prune_spurs(mesh, adj[k], o.min_length_mm);
    for (int k = 0; k < 3; ++k)
      for (auto& chain : trace_chains(mesh, adj[k]))
        raw_curves.push_back({chain.points, chain.closed, types[k], 0.0});  // exact: the mesh's own vertices
    finish_curves(raw_curves, o, set, nullptr);
    set.extract_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return set;
  }

  // Scan path: face centroids and longest edges, the median edge (a sample of each face's first edge).
  std::vector<glm::dvec3> fc(nf, glm::dvec3(0.0));
  std::vector<double> fl(nf, 0.0);  // longest edges, mm
  std::vector<double> edge_lengths;
  for (std::size_t i = 0; i < nf; ++i) {
    if (mesh.status(PanelMesh::FaceHandle(int(i))).deleted()) continue;
    glm::dvec3 p[3];
    for (std::size_t k = 0; k < 3; ++k) p[k] = g(mesh.point(PanelMesh::VertexHandle(int(fv[i][k]))));
    fc[i] = (p[0] + p[1] + p[2]) / 3.0;
    fl[i] = std::max({glm::length(p[1] - p[0]), glm::length(p[2] - p[1]), glm::length(p[0] - p[2])});
    if (edge_lengths.size() < 200'000) edge_lengths.push_back(glm::length(p[1] - p[0]));
  }
  std::nth_element(edge_lengths.begin(), edge_lengths.begin() + std::ptrdiff_t(edge_lengths.size() / 2), edge_lengths.end());
  const double median_edge = edge_lengths.empty() ? 1.0 : edge_lengths[edge_lengths.size() / 2];
  const double rho = o.normal_radius_mm > 0 ? o.normal_radius_mm : 1.2 * median_edge;
  set.normal_radius_mm = rho;

  // 1. Normals averaged over a geodesic neighbourhood (faces reached through edges, centroids within rho).
  // Face neighbours across each edge (-1: none), in the mesh's halfedge order: the walks below use them.
  std::vector<std::array<int32_t, 3>> ff(nf, {-1, -1, -1});
  for (std::size_t i = 0; i < nf; ++i) {
    if (!alive[i]) continue;
    std::size_t k = 0;
    for (auto h : mesh.fh_range(PanelMesh::FaceHandle(int(i)))) {
      if (k == 3) break;
      ff[i][k++] = mesh.opposite_face_handle(h).idx();
    }
  }
  std::vector<glm::dvec3> sn(nf, glm::dvec3(0.0));
  {
    struct Walk {
      std::vector<uint32_t> stamp, queue;  // stamp[f] = i + 1: f reached from face i
    };
    std::vector<Walk> walks(worker_count(nf, o.threads, kFaceBlock));
    parallel_blocks(nf, o.threads, kFaceBlock, [&](std::size_t worker, std::size_t begin, std::size_t end) {
      auto& stamp = walks[worker].stamp;
      auto& queue = walks[worker].queue;
      if (stamp.empty()) stamp.assign(nf, 0);
      for (std::size_t i = begin; i < end; ++i) {
        if (!alive[i]) continue;
        glm::dvec3 sum(0.0);
        queue.assign(1, uint32_t(i));
        stamp[i] = uint32_t(i + 1);
        for (std::size_t q = 0; q < queue.size(); ++q) {
          const uint32_t f = queue[q];
          sum += fa[f] * fn[f];
          for (const int32_t o2 : ff[f]) {
            if (o2 < 0) continue;
            const auto gidx = uint32_t(o2);
            if (stamp[gidx] == uint32_t(i + 1) || !alive[gidx]) continue;
            stamp[gidx] = uint32_t(i + 1);
            if (glm::length(fc[gidx] - fc[i]) <= rho) queue.push_back(gidx);
          }
        }
        const double l = glm::length(sum);
        sn[i] = l > 0 ? sum / l : fn[i];
      }
    });
  }
  // 2. Curved faces: smoothed normals turning faster than 1 / max_radius across an edge.
  std::vector<double> edge_kappa(mesh.n_edges(), -1.0);
  for (auto e : mesh.edges()) {
    const auto h = mesh.halfedge_handle(e, 0);
    const auto f0 = mesh.face_handle(h), f1 = mesh.opposite_face_handle(h);
    if (!f0.is_valid() || !f1.is_valid()) continue;
    const auto a = std::size_t(f0.idx()), b = std::size_t(f1.idx());
    if (!alive[a] || !alive[b]) continue;
    const double angle = std::acos(std::clamp(glm::dot(sn[a], sn[b]), -1.0, 1.0));
    const double dist = std::max(glm::length(fc[a] - fc[b]), 1e-9);
    edge_kappa[std::size_t(e.idx())] = angle / dist;
  }
  // Noise left after the averaging sets a floor under 1 / max_radius: curvature under kNoiseFloorFactor
  // times the noise's (median roughness, below) is not told from noise (a 0.1 mm scan at 1.4 mm edges).
  double kappa_min = 1.0 / o.max_radius_mm;
  {
    // Noise left in the averaged normals, apart from the shape: a face's averaged normal against the mean
    // of its neighbours' (the shape's own bending cancels to first order), per centroid distance.
    std::vector<double> rough;
    for (std::size_t i = 0; i < nf && rough.size() < 400'000; ++i) {
      if (!alive[i]) continue;
      glm::dvec3 m(0.0);
      double d = 0.0;
      int k = 0;
      for (const int32_t o2 : ff[i]) {
        if (o2 < 0 || !alive[std::size_t(o2)]) continue;
        m += sn[std::size_t(o2)];
        d += glm::length(fc[std::size_t(o2)] - fc[i]);
        ++k;
      }
      if (k < 3 || !(glm::length(m) > 0)) continue;
      rough.push_back(std::acos(std::clamp(glm::dot(glm::normalize(m), sn[i]), -1.0, 1.0)) / (d / k));
    }
    if (!rough.empty()) {
      std::nth_element(rough.begin(), rough.begin() + std::ptrdiff_t(rough.size() / 2), rough.end());
      kappa_min = std::max(kappa_min, kNoiseFloorFactor * rough[rough.size() / 2]);
    }
  }
  std::vector<char> curved(nf, 0);
  for (auto e : mesh.edges()) {
    if (edge_kappa[std::size_t(e.idx())] < kappa_min) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    curved[std::size_t(mesh.face_handle(h).idx())] = curved[std::size_t(mesh.opposite_face_handle(h).idx())] = 1;
  }
  // Noise makes small curved patches on flat ground and small flat holes in curved bands: connected
  // components (through edges) of either kind below min_region_mm2 take the other kind.
  if (o.min_region_mm2 > 0.0) {
    std::vector<int> comp(nf, -1);
    std::vector<uint32_t> stack, members;
    for (int pass = 0; pass < 2; ++pass) {
      const char kind = pass == 0 ? 1 : 0;  // curved patches first, then flat holes
      std::fill(comp.begin(), comp.end(), -1);
      for (std::size_t s0 = 0; s0 < nf; ++s0) {
        if (!alive[s0] || curved[s0] != kind || comp[s0] >= 0) continue;
        members.clear();
        stack.assign(1, uint32_t(s0));
        comp[s0] = int(s0);
        double area = 0.0;
        while (!stack.empty()) {
          const uint32_t f = stack.back();
          stack.pop_back();
          members.push_back(f);
          area += fa[f];
          for (const int32_t o2 : ff[f]) {
            if (o2 < 0) continue;
            const auto gi = std::size_t(o2);
            if (!alive[gi] || curved[gi] != kind || comp[gi] >= 0) continue;
            comp[gi] = int(s0);
            stack.push_back(uint32_t(gi));
          }
        }
        if (area < o.min_region_mm2)
          for (auto f : members) curved[f] = char(1 - kind);
      }
    }
  }
  // Border edges: curved | flat, and the mesh boundary.
  std::unordered_map<int, std::vector<int>> adj_border, adj_outline;  // vertex -> edges
  for (auto e : mesh.edges()) {
    if (mesh.status(e).deleted()) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const auto f0 = mesh.face_handle(h), f1 = mesh.opposite_face_handle(h);
    const bool b0 = f0.is_valid() && alive[std::size_t(f0.idx())], b1 = f1.is_valid() && alive[std::size_t(f1.idx())];
    const auto v0 = mesh.from_vertex_handle(h).idx(), v1 = mesh.to_vertex_handle(h).idx();
    if (b0 != b1) {
      adj_outline[v0].push_back(e.idx());
      adj_outline[v1].push_back(e.idx());
    } else if (b0 && b1 && curved[std::size_t(f0.idx())] != curved[std::size_t(f1.idx())]) {
      adj_border[v0].push_back(e.idx());
      adj_border[v1].push_back(e.idx());
    }
  }
  // Chains, with per point the direction into the curved side and the flat side's normal.
  auto frames = [&](Chain& c) {
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const int edge = c.edges[std::min(i, c.edges.size() - 1)];
      const auto h = mesh.halfedge_handle(PanelMesh::EdgeHandle(edge), 0);
      PanelMesh::FaceHandle fcurved = mesh.face_handle(h), fflat = mesh.opposite_face_handle(h);
      if (!curved[std::size_t(fcurved.idx())]) std::swap(fcurved, fflat);
      const glm::dvec3 a = g(mesh.point(mesh.from_vertex_handle(h))), b = g(mesh.point(mesh.to_vertex_handle(h)));
      // The chain's direction over about ±2 normal radii, not its own (zig-zagging) mesh edge's: walk
      // back and ahead along the chain (round a closed one, at most half of it each way).
      const std::size_t np = c.points.size();
      const double span = o.tangent_span_factor * rho;
      auto walk = [&](bool ahead) {
        std::size_t at = i;
        double travelled = 0.0;
        for (std::size_t steps = 0; travelled < span && steps < (c.closed ? np / 2 : np); ++steps) {
          std::size_t next = at;
          if (c.closed) next = ahead ? (at + 1) % np : (at + np - 1) % np;
          else if (ahead ? at + 1 < np : at > 0) next = ahead ? at + 1 : at - 1;
          if (next == at) break;
          travelled += glm::length(c.points[next] - c.points[at]);
          at = next;
        }
        return c.points[at];
      };
      glm::dvec3 t = walk(true) - walk(false);
      const glm::dvec3 te = glm::normalize(b - a);
      t = glm::length(t) > 1e-9 ? glm::normalize(t) : te;
      if (glm::dot(t, te) < 0) t = -t;
      const glm::dvec3 n = sn[std::size_t(fflat.idx())];
      glm::dvec3 u = glm::cross(n, t);
      if (glm::dot(u, fc[std::size_t(fcurved.idx())] - 0.5 * (a + b)) < 0) u = -u;
      const double ul = glm::length(u);
      c.into_curved.push_back(ul > 0 ? u / ul : glm::dvec3(0.0));
      c.normal.push_back(n);
    }
  };
  std::vector<Chain> chains = trace_chains(mesh, adj_border);
  for (auto& c : chains) frames(c);
  std::vector<Chain> outlines = trace_chains(mesh, adj_outline);

  // 3. Cross-section re-location of every border point.
  const ClosestPointIndex closest(mesh);
  const double W = o.profile_half_width_mm > 0 ? o.profile_half_width_mm : std::max(4.0 * rho, 6.0);
  const double along = std::max(rho, 1.0);
  Grid3 centroid_grid;
  {
    glm::dvec3 lo(kInf), hi(-kInf);
    for (std::size_t i = 0; i < nf; ++i)
      if (alive[i]) {
        lo = glm::min(lo, fc[i]);
        hi = glm::max(hi, fc[i]);
      }
    centroid_grid.build(nf, lo, hi, W, [&](std::size_t i, glm::dvec3& a, glm::dvec3& b) {
      a = b = alive[i] ? fc[i] : lo;
    });
  }
  const double bin = o.profile_bin_mm;
  const int nbins = std::max(4, int(std::ceil(2.0 * W / bin)));
  struct Refined {
    bool ok = false;
    glm::dvec3 point{0.0};
    bool sharp = false;
    double radius = 0.0;
    bool far_ok = false;       // the fillet's other boundary (the ramp's far end) was placed
    glm::dvec3 far_point{0.0};
    bool cross_ok = false;     // beyond a narrow flat past the far boundary, the next fillet's boundary
    glm::dvec3 cross_point{0.0};
    double far_flat_mm = 0.0;  // how far the far side was seen flat beyond it, mm
  };
  const auto nb = static_cast<std::size_t>(nbins);
  // One per thread: the fits' working storage.
  struct Scratch {
    std::vector<double> bw, bt, btt;   // per profile bin: area, area · sin θ, area · sin² θ
    std::array<std::vector<double>, 6> prefix;  // their prefix sums (and of area · s, area · s², area · s · sin θ)
    std::vector<glm::dvec3> section;   // (s, h, area) of the faces in the cross-section window
    std::vector<uint32_t> section_faces, nearby, section_vertices;
    std::vector<glm::dvec3> vsection;  // (s, h, 1) of the section faces' vertices (on the surface)
    double local_face_mm = 0.0;        // the longest edge of the faces around the gathered point, mm
  };
  auto refine_once = [&](Scratch& sc, const glm::dvec3& p, const glm::dvec3& u, const glm::dvec3& n, glm::dvec3* far_normal,
                         bool gather, double flat_mm) -> Refined {
    Refined r;
    auto& bw = sc.bw;
    auto& bt = sc.bt;
    auto& btt = sc.btt;
    auto& section = sc.section;
    auto& section_faces = sc.section_faces;
    auto& nearby = sc.nearby;
    auto& local_face_mm = sc.local_face_mm;
    bw.resize(nb);
    bt.resize(nb);
    btt.resize(nb);
    for (auto& v : sc.prefix) v.resize(nb + 1, 0.0);
    if (glm::length(u) < 0.5) return r;
    const glm::dvec3 t = glm::normalize(glm::cross(u, n));
    std::fill(bw.begin(), bw.end(), 0.0);
    std::fill(bt.begin(), bt.end(), 0.0);
    std::fill(btt.begin(), btt.end(), 0.0);
    section.clear();
    section_faces.clear();
    if (gather) {
      // Faces within a ball of radius W·√2 (any slab orientation of the two passes fits in it).
      nearby.clear();
      local_face_mm = 0.0;
      const glm::ivec3 a = centroid_grid.at(p - glm::dvec3(W)), b = centroid_grid.at(p + glm::dvec3(W));
      for (int z = a.z; z <= b.z; ++z)
        for (int y = a.y; y <= b.y; ++y)
          for (int x = a.x; x <= b.x; ++x) {
            const std::size_t k = centroid_grid.id(x, y, z);
            for (auto i = centroid_grid.start[k]; i < centroid_grid.start[k + 1]; ++i) {
              const uint32_t f = centroid_grid.items[i];
              if (!alive[f]) continue;
              const double d2 = glm::dot(fc[f] - p, fc[f] - p);
              if (d2 <= 2.0 * W * W) nearby.push_back(f);
              if (d2 <= fl[f] * fl[f]) local_face_mm = std::max(local_face_mm, fl[f]);
            }
          }
    }
    for (const uint32_t f : nearby) {
      const glm::dvec3 d = fc[f] - p;
      const double s = glm::dot(d, u);
      if (std::abs(glm::dot(d, t)) > along || std::abs(s) >= W || s < -flat_mm || std::abs(glm::dot(d, n)) > W) continue;
      const double nu = glm::dot(fn[f], u), nn = glm::dot(fn[f], n);
      // sin θ, not θ: across a circular fillet from a flat side, sin θ grows linearly with the
      // distance s along the flat side's tangent (s = r sin θ), so flat–ramp–flat is exact there.
      const double theta = nu / std::max(std::hypot(nu, nn), 1e-12);
      const auto bi = std::size_t(std::clamp(int((s + W) / bin), 0, nbins - 1));
      section.push_back({s, glm::dot(d, n), fa[f]});
      section_faces.push_back(f);
      bw[bi] += fa[f];
      bt[bi] += fa[f] * theta;
      btt[bi] += fa[f] * theta * theta;
    }
    // Prefix sums over bins (bin centre s_j), for the flat–ramp–flat least squares.
    auto& [P0, P1, P2, T0, T1, TT] = sc.prefix;  // element 0 stays 0
    for (int j = 0; j < nbins; ++j) {
      const double s = -W + (j + 0.5) * bin;
      const auto J = std::size_t(j);
      P0[J + 1] = P0[J] + bw[J];
      P1[J + 1] = P1[J] + bw[J] * s;
      P2[J + 1] = P2[J] + bw[J] * s * s;
      T0[J + 1] = T0[J] + bt[J];
      T1[J + 1] = T1[J] + bt[J] * s;
      TT[J + 1] = TT[J] + btt[J];
    }
    if (P0.back() <= 0) return r;
    // Flat–ramp–flat least squares over the bins: breakpoints b1 <= b2, levels a (ours) and b.
    int b1 = -1, b2 = -1;
    double best_a = 0, best_b = 0;
    {
      double best = kInf;
      // Our side's breakpoint lies near the border: within [-rho, 2 rho] of it, or two of the faces there
      // (the faces straddling a fillet's start make the curved class begin up to two faces early).
      const double reach_in = std::max(2.0 * rho, 2.0 * local_face_mm);
      const int k1lo = std::max(1, int((W - std::min(rho, flat_mm)) / bin) + 1), k1hi = std::min(nbins - 1, int((W + reach_in) / bin));
      for (int k1 = k1lo; k1 <= k1hi; ++k1) {
        const double e1 = -W + k1 * bin;
        for (int k2 = k1; k2 < nbins; ++k2) {
          const double e2 = -W + k2 * bin, len = e2 - e1;
          const auto K1 = std::size_t(k1), K2 = std::size_t(k2);
          const double wl = P0[K1], tl = T0[K1];
          const double wr = P0.back() - P0[K2], tr = T0.back() - T0[K2];
          double A00 = wl, A01 = 0, A11 = wr, r0 = tl, r1 = tr;
          if (k2 > k1) {
            // Mid bins: lambda = (s - e1) / len.
            const double s0 = P0[K2] - P0[K1], s1 = P1[K2] - P1[K1], s2 = P2[K2] - P2[K1];
            const double m0 = T0[K2] - T0[K1], m1 = T1[K2] - T1[K1];
            const double l1 = (s1 - e1 * s0) / len, l2 = (s2 - 2 * e1 * s1 + e1 * e1 * s0) / (len * len);
            const double lt = (m1 - e1 * m0) / len;
            A00 += s0 - 2 * l1 + l2;
            A01 += l1 - l2;
            A11 += l2;
            r0 += m0 - lt;
            r1 += lt;
          }
          const double det = A00 * A11 - A01 * A01;
          if (!(det > 1e-18)) continue;
          const double av = (A11 * r0 - A01 * r1) / det, bv = (A00 * r1 - A01 * r0) / det;
          const double sse = TT.back() - 2 * (av * r0 + bv * r1) + av * av * A00 + 2 * av * bv * A01 + bv * bv * A11;
          if (sse < best) {
            best = sse;
            b1 = k1;
            b2 = k2;
            best_a = av;
            best_b = bv;
          }
        }
      }
    }
    if (b1 < 0 || std::abs(best_b - best_a) < kMinTurnRad) return r;
    const double e1 = -W + b1 * bin, e2 = -W + b2 * bin;
    // The section's vertices (in the same window): they lie on the surface, where the face centroids of a
    // curved part lie inside its chords (by millimetres on a steep wall's long faces).
    auto vertex_section = [&]() -> const std::vector<glm::dvec3>& {
      auto& vs = sc.vsection;
      auto& ids = sc.section_vertices;
      vs.clear();
      ids.clear();
      for (const uint32_t f : section_faces)
        for (const uint32_t v : fv[f]) ids.push_back(v);
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      for (const uint32_t v : ids) {
        const glm::dvec3 d = g(mesh.point(PanelMesh::VertexHandle(int(v)))) - p;
        const double sv = glm::dot(d, u);
        if (std::abs(glm::dot(d, t)) > along || std::abs(sv) >= W || sv < -flat_mm || std::abs(glm::dot(d, n)) > W) continue;
        vs.push_back({sv, glm::dot(d, n), 1.0});
      }
      return vs;
    };
    r.sharp = e2 - e1 < o.sharp_width_mm;
    r.radius = r.sharp ? 0.0 : (e2 - e1) / std::abs(best_b - best_a);
    // A ramp as wide as a design surface's gentle bend (a cone wall in a rounded corner) is no fillet.
    if (r.radius > o.max_fillet_radius_mm) return r;
    r.ok = true;
    const bool ramp = !r.sharp;  // the normals saw a fillet's ramp (the crease check below may differ)
    glm::dvec2 at(r.sharp ? 0.5 * (e1 + e2) : e1, 0.0);  // (s, h) of the point, mm
    // A narrow ramp may be a crease smeared over the faces that straddle it: the lines of the two sides,
    // fitted in positions, meet at it (to a fraction of the noise, where the ramp's middle is off by up
    // to a face).
    if (e2 - e1 < kCreaseCheckFactor * std::max(o.sharp_width_mm, median_edge)) {
      const SectionFit sf = fit_section(section, e1, e2, 2.0 * rho);
      // A crease: the arc is narrower than a sharp line, or fits no better than the corner, or spans no
      // more than the faces there (a crease bevelled by the faces straddling it looks like that arc).
      const double arc = sf.radius * sf.turn;
      if (sf.ok && (arc < o.sharp_width_mm || sf.corner_gain < kArcSignificance || arc < kBevelEdges * median_edge)) {
        r.sharp = true;
        r.radius = 0.0;
        at = sf.corner;
      }
    }
    // A fillet: its tangent points from the line–arc–line fit of the section's vertices, started from the
    // ramp (the normals place the ramp's ends to about a face: 0.3-0.5 mm off on a steep wall's long
    // faces), kept when the start stays between a normal radius before the ramp and its end.
    SectionFit vf;
    if (!r.sharp) {
      vf = fit_section(vertex_section(), e1, e2, 2.0 * rho);
      if (vf.ok && vf.t1.x >= e1 - rho && vf.t1.x <= e2) at = vf.t1;
      else vf.ok = false;
    }
    r.point = closest.closest(p + at.x * u + at.y * n).point;
    if (ramp) {
      // The ramp's far end is the fillet's other boundary; placed roughly here (at the section's height
      // there), re-fitted from its own side by `refine` below.
      double hw = 0.0, hs = 0.0;
      for (const auto& q : section)
        if (std::abs(q.x - e2) <= 2.0 * bin) {
          hw += q.z;
          hs += q.z * q.y;
        }
      if (hw > 0 && W - e2 >= 1.0) {
        r.far_ok = true;
        r.far_flat_mm = W - e2;
        const glm::dvec2 far_at = vf.ok && vf.t2.x > vf.t1.x && vf.t2.x < W ? vf.t2 : glm::dvec2(e2, hs / hw);
        r.far_point = closest.closest(p + far_at.x * u + far_at.y * n).point;
      }
    }
    if (far_normal) {
      glm::dvec3 m(0.0);
      for (std::size_t i = 0; i < section.size(); ++i)
        if (section[i].x > e2 && section[i].x < e2 + 2.0 * rho) m += fa[section_faces[i]] * fn[section_faces[i]];
      *far_normal = glm::length(m) > 0 ? glm::normalize(m) : glm::dvec3(0.0);
    }
    return r;
  };

  // The section is taken across the feature: the first fit's far side gives the feature's axis (the flat
  // side's normal × the far side's), which the border's own direction (zig-zagging mesh edges) only
  // approximates; the fit is redone across that axis when they differ by more than kSectionTiltDeg.
  auto refine_across = [&](Scratch& sc, const glm::dvec3& p, const glm::dvec3& u, const glm::dvec3& n, glm::dvec3& far,
                           double flat_mm) -> Refined {
    const Refined first = refine_once(sc, p, u, n, &far, true, flat_mm);
    if (!first.ok) return first;
    const glm::dvec3 axis = glm::cross(n, far);
    if (glm::length(axis) < std::sin(kMinTurnRad)) return first;
    glm::dvec3 u2 = glm::normalize(glm::cross(glm::normalize(axis), n));
    if (glm::dot(u2, u) < 0) u2 = -u2;
    if (glm::dot(u2, u) > std::cos(kSectionTiltDeg * kPi / 180.0)) return first;
    glm::dvec3 far2(0.0);
    const Refined second = refine_once(sc, p, u2, n, &far2, false, flat_mm);
    if (second.ok) far = far2;
    return second.ok ? second : first;
  };
  auto refine = [&](Scratch& sc, const glm::dvec3& p, const glm::dvec3& u, const glm::dvec3& n) -> Refined {
    glm::dvec3 far(0.0);
    Refined r = refine_across(sc, p, u, n, far, W);
    if (r.ok && r.far_ok) {
      // The fillet's other boundary, re-fitted from its own flat side (as if a border ran there).
      r.far_ok = false;
      if (glm::length(far) > 0.5) {
        glm::dvec3 back = p - r.far_point;
        back -= glm::dot(back, far) * far;
        if (glm::length(back) > 1e-9) {
          glm::dvec3 far_far(0.0);
          // Only as much of its flat side as the first fit saw flat (a narrow flat may end in another fillet).
          const Refined f = refine_across(sc, r.far_point, glm::normalize(back), far, far_far, r.far_flat_mm);
          if (f.ok && !f.sharp && glm::length(f.point - r.far_point) <= o.far_agreement_mm) {
            r.far_ok = true;
            r.far_point = f.point;
            // A narrow flat beyond (a plateau between two fillets) ends in the next fillet, whose start no
            // border marks where the curved class covers the whole plateau: look on across it.
            glm::dvec3 far_cross(0.0);
            const Refined x =
                o.cross_plateaus ? refine_across(sc, r.far_point, -glm::normalize(back), far, far_cross, 0.0) : Refined{};
            if (x.ok && !x.sharp && glm::dot(x.point - r.far_point, -glm::normalize(back)) >= kPlateauMinMm) {
              r.cross_ok = true;
              r.cross_point = x.point;
            }
          }
        }
      }
    }
    return r;
  };
  // Every border point's fits, independent of each other: in parallel (the result does not depend on the
  // number of threads).
  std::vector<Chain> resampled;
  resampled.reserve(chains.size());
  std::vector<std::size_t> first_point(1, 0);  // chain k's points are refined[first_point[k] ...]
  for (const auto& raw : chains) {
    resampled.push_back(resample_chain(raw, o.point_spacing_mm));
    first_point.push_back(first_point.back() + (o.refine ? resampled.back().points.size() : 0));
  }
  std::vector<Refined> refined(first_point.back());
  std::vector<Scratch> scratch(worker_count(refined.size(), o.threads, kRefineBlock));
  parallel_blocks(refined.size(), o.threads, kRefineBlock, [&](std::size_t worker, std::size_t begin, std::size_t end) {
    Scratch& sc = scratch[worker];
    std::size_t k = std::size_t(std::upper_bound(first_point.begin(), first_point.end(), begin) - first_point.begin()) - 1;
    for (std::size_t i = begin; i < end; ++i) {
      while (i >= first_point[k + 1]) ++k;
      const Chain& c = resampled[k];
      const std::size_t j = i - first_point[k];
      refined[i] = refine(sc, c.points[j], c.into_curved[j], c.normal[j]);
    }
  });
  std::vector<RawCurve> curves;
  for (std::size_t ci = 0; ci < resampled.size(); ++ci) {
    const Chain& c = resampled[ci];
    if (!o.refine) {
      curves.push_back({c.points, c.closed, FeatureCurveType::fillet_boundary, 0.0});
      continue;
    }
    RawCurve cur, far_cur, cross_cur;
    int sharp_votes = 0, votes = 0;
    double radius_sum = 0;
    auto despike = [&](RawCurve& rc) {
      // Spikes: a refined point farther than spike_mm off the line through its neighbours (the
      // cross-section fit found the other side of a band, or noise) is dropped; twice, as a dropped
      // point's neighbours see each other then.
      for (int pass = 0; pass < 2 && o.spike_mm > 0.0 && rc.points.size() >= 5; ++pass) {
        std::vector<glm::dvec3> kept;
        const std::size_t m = rc.points.size();
        for (std::size_t i = 0; i < m; ++i) {
          if (i < 2 || i + 2 >= m) {
            kept.push_back(rc.points[i]);
            continue;
          }
          const glm::dvec3 a = rc.points[i - 2], b = rc.points[i + 2], p = rc.points[i];
          const glm::dvec3 ab = b - a;
          const double l2 = glm::dot(ab, ab);
          const double t = l2 > 0 ? std::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
          if (glm::length(p - (a + t * ab)) <= o.spike_mm) kept.push_back(p);
        }
        rc.points = std::move(kept);
      }
    };
    auto flush_derived = [&](RawCurve& d) {
      despike(d);
      if (d.points.size() >= 2) {
        d.type = FeatureCurveType::fillet_boundary;
        curves.push_back(d);
      }
      d = {};
    };
    auto flush_far = [&] {
      flush_derived(far_cur);
      flush_derived(cross_cur);
    };
    auto flush = [&](bool closed) {
      despike(cur);
      flush_far();
      if (cur.points.size() >= 2) {
        cur.closed = closed;
        cur.type = 2 * sharp_votes > votes ? FeatureCurveType::sharp : FeatureCurveType::fillet_boundary;
        cur.radius = votes - sharp_votes > 0 ? radius_sum / double(votes - sharp_votes) : 0.0;
        curves.push_back(cur);
      }
      cur = {};
      sharp_votes = votes = 0;
      radius_sum = 0;
    };
    bool broken = false;
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const Refined& rr = refined[first_point[ci] + i];
      if (!rr.ok) {
        flush(false);
        broken = true;
        continue;
      }
      cur.points.push_back(rr.point);
      // Far points come where both fits agree: a miss leaves a gap, bridged up to bridge_gap_mm.
      if (rr.far_ok) {
        if (!far_cur.points.empty() && glm::length(rr.far_point - far_cur.points.back()) > o.bridge_gap_mm) flush_derived(far_cur);
        far_cur.points.push_back(rr.far_point);
      }
      if (rr.cross_ok) {
        if (!cross_cur.points.empty() && glm::length(rr.cross_point - cross_cur.points.back()) > o.bridge_gap_mm)
          flush_derived(cross_cur);
        cross_cur.points.push_back(rr.cross_point);
      }
      ++votes;
      sharp_votes += rr.sharp ? 1 : 0;
      if (!rr.sharp) radius_sum += rr.radius;
    }
    flush(c.closed && !broken);
  }
  for (const auto& c : outlines) curves.push_back({c.points, c.closed, FeatureCurveType::outline, 0.0});

  // 4. Clean-up.
  finish_curves(curves, o, set, &closest);
  set.extract_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return set;
}

// ---- files ------------------------------------------------------------------------------------------------
std::string feature_curves_json(const FeatureCurveSet& set) {
  nlohmann::ordered_json j;
  j["units"] = "mm";
  auto& arr = j["curves"] = nlohmann::ordered_json::array();
  for (const auto& c : set.curves) {
    nlohmann::ordered_json o;
    o["id"] = c.id;
    o["type"] = to_string(c.type);
    o["closed"] = c.closed;
    o["length_mm"] = c.length_mm;
    if (c.type == FeatureCurveType::fillet_boundary) o["fillet_radius_mm"] = c.fillet_radius_mm;
    auto& pts = o["points"] = nlohmann::ordered_json::array();
    for (const auto& p : c.points) pts.push_back({p.x, p.y, p.z});
    arr.push_back(o);
  }
  return j.dump() + "\n";
}

tl::expected<ImportReport, std::string> import_feature_curves(const std::string& path, const PanelMesh& mesh,
                                                             const ImportOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return tl::unexpected(path + ": cannot open curves file");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  std::vector<FeatureCurve> raw;
  const bool is_obj = path.size() >= 4 && (path.ends_with(".obj") || path.ends_with(".OBJ"));
  if (is_obj) {
    std::vector<glm::dvec3> verts;
    std::istringstream ss(text);
    std::string line;
    int lineno = 0;
    while (std::getline(ss, line)) {
      ++lineno;
      std::istringstream ls(line);
      std::string tag;
      ls >> tag;
      if (tag == "v") {
        glm::dvec3 p;
        if (!(ls >> p.x >> p.y >> p.z) || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
          return tl::unexpected(fmt("%s:%d: a vertex needs three finite numbers", path.c_str(), lineno));
        verts.push_back(p);
      } else if (tag == "l") {
        FeatureCurve c{.id = int(raw.size()), .type = FeatureCurveType::imported};
        std::string tok;
        std::vector<long> idx;
        while (ls >> tok) {
          const long i = std::strtol(tok.c_str(), nullptr, 10);  // "12/7" -> 12
          const long n = long(verts.size());
          const long k = i < 0 ? n + i : i - 1;
          if (i == 0 || k < 0 || k >= n)
            return tl::unexpected(fmt("%s:%d: polyline index %s is not a vertex defined above", path.c_str(), lineno, tok.c_str()));
          idx.push_back(k);
        }
        if (idx.size() < 2) return tl::unexpected(fmt("%s:%d: a polyline needs at least 2 vertices", path.c_str(), lineno));
        if (idx.size() > 2 && idx.front() == idx.back()) {
          c.closed = true;
          idx.pop_back();
        }
        for (long k : idx) c.points.push_back(verts[std::size_t(k)]);
        raw.push_back(std::move(c));
      }
    }
  } else {
    const auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) return tl::unexpected(path + ": not valid JSON");
    if (!j.is_object() || !j.contains("curves") || !j["curves"].is_array())
      return tl::unexpected(path + ": expected { \"units\": \"mm\", \"curves\": [...] }");
    if (j.contains("units") && j["units"] != "mm") return tl::unexpected(path + ": units must be \"mm\"");
    for (std::size_t ci = 0; ci < j["curves"].size(); ++ci) {
      const auto& c = j["curves"][ci];
      if (!c.is_object() || !c.contains("points") || !c["points"].is_array())
        return tl::unexpected(fmt("%s: curve %zu has no \"points\" array", path.c_str(), ci));
      FeatureCurve fcv{.id = int(ci), .type = FeatureCurveType::imported, .closed = c.value("closed", false)};
      const std::string type = c.contains("type") && c["type"].is_string() ? c["type"].get<std::string>() : "imported";
      if (type == "sharp") fcv.type = FeatureCurveType::sharp;
      if (type == "fillet_boundary") fcv.type = FeatureCurveType::fillet_boundary;
      if (type == "outline") fcv.type = FeatureCurveType::outline;
      for (std::size_t pi = 0; pi < c["points"].size(); ++pi) {
        const auto& p = c["points"][pi];
        if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
          return tl::unexpected(fmt("%s: curve %zu point %zu is not [x, y, z]", path.c_str(), ci, pi));
        const glm::dvec3 q(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
        if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
          return tl::unexpected(fmt("%s: curve %zu point %zu is not finite", path.c_str(), ci, pi));
        fcv.points.push_back(q);
      }
      if (fcv.points.size() < 2) return tl::unexpected(fmt("%s: curve %zu has fewer than 2 points", path.c_str(), ci));
      raw.push_back(std::move(fcv));
    }
  }
  if (mesh.n_faces() == 0) return tl::unexpected(path + ": the mesh has no faces to snap the curves to");
  ImportReport report;
  const ClosestPointIndex index(mesh);
  for (auto& c : raw) {
    std::size_t far = 0;
    for (auto& p : c.points) {
      const auto hit = index.closest(p);
      report.max_distance_mm = std::max(report.max_distance_mm, hit.distance_mm);
      if (hit.distance_mm > options.snap_tolerance_mm) ++far;
      p = hit.point;
    }
    report.points += c.points.size();
    report.far_points += far;
    if (far)
      report.warnings.push_back(fmt("curve %d: %zu of %zu points were farther than %.3g mm from the mesh", c.id, far,
                                    c.points.size(), options.snap_tolerance_mm));
    c.length_mm = polyline_length(c.points, c.closed);
    report.set.curves.push_back(std::move(c));
  }
  return report;
}

// ---- projection -------------------------------------------------------------------------------------------
std::vector<ProjectedCurve> project_curves(const FeatureCurveSet& set, const ImagingPlane& plane) {
  std::vector<ProjectedCurve> out;
  for (const auto& c : set.curves) {
    ProjectedCurve p{.id = c.id, .type = c.type, .closed = c.closed, .uv = {}, .points3d = c.points, .depth_mm = {}};
    for (const auto& q : c.points) {
      p.uv.push_back(plane.to_plane(q));
      p.depth_mm.push_back(plane.depth(q));
    }
    out.push_back(std::move(p));
  }
  return out;
}

glm::dvec3 ProjectedCurve::lift(double t) const {
  assert(!uv.empty() && uv.size() == points3d.size());
  if (uv.size() == 1) return points3d[0];
  std::vector<double> s(uv.size(), 0.0);
  for (std::size_t i = 1; i < uv.size(); ++i) s[i] = s[i - 1] + glm::length(uv[i] - uv[i - 1]);
  const double target = std::clamp(t, 0.0, 1.0) * s.back();
  const auto it = std::lower_bound(s.begin(), s.end(), target);
  const std::size_t j = std::max<std::size_t>(1, std::size_t(it - s.begin()));
  if (j >= s.size()) return points3d.back();
  const double span = s[j] - s[j - 1];
  const double w = span > 0 ? (target - s[j - 1]) / span : 0.0;
  return glm::mix(points3d[j - 1], points3d[j], w);
}

glm::dvec3 ProjectedCurve::lift_nearest(glm::dvec2 q) const {
  assert(!uv.empty());
  double best = kInf;
  glm::dvec3 out = points3d[0];
  const std::size_t n = uv.size();
  const std::size_t segs = closed ? n : n - 1;
  if (n == 1) return out;
  for (std::size_t i = 0; i < segs; ++i) {
    const std::size_t j = (i + 1) % n;
    const glm::dvec2 ab = uv[j] - uv[i];
    const double l2 = glm::dot(ab, ab);
    const double t = l2 > 0 ? std::clamp(glm::dot(q - uv[i], ab) / l2, 0.0, 1.0) : 0.0;
    const double d = glm::length(q - (uv[i] + t * ab));
    if (d < best) {
      best = d;
      out = glm::mix(points3d[i], points3d[j], t);
    }
  }
  return out;
}

}  // namespace tapeline::geometry
