// The beautifier's steps and the vocabulary they share (internal to geometry/sketch): constants, small
// vector helpers, the segment grid, the scoring context, and one declaration per step:
//   segmentation.cpp     corner segmentation by dynamic programming over line / arc pieces, hooks at the ends
//   composite.cpp        exact primitives and composites with corner / tangent joins, the filleted reading
//   score_candidate.cpp  a candidate's score against the drawing, duplicate shapes
//   beautify.cpp         the stages of beautify(): prepare, segment, smooth, fit, compose, rank
#pragma once

#include "tapeline/geometry/core/format.hpp"
#include "tapeline/geometry/sketch/beautify.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace tapeline::geometry::beautify_steps {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Two lines closer than this to parallel have no useful intersection: join them at the drawn position.
constexpr double kParallelSin = 0.087;  // sin(5°)
// A stroke shorter than this many bounding-box diagonals cannot be a closed outline (a circle is 2.2).
constexpr double kClosedMinLengthRatio = 1.6;
// Scoring caps point-to-candidate distances at this fraction of the stroke size (error term 3 × 0.25: far
// beyond any candidate worth showing), so hopeless candidates cost no more than good ones.
constexpr double kScoreDistanceCap = 0.25;
constexpr std::size_t kUncoveredProbes = 96;

inline double deg(double rad) { return rad * 180.0 / kPi; }
inline glm::dvec2 perp(glm::dvec2 v) { return {-v.y, v.x}; }
inline double cross(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }
inline double wrap(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}
inline glm::dvec2 unit(glm::dvec2 v) {
  const double l = glm::length(v);
  return l > 0.0 ? v / l : glm::dvec2(1.0, 0.0);
}

inline std::vector<double> arc_lengths(std::span<const glm::dvec2> p) {
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + glm::length(p[i] - p[i - 1]);
  return s;
}

// Closest point of segment ab to p: its parameter t in [0, 1] and the distance.
struct SegmentHit {
  double t = 0.0;
  double distance = 0.0;
};
inline SegmentHit closest_on_segment(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 ab = b - a;
  const double l2 = glm::dot(ab, ab);
  const double t = l2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return {t, glm::length(p - (a + t * ab))};
}

inline double point_segment_distance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  return closest_on_segment(p, a, b).distance;
}

// Uniform grid over a polyline's segments: nearest distance and "within r" queries in O(1) expected.
class SegmentGrid {
 public:
  SegmentGrid() = default;
  SegmentGrid(std::span<const glm::dvec2> poly, double cell) : m_poly(poly.begin(), poly.end()) {
    assert(!m_poly.empty());
    m_lo = m_poly[0];
    glm::dvec2 hi = m_poly[0];
    for (const auto& p : m_poly) {
      m_lo = glm::min(m_lo, p);
      hi = glm::max(hi, p);
    }
    const glm::dvec2 ext = hi - m_lo;
    m_cell = std::max({cell, ext.x / double(kMaxCells), ext.y / double(kMaxCells), 1e-12});
    m_nx = int(ext.x / m_cell) + 1;
    m_ny = int(ext.y / m_cell) + 1;
    m_start.assign(std::size_t(m_nx * m_ny) + 1, 0);
    const std::size_t segs = m_poly.size() > 1 ? m_poly.size() - 1 : 1;
    auto each_cell = [&](std::size_t s, auto&& f) {
      const glm::dvec2 a = m_poly[s], b = m_poly[std::min(s + 1, m_poly.size() - 1)];
      const int x0 = cx(std::min(a.x, b.x)), x1 = cx(std::max(a.x, b.x));
      const int y0 = cy(std::min(a.y, b.y)), y1 = cy(std::max(a.y, b.y));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) f(std::size_t(y * m_nx + x));
    };
    for (std::size_t s = 0; s < segs; ++s) each_cell(s, [&](std::size_t c) { ++m_start[c + 1]; });
    for (std::size_t c = 1; c < m_start.size(); ++c) m_start[c] += m_start[c - 1];
    m_items.resize(m_start.back());
    std::vector<std::uint32_t> fill(m_start.begin(), m_start.end() - 1);
    for (std::size_t s = 0; s < segs; ++s) each_cell(s, [&](std::size_t c) { m_items[fill[c]++] = std::uint32_t(s); });
  }

  // Distance to the polyline, or `cap` when it is farther than that (the search stops there).
  [[nodiscard]] double nearest(glm::dvec2 p, double cap = kInf) const {
    const int px = int(std::floor((p.x - m_lo.x) / m_cell)), py = int(std::floor((p.y - m_lo.y) / m_cell));
    if (px < 0 || py < 0 || px >= m_nx || py >= m_ny) return std::min(brute(p), cap);
    double best = kInf;
    for (int r = 0; r <= std::max(m_nx, m_ny); ++r) {
      if (double(r - 1) * m_cell >= cap) return std::min(best, cap);
      for (int y = py - r; y <= py + r; ++y) {
        if (y < 0 || y >= m_ny) continue;
        const bool edge_row = y == py - r || y == py + r;
        for (int x = px - r; x <= px + r; x += edge_row ? 1 : 2 * r) {
          if (x >= 0 && x < m_nx) best = std::min(best, in_cell(p, y * m_nx + x));
          if (r == 0) break;
        }
      }
      if (best <= double(r) * m_cell) break;
    }
    return best;
  }

  [[nodiscard]] bool within(glm::dvec2 p, double radius) const {
    const int x0 = std::max(0, int(std::floor((p.x - radius - m_lo.x) / m_cell)));
    const int x1 = std::min(m_nx - 1, int(std::floor((p.x + radius - m_lo.x) / m_cell)));
    const int y0 = std::max(0, int(std::floor((p.y - radius - m_lo.y) / m_cell)));
    const int y1 = std::min(m_ny - 1, int(std::floor((p.y + radius - m_lo.y) / m_cell)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if (in_cell(p, y * m_nx + x) <= radius) return true;
    return false;
  }

 private:
  static constexpr int kMaxCells = 64;  // per axis: bounds the grid's memory for long thin polylines
  int cx(double x) const { return std::clamp(int((x - m_lo.x) / m_cell), 0, m_nx - 1); }
  int cy(double y) const { return std::clamp(int((y - m_lo.y) / m_cell), 0, m_ny - 1); }
  double segment(glm::dvec2 p, std::size_t s) const {
    return point_segment_distance(p, m_poly[s], m_poly[std::min(s + 1, m_poly.size() - 1)]);
  }
  double in_cell(glm::dvec2 p, int c) const {
    double best = kInf;
    for (auto i = m_start[std::size_t(c)]; i < m_start[std::size_t(c) + 1]; ++i)
      best = std::min(best, segment(p, m_items[i]));
    return best;
  }
  double brute(glm::dvec2 p) const {
    double best = kInf;
    const std::size_t segs = m_poly.size() > 1 ? m_poly.size() - 1 : 1;
    for (std::size_t s = 0; s < segs; ++s) best = std::min(best, segment(p, s));
    return best;
  }
  std::vector<glm::dvec2> m_poly;
  glm::dvec2 m_lo{0.0};
  double m_cell = 1.0;
  int m_nx = 1, m_ny = 1;
  std::vector<std::uint32_t> m_start, m_items;
};

// Degrees between two directions (any lengths).
inline double turn_deg(glm::dvec2 u, glm::dvec2 v) {
  return deg(std::acos(std::clamp(glm::dot(unit(u), unit(v)), -1.0, 1.0)));
}

// Total turning of a sampled curve, radians: absolute (how much it bends) or signed (waves cancel).
inline double turning(std::span<const glm::dvec2> pts, bool signed_sum) {
  double t = 0.0;
  for (std::size_t i = 2; i < pts.size(); ++i) {
    const glm::dvec2 a = pts[i - 1] - pts[i - 2], b = pts[i] - pts[i - 1];
    if (glm::dot(a, a) > 0 && glm::dot(b, b) > 0) {
      const double d = std::atan2(cross(a, b), glm::dot(a, b));
      t += signed_sum ? d : std::abs(d);
    }
  }
  return t;
}

// ---- segmentation.cpp
struct Segmentation {
  std::vector<std::size_t> breaks;  // indices into the segmented sequence, first 0, last n-1
  std::vector<bool> arc;            // per segment
  double sse = 0.0;                 // sum over points, normalised units
  double max_deviation = 0.0;       // largest distance of a point to its piece's fit, normalised units
};

// What a split into k pieces costs: its mean squared deviation (with the arc penalties, normalised units)
// plus split_gain² per piece.
double split_objective(double sse, std::size_t n, std::size_t k, const BeautifyOptions& o);

// Optimal splits of `pts` (already normalised by size) into k = 1..kmax pieces.
std::vector<std::optional<Segmentation>> segment_all(std::span<const glm::dvec2> pts, std::size_t kmax,
                                                     const BeautifyOptions& o, bool allow_arcs = true);

// The split count split_objective picks, over k >= k_min (0 when none).
std::size_t best_split(const std::vector<std::optional<Segmentation>>& segs, std::size_t n, const BeautifyOptions& o,
                       std::size_t k_min = 1);

// Hooks at the ends of a split of `pts` (breaks index it): a first or last piece shorter than
// hook_fraction of the length turning at least hook_min_turn_deg into its neighbour (which must be a line
// when `off_a_line`). Returns the break indices the kept part runs between (0 and pts.size() - 1: none).
std::pair<std::size_t, std::size_t> hook_ends(std::span<const glm::dvec2> pts, const Segmentation& split,
                                              const BeautifyOptions& o, bool off_a_line);

// ---- composite.cpp
struct ExactArc {
  glm::dvec2 center{0.0};
  double radius = 0.0, start = 0.0, sweep = 0.0;
};

Candidate line_candidate(glm::dvec2 a, glm::dvec2 b, std::size_t samples);
Candidate arc_candidate(const ExactArc& a, bool closed, std::size_t samples);
Candidate ellipse_candidate(const EllipseFit& e, bool closed, std::size_t samples);

struct Context {
  const BeautifyOptions& o;
  double size = 1.0;                   // mm, bounding-box diagonal
  FitOptions fit;                      // with the coverage tolerance in mm
  std::vector<glm::dvec2> scoring;     // prepared stroke points candidates are measured against
  SegmentGrid scoring_grid;            // over `scoring`, for "is this part of a candidate drawn?"
  SegmentGrid stroke_grid;             // over the fit samples (finer), for distances to the drawing
  std::vector<glm::dvec2> fit_points;  // the fit samples themselves
  double uncovered_tolerance_mm = 0.0;
};

// Prepared points of a span [from, to] of the work sequence, for one composite piece's fit.
using PiecePoints = std::function<std::vector<glm::dvec2>(std::size_t, std::size_t)>;

// Builds the exact composite for one segmentation of the work sequence (in drawing order; closed: first ==
// last). `breaks` index into it; piece_points(from, to) gives prepared points of that span.
std::optional<Candidate> build_composite(const PiecePoints& piece_points, const std::vector<std::size_t>& breaks,
                                         const std::vector<bool>& arc, bool closed, const Context& cx);

// The rounded reading of a lines-only composite (see composite.cpp).
std::optional<Candidate> filleted(const Candidate& lines, const Context& cx);

// ---- score_candidate.cpp
// Fills quality and score. `complexity` is the simplicity penalty of the candidate's kind.
void score(Candidate& c, double complexity, const Context& cx);
// The same composite twice (corners found again a sample or two away).
bool same_shape(const Candidate& a, const Candidate& b, double tolerance);

}  // namespace tapeline::geometry::beautify_steps
