// Clean-up of the extracted curves (see finish_curves.hpp): smoothing, merging, length filter.
#include "finish_curves.hpp"

#include "feature_common.hpp"
#include "parallel_blocks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace tapeline::geometry::feature_steps {

namespace {

// One curve's smoothing passes (see smooth_curves).
void smooth_curve(RawCurve& c, int iterations, const ClosestPointIndex& closest) {
  if (c.type == FeatureCurveType::outline || c.exact) return;
  for (int it = 0; it < iterations; ++it) {
    std::vector<glm::dvec3> next = c.points;
    const std::size_t n = c.points.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (!c.closed && (i == 0 || i + 1 == n)) continue;
      const auto& a = c.points[(i + n - 1) % n];
      const auto& b = c.points[(i + 1) % n];
      next[i] = closest.closest(0.25 * a + 0.5 * c.points[i] + 0.25 * b).point;
    }
    c.points = std::move(next);
  }
}

// Along-curve smoothing passes, each point moved to the mesh's closest point to its neighbours' average
// (outlines and open curves' ends stay). The curves on `threads` threads (each curve's passes on one: the result
// does not depend on their number).
void smooth_curves(std::vector<RawCurve>& curves, int iterations, const ClosestPointIndex& closest, int threads) {
  detail::parallel_blocks(curves.size(), threads, 1, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t ci = begin; ci < end; ++ci) smooth_curve(curves[ci], iterations, closest);
  });
}

// The points of the curves accepted so far, hashed in cells twice the merge distance: a point's neighbours
// within it lie in the 2 x 2 x 2 cells on its nearer sides.
class AcceptedPoints {
 public:
  explicit AcceptedPoints(double merge_distance_mm)
      : m_merge(merge_distance_mm), m_cell(2.0 * std::max(merge_distance_mm, 1e-6)) {}

  [[nodiscard]] bool near(const glm::dvec3& p) const {
    const auto c = cell(p);
    glm::i64vec3 side;  // the nearer neighbouring cell per axis
    for (int a = 0; a < 3; ++a) side[a] = p[a] - double(c[a]) * m_cell < 0.5 * m_cell ? -1 : 1;
    for (int k = 0; k < 8; ++k) {
      const auto it = m_hash.find(key(c + glm::i64vec3(k & 1 ? side.x : 0, k & 2 ? side.y : 0, k & 4 ? side.z : 0)));
      if (it == m_hash.end()) continue;
      for (auto i : it->second)
        if (glm::length(m_points[i] - p) <= m_merge) return true;
    }
    return false;
  }
  void add(const glm::dvec3& p) {
    m_hash[key(cell(p))].push_back(uint32_t(m_points.size()));
    m_points.push_back(p);
  }

 private:
  [[nodiscard]] glm::i64vec3 cell(const glm::dvec3& p) const {
    return glm::i64vec3(int64_t(std::floor(p.x / m_cell)), int64_t(std::floor(p.y / m_cell)),
                        int64_t(std::floor(p.z / m_cell)));
  }
  static int64_t key(glm::i64vec3 c) { return (c.x * 73856093) ^ (c.y * 19349663) ^ (c.z * 83492791); }

  double m_merge;  // mm
  double m_cell;   // mm
  std::vector<glm::dvec3> m_points;
  std::unordered_map<int64_t, std::vector<uint32_t>> m_hash;
};

// Runs of a curve's points not covered by accepted curves, each reaching to the covered point beside it (a
// boundary that ends on the outline keeps its last edge), with the length of the uncovered run alone (what
// min_length_mm applies to).
struct UncoveredPieces {
  std::vector<std::vector<glm::dvec3>> pieces;
  std::vector<double> own_lengths;  // mm
  bool whole = false;               // nothing was covered
};

UncoveredPieces uncovered_pieces(const RawCurve& c, const AcceptedPoints& accepted) {
  UncoveredPieces out;
  const std::size_t n = c.points.size();
  std::vector<char> cov(n, 0);
  std::size_t covered = 0;
  if (c.type != FeatureCurveType::outline)
    for (std::size_t i = 0; i < n; ++i) {
      cov[i] = accepted.near(c.points[i]);
      covered += cov[i] ? 1u : 0u;
    }
  for (std::size_t i = 0; i < n;) {
    if (cov[i]) {
      ++i;
      continue;
    }
    auto& piece = out.pieces.emplace_back();
    if (i > 0) piece.push_back(c.points[i - 1]);
    const std::size_t first = i;
    double own = 0.0;
    for (; i < n && !cov[i]; ++i) {
      if (i > first) own += glm::length(c.points[i] - c.points[i - 1]);
      piece.push_back(c.points[i]);
    }
    if (i < n) piece.push_back(c.points[i]);
    out.own_lengths.push_back(own);
  }
  out.whole = covered == 0;
  return out;
}

// Points inserted on every segment longer than max_mm (the originals kept), so that coverage by accepted
// curves, tested per point, sees a long mesh edge's interior (a coarse mesh's crease between two junction
// vertices that other creases reach). For the crease chains, which run along long edges of coarse meshes.
void densify_segments(RawCurve& c, double max_mm) {
  const std::size_t n = c.points.size();
  if (n < 2 || !(max_mm > 0.0)) return;
  std::vector<glm::dvec3> out;
  out.reserve(n);
  const std::size_t segs = c.closed ? n : n - 1;
  for (std::size_t i = 0; i < segs; ++i) {
    const glm::dvec3 a = c.points[i], b = c.points[(i + 1) % n];
    out.push_back(a);
    const auto k = std::size_t(std::ceil(glm::length(b - a) / max_mm));
    for (std::size_t j = 1; j < k; ++j) out.push_back(glm::mix(a, b, double(j) / double(k)));
  }
  if (!c.closed) out.push_back(c.points.back());
  c.points = std::move(out);
}

}  // namespace

void finish_curves(std::vector<RawCurve>& curves, const FeatureOptions& o, FeatureCurveSet& set,
                   const ClosestPointIndex* closest) {
  if (closest) smooth_curves(curves, o.smoothing_iterations, *closest, o.threads);
  for (auto& c : curves)
    if (c.exact) densify_segments(c, o.merge_distance_mm);
  // Outlines first, then exact creases, then longest first; stretches of a curve within merge distance of accepted ones
  // go.
  std::vector<double> lengths(curves.size());
  std::vector<std::size_t> order(curves.size());
  for (std::size_t i = 0; i < curves.size(); ++i) {
    lengths[i] = polyline_length(curves[i].points, curves[i].closed);
    order[i] = i;
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const bool oa = curves[a].type == FeatureCurveType::outline, ob = curves[b].type == FeatureCurveType::outline;
    if (oa != ob) return oa;
    if (curves[a].exact != curves[b].exact) return curves[a].exact;
    return lengths[a] > lengths[b];
  });
  AcceptedPoints accepted(o.merge_distance_mm);
  int next_id = int(set.curves.size());
  for (std::size_t ci : order) {
    auto& c = curves[ci];
    // A piece of a crease network (a side edge of a zig-zag crease, a short crease between two corners) is as
    // long as its network; only what the merge distance would cover anyway goes.
    const double own_min = c.exact && c.network_mm >= o.min_length_mm ? 2.0 * o.merge_distance_mm : o.min_length_mm;
    if (lengths[ci] < own_min) continue;
    UncoveredPieces un = uncovered_pieces(c, accepted);
    for (std::size_t k = 0; k < un.pieces.size(); ++k) {
      auto& piece = un.pieces[k];
      const bool closed = un.whole && c.closed;
      const double l = polyline_length(piece, closed);
      if ((un.whole ? l : un.own_lengths[k]) < own_min || piece.size() < 2) continue;
      for (const auto& p : piece) accepted.add(p);
      set.curves.push_back({.id = next_id++,
                            .type = c.type,
                            .closed = closed,
                            .points = std::move(piece),
                            .length_mm = l,
                            .fillet_radius_mm = c.radius});
    }
  }
}

}  // namespace tapeline::geometry::feature_steps
