// Level-set cuts of the generator's domain mesh (see level_set_cut.hpp).
#include "level_set_cut.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace tapeline::geometry::mesh_steps {

namespace {

// Root finding of a level set along an edge stops when the bracket is this fraction of the edge.
constexpr double kRootRelativeTolerance = 1e-14;
// |phi| below this (mm) counts as on the level set (a grid row lying on a ray, say).
constexpr double kOnLevelSet = 1e-9;
// A snapped vertex must keep every incident triangle at least this fraction of its previous area.
constexpr double kSnapMinAreaRatio = 0.25;

double signed_area(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  return 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
}

// Embeds the zero set of phi into a domain mesh: snap nearby vertices onto it, split the triangles it
// crosses, then split their neighbours outside the region where an edge was split (conformity).
class LevelSetCut {
 public:
  LevelSetCut(Domain& D, const std::function<double(glm::dvec2)>& phi, const std::function<bool(glm::dvec2)>& region,
              std::vector<uint32_t>* candidates)
      : m_d(D), m_phi(phi), m_region(region), m_candidates(candidates) {
    if (!m_candidates) {
      m_all.resize(D.t.size());
      for (uint32_t k = 0; k < D.t.size(); ++k) m_all[k] = k;
      m_candidates = &m_all;
    }
    // phi at vertices, computed on first use: densely for a whole-mesh cut, sparsely for a local one.
    m_dense = m_candidates == &m_all;
    m_f_dense.assign(m_dense ? D.p.size() : 0, std::numeric_limits<double>::quiet_NaN());
  }
  LevelSetCut(const LevelSetCut&) = delete;
  LevelSetCut& operator=(const LevelSetCut&) = delete;

  // Snap: unlocked vertices of m_region triangles close to the level set move onto it, if their triangles
  // stay well shaped.
  void snap_vertices(double snap_fraction, double h_max) {
    std::vector<uint32_t> order;
    for (uint32_t k : *m_candidates) {
      if (!in_region(k)) continue;
      for (auto v : m_d.t[k])
        if (!m_d.locked[v] && std::abs(value(v)) < snap_fraction * h_max) order.push_back(v);
    }
    std::sort(order.begin(), order.end());  // deterministic
    order.erase(std::unique(order.begin(), order.end()), order.end());
    std::unordered_map<uint32_t, std::vector<uint32_t>> star;  // triangles around each snap candidate
    for (uint32_t v : order) star[v];
    if (!order.empty())
      for (uint32_t k : *m_candidates)
        for (auto v : m_d.t[k]) {
          auto it = star.find(v);
          if (it != star.end()) it->second.push_back(k);
        }
    for (uint32_t v : order) {
      const auto& tris = star[v];
      double min_edge = 1e300;
      for (auto k : tris)
        for (auto w : m_d.t[k])
          if (w != v) min_edge = std::min(min_edge, glm::length(m_d.p[w] - m_d.p[v]));
      if (std::abs(value(v)) >= snap_fraction * min_edge) continue;
      glm::dvec2 q = m_d.p[v];
      for (int it = 0; it < 8; ++it) {
        const double e = 1e-6, fq = m_phi(q);
        if (std::abs(fq) < 1e-13) break;
        const glm::dvec2 g((m_phi(q + glm::dvec2(e, 0)) - m_phi(q - glm::dvec2(e, 0))) / (2 * e),
                           (m_phi(q + glm::dvec2(0, e)) - m_phi(q - glm::dvec2(0, e))) / (2 * e));
        const double g2 = glm::dot(g, g);
        if (g2 < 1e-20) break;
        q -= fq * g / g2;
      }
      if (std::abs(m_phi(q)) > kOnLevelSet) continue;
      bool ok = true;
      for (auto k : tris) {
        auto tri = m_d.t[k];
        const double before = signed_area(m_d.p[tri[0]], m_d.p[tri[1]], m_d.p[tri[2]]);
        glm::dvec2 c[3] = {m_d.p[tri[0]], m_d.p[tri[1]], m_d.p[tri[2]]};
        for (int j = 0; j < 3; ++j)
          if (tri[size_t(j)] == v) c[j] = q;
        if (signed_area(c[0], c[1], c[2]) < kSnapMinAreaRatio * before) {
          ok = false;
          break;
        }
      }
      if (!ok) continue;
      m_d.p[v] = q;
      value(v) = 0.0;
      m_d.locked[v] = 1;
    }
  }

  // Every m_region triangle the level set crosses, m_split along it into convex pieces (triangulated); returns
  // which m_candidates were m_split.
  std::vector<uint8_t> split_crossed() {
    const size_t nc = m_candidates->size();
    std::vector<std::array<uint32_t, 3>> pieces;
    std::vector<uint8_t> done(nc, 0);
    for (size_t ci = 0; ci < nc; ++ci) {
      const uint32_t k = (*m_candidates)[ci];
      const auto tri = m_d.t[k];
      if (!in_region(k)) continue;
      const int s0 = sign(tri[0]), s1 = sign(tri[1]), s2 = sign(tri[2]);
      const bool pos = s0 > 0 || s1 > 0 || s2 > 0, neg = s0 < 0 || s1 < 0 || s2 < 0;
      if (!(pos && neg)) continue;
      // Boundary walk with crossings inserted, then m_split into the two sides at the zero points.
      std::vector<uint32_t> ring;
      std::vector<int> ring_sign;
      for (int j = 0; j < 3; ++j) {
        const uint32_t a = tri[size_t(j)], b = tri[size_t((j + 1) % 3)];
        ring.push_back(a);
        ring_sign.push_back(sign(a));
        if (sign(a) * sign(b) < 0) {
          ring.push_back(crossing(a, b));
          ring_sign.push_back(0);
        }
      }
      std::vector<size_t> zeros;
      for (size_t j = 0; j < ring.size(); ++j)
        if (ring_sign[j] == 0) zeros.push_back(j);
      assert(zeros.size() == 2);
      if (zeros.size() != 2) continue;
      pieces.clear();
      for (int side = 0; side < 2; ++side) {
        std::vector<uint32_t> poly;
        size_t j = zeros[size_t(side)];
        const size_t stop = zeros[size_t(1 - side)];
        poly.push_back(ring[j]);
        do {
          j = (j + 1) % ring.size();
          poly.push_back(ring[j]);
        } while (j != stop);
        emit_convex(poly, pieces);
      }
      m_d.t[k] = pieces[0];
      done[ci] = 1;
      for (size_t j = 1; j < pieces.size(); ++j) {
        m_candidates->push_back(uint32_t(m_d.t.size()));
        m_d.t.push_back(pieces[j]);
      }
    }
    return done;
  }

  // Conformity: a triangle outside the m_region with a m_split edge is m_split at that point (repeatedly).
  void make_conformal(const std::vector<uint8_t>& done) {
    if (!m_region || m_split.empty()) return;
    const size_t nc = done.size();
    auto split_of = [&](uint32_t a, uint32_t b) -> int64_t {
      auto it = m_split.find((uint64_t(std::min(a, b)) << 32) | std::max(a, b));
      return it == m_split.end() ? -1 : int64_t(it->second);
    };
    std::vector<uint32_t> stack;
    for (size_t ci = 0; ci < nc; ++ci)
      if (!done[ci]) stack.push_back((*m_candidates)[ci]);
    while (!stack.empty()) {
      const uint32_t k = stack.back();
      stack.pop_back();
      const auto tri = m_d.t[k];
      for (int j = 0; j < 3; ++j) {
        const uint32_t a = tri[size_t(j)], b = tri[size_t((j + 1) % 3)], c = tri[size_t((j + 2) % 3)];
        const int64_t x = split_of(a, b);
        if (x < 0) continue;
        m_d.t[k] = {a, uint32_t(x), c};
        const uint32_t nk = uint32_t(m_d.t.size());
        m_d.t.push_back({uint32_t(x), b, c});
        m_candidates->push_back(nk);
        stack.push_back(k);
        stack.push_back(nk);
        break;
      }
    }
  }

 private:
  double& value(uint32_t v) {
    double* slot;
    if (m_dense) {
      if (v >= m_f_dense.size()) m_f_dense.resize(size_t(v) + 1, std::numeric_limits<double>::quiet_NaN());
      slot = &m_f_dense[v];
    } else {
      slot = &m_f_sparse.try_emplace(v, std::numeric_limits<double>::quiet_NaN()).first->second;
    }
    if (std::isnan(*slot)) {
      const double x = m_phi(m_d.p[v]);
      *slot = std::abs(x) < kOnLevelSet ? 0.0 : x;  // on it: rounding must not invent crossings along it
    }
    return *slot;
  }
  bool in_region(uint32_t k) const {
    const auto& t = m_d.t[k];
    return !m_region || m_region((m_d.p[t[0]] + m_d.p[t[1]] + m_d.p[t[2]]) / 3.0);
  }
  int sign(uint32_t v) {
    const double x = value(v);
    return x > 0 ? 1 : (x < 0 ? -1 : 0);
  }
  // The vertex where the level set crosses edge ab (made once per edge).
  uint32_t crossing(uint32_t a, uint32_t b) {
    const uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
    auto it = m_split.find(key);
    if (it != m_split.end()) return it->second;
    // Bisection on the segment, oriented from the negative end (deterministic whichever face asks).
    const uint32_t lo_v = value(a) < 0 ? a : b, hi_v = value(a) < 0 ? b : a;
    glm::dvec2 lo = m_d.p[lo_v], hi = m_d.p[hi_v];
    const double len = glm::length(hi - lo);
    for (int it2 = 0; it2 < 200 && glm::length(hi - lo) > kRootRelativeTolerance * len; ++it2) {
      const glm::dvec2 m = 0.5 * (lo + hi);
      if (m_phi(m) < 0)
        lo = m;
      else
        hi = m;
    }
    const uint32_t id = uint32_t(m_d.p.size());
    m_d.p.push_back(0.5 * (lo + hi));
    m_d.locked.push_back(1);
    value(id) = 0.0;
    m_split.emplace(key, id);
    return id;
  }
  // A convex polygon of 3 or 4 vertices as triangles (a quad m_split along its shorter diagonal).
  void emit_convex(const std::vector<uint32_t>& poly, std::vector<std::array<uint32_t, 3>>& out) const {
    if (poly.size() == 3)
      out.push_back({poly[0], poly[1], poly[2]});
    else if (poly.size() == 4) {
      const double d02 = glm::length(m_d.p[poly[0]] - m_d.p[poly[2]]),
                   d13 = glm::length(m_d.p[poly[1]] - m_d.p[poly[3]]);
      if (d02 <= d13) {
        out.push_back({poly[0], poly[1], poly[2]});
        out.push_back({poly[0], poly[2], poly[3]});
      } else {
        out.push_back({poly[1], poly[2], poly[3]});
        out.push_back({poly[1], poly[3], poly[0]});
      }
    }
  }

  Domain& m_d;
  const std::function<double(glm::dvec2)>& m_phi;
  const std::function<bool(glm::dvec2)>& m_region;
  std::vector<uint32_t>* m_candidates = nullptr;
  std::vector<uint32_t> m_all;
  bool m_dense = true;
  std::vector<double> m_f_dense;
  std::unordered_map<uint32_t, double> m_f_sparse;
  std::unordered_map<uint64_t, uint32_t> m_split;  // edge (lower, higher vertex) -> its crossing vertex
};

}  // namespace

void cut_level_set(Domain& D, const std::function<double(glm::dvec2)>& phi, double snap_fraction, double h_max,
                   const std::function<bool(glm::dvec2)>& region, std::vector<uint32_t>* candidates) {
  LevelSetCut cut(D, phi, region, candidates);
  cut.snap_vertices(snap_fraction, h_max);
  const std::vector<uint8_t> done = cut.split_crossed();
  cut.make_conformal(done);
}

}  // namespace tapeline::geometry::mesh_steps
