// Length-weighted precision / recall of extracted curves against ground-truth curves, with a match
// tolerance: both sides are densified, every sample is matched to the nearest sample of the other side.
#pragma once

#include "tapeline/geometry/features/feature_curves.hpp"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

namespace tapeline::test {

struct MatchFigures {
  double precision = 0.0;         // extracted length within tolerance of the truth / extracted length
  double recall = 0.0;            // truth length within tolerance of the extraction / truth length
  double mean_distance_mm = 0.0;  // mean distance of matched extracted samples to the truth
  double extracted_mm = 0.0, truth_mm = 0.0;
};

// Samples every `step` mm of arc length along each polyline (closed: around the loop), so that each sample
// stands for the same length whatever the polyline's own spacing (a mesh-edge chain at 4M faces has points
// 0.35 mm apart, a resampled curve 1 mm). `next`, where given, gets each sample's successor on its curve
// (-1 at an open curve's end): the samples with their links are the polyline again, for distances to it.
inline std::vector<glm::dvec3> densify(const std::vector<std::vector<glm::dvec3>>& curves,
                                       const std::vector<bool>& closed, double step,
                                       std::vector<long long>* next_sample = nullptr) {
  std::vector<glm::dvec3> out;
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const auto& p = curves[c];
    const std::size_t n = p.size();
    const std::size_t first = out.size();
    const std::size_t segs = closed[c] && n > 2 ? n : (n ? n - 1 : 0);
    if (n == 1) out.push_back(p[0]);
    double at = 0.0, next = 0.0;  // arc length at the segment's start; of the next sample
    for (std::size_t i = 0; i < segs; ++i) {
      const glm::dvec3 a = p[i], b = p[(i + 1) % n];
      const double l = glm::length(b - a);
      for (; next <= at + l && l > 0.0; next += step) out.push_back(glm::mix(a, b, (next - at) / l));
      at += l;
    }
    // An open curve ends at its last point (at most a step after the last sample).
    if (!(closed[c] && n > 2) && n > 1 && out.size() > first && glm::length(out.back() - p.back()) > 0.0)
      out.push_back(p.back());
    if (next_sample) {
      for (std::size_t i = first; i < out.size(); ++i)
        next_sample->push_back(i + 1 < out.size() ? static_cast<long long>(i + 1) : -1);
      if (out.size() > first) next_sample->back() = closed[c] && n > 2 ? static_cast<long long>(first) : -1;
    }
  }
  return out;
}

inline double segment_distance(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 d = b - a;
  const double l2 = glm::dot(d, d);
  const double t = l2 > 0.0 ? std::clamp(glm::dot(p - a, d) / l2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * d));
}

// Samples of polylines (see densify) hashed for distance queries to the polylines themselves.
class PointHash {
 public:
  PointHash(const std::vector<glm::dvec3>& pts, const std::vector<long long>& next, double cell)
      : m_pts(pts), m_next(next), m_cell(cell) {
    for (std::size_t i = 0; i < pts.size(); ++i) m_map[key(cell_of(pts[i]))].push_back(i);
  }
  // Distance to the nearest polyline (over the segments from samples within radius + reach of p, reach:
  // the longest segment), or infinity beyond `radius`.
  [[nodiscard]] double nearest(const glm::dvec3& p, double radius, double reach) const {
    const glm::ivec3 c = cell_of(p);
    const int r = int(std::ceil((radius + reach) / m_cell));
    double best = std::numeric_limits<double>::infinity();
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const auto it = m_map.find(key(c + glm::ivec3(dx, dy, dz)));
          if (it == m_map.end()) continue;
          for (auto i : it->second) {
            best = std::min(best, glm::length(m_pts[i] - p));
            if (m_next[i] >= 0) best = std::min(best, segment_distance(p, m_pts[i], m_pts[std::size_t(m_next[i])]));
          }
        }
    return best <= radius ? best : std::numeric_limits<double>::infinity();
  }

 private:
  [[nodiscard]] glm::ivec3 cell_of(const glm::dvec3& p) const {
    return {int(std::floor(p.x / m_cell)), int(std::floor(p.y / m_cell)), int(std::floor(p.z / m_cell))};
  }
  static long long key(glm::ivec3 c) {
    return (static_cast<long long>(c.x) * 73856093LL) ^ (static_cast<long long>(c.y) * 19349663LL) ^
           (static_cast<long long>(c.z) * 83492791LL);
  }
  const std::vector<glm::dvec3>& m_pts;
  const std::vector<long long>& m_next;
  double m_cell;
  std::unordered_map<long long, std::vector<std::size_t>> m_map;
};

// Precision: the share of the extracted samples within `tolerance` of the truth polylines; recall: of the
// truth samples within it of the extracted polylines; the mean distance is over the matched extracted
// samples, to the truth polylines. Samples `step` mm apart along each (see densify): length-weighted.
inline MatchFigures match_curves(const std::vector<glm::dvec3>& extracted, const std::vector<long long>& extracted_next,
                                 const std::vector<glm::dvec3>& truth, const std::vector<long long>& truth_next,
                                 double tolerance, double step) {
  MatchFigures m;
  const PointHash th(truth, truth_next, tolerance), eh(extracted, extracted_next, tolerance);
  std::size_t matched = 0;
  double sum = 0.0;
  for (const auto& p : extracted) {
    const double d = th.nearest(p, tolerance, step);
    if (std::isfinite(d)) {
      ++matched;
      sum += d;
    }
  }
  std::size_t recalled = 0;
  for (const auto& p : truth) recalled += std::isfinite(eh.nearest(p, tolerance, step)) ? 1u : 0u;
  m.precision = extracted.empty() ? 0.0 : double(matched) / double(extracted.size());
  m.recall = truth.empty() ? 1.0 : double(recalled) / double(truth.size());
  m.mean_distance_mm = matched ? sum / double(matched) : 0.0;
  m.extracted_mm = double(extracted.size()) * step;
  m.truth_mm = double(truth.size()) * step;
  return m;
}

// The same for two sets of curves (anything with `points` and `closed`), densified at `step`.
template <typename Extracted, typename Truth>
MatchFigures match_curve_sets(const Extracted& extracted, const Truth& truth, double tolerance, double step) {
  auto dense = [&](const auto& curves, std::vector<long long>& next) {
    std::vector<std::vector<glm::dvec3>> pts;
    std::vector<bool> closed;
    for (const auto& c : curves) {
      pts.push_back(c.points);
      closed.push_back(c.closed);
    }
    return densify(pts, closed, step, &next);
  };
  std::vector<long long> en, tn;
  const auto e = dense(extracted, en);
  const auto t = dense(truth, tn);
  return match_curves(e, en, t, tn, tolerance, step);
}

// What any curves lying on the mesh can recall at best: the share of the truth (densified at `step`)
// that the mesh itself comes within `tolerance` of. A coarse triangulation's chords cut across a fillet
// and leave its boundaries farther than the tolerance from every mesh point.
struct MeshBound {
  double recall_bound = 0.0;      // truth within tolerance of the mesh / truth (length-weighted)
  double mean_distance_mm = 0.0;  // mean distance of the truth samples to the mesh
};
template <typename Truth>
MeshBound mesh_recall_bound(const tapeline::geometry::ClosestPointIndex& mesh, const Truth& truth, double tolerance,
                            double step) {
  std::size_t n = 0, near = 0;
  double sum = 0.0;
  for (const auto& c : truth)
    for (const auto& q : densify({c.points}, {c.closed}, step)) {
      const double d = mesh.closest(q).distance_mm;
      ++n;
      near += d <= tolerance ? 1u : 0u;
      sum += d;
    }
  if (n == 0) return {1.0, 0.0};
  return {double(near) / double(n), sum / double(n)};
}

}  // namespace tapeline::test
