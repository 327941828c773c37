// Template beautification: preparation, corner segmentation (dynamic programming over line/arc pieces),
// exact primitives and composites with corner/tangent joins, ranked candidates.
#include "tapeline/geometry/beautify.hpp"

#include "format.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <numbers>

namespace tapeline::geometry {

namespace {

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

using detail::fmt;

double deg(double rad) { return rad * 180.0 / kPi; }
glm::dvec2 perp(glm::dvec2 v) { return {-v.y, v.x}; }
double cross(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }
double wrap(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}
glm::dvec2 unit(glm::dvec2 v) {
  const double l = glm::length(v);
  return l > 0.0 ? v / l : glm::dvec2(1.0, 0.0);
}

std::vector<double> arc_lengths(std::span<const glm::dvec2> p) {
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + glm::length(p[i] - p[i - 1]);
  return s;
}


// Closest point of segment ab to p: its parameter t in [0, 1] and the distance.
struct SegmentHit {
  double t = 0.0;
  double distance = 0.0;
};
SegmentHit closest_on_segment(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 ab = b - a;
  const double l2 = glm::dot(ab, ab);
  const double t = l2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return {t, glm::length(p - (a + t * ab))};
}

double point_segment_distance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) { return closest_on_segment(p, a, b).distance; }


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
    for (auto i = m_start[std::size_t(c)]; i < m_start[std::size_t(c) + 1]; ++i) best = std::min(best, segment(p, m_items[i]));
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

// ---- Segmentation by dynamic programming -------------------------------------------------------------

struct Moments {
  double n = 0, x = 0, y = 0, xx = 0, xy = 0, yy = 0, xz = 0, yz = 0, z = 0, zz = 0;
  Moments operator-(const Moments& o) const {
    return {n - o.n, x - o.x, y - o.y, xx - o.xx, xy - o.xy, yy - o.yy, xz - o.xz, yz - o.yz, z - o.z, zz - o.zz};
  }
};

double line_sse(const Moments& m) {
  const double mx = m.x / m.n, my = m.y / m.n;
  const double cxx = m.xx / m.n - mx * mx, cyy = m.yy / m.n - my * my, cxy = m.xy / m.n - mx * my;
  const double half = 0.5 * (cxx - cyy);
  const double lmin = 0.5 * (cxx + cyy) - std::sqrt(half * half + cxy * cxy);
  return std::max(0.0, m.n * lmin);
}

// Kasa circle from moments; the algebraic residual divided by (2R)^2 approximates the geometric SSE.
// Good enough to decide where pieces start and end; the final arcs are fitted properly.
struct KasaResult {
  double sse = kInf;
  double radius = kInf;
  glm::dvec2 center{0.0};
};
KasaResult kasa_sse(const Moments& m) {
  // [xx xy x; xy yy y; x y n] [D E F]^T = -[xz yz z]^T, solved with the adjugate of the symmetric matrix.
  const double a00 = m.xx, a01 = m.xy, a02 = m.x, a11 = m.yy, a12 = m.y, a22 = m.n;
  const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
  const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
  const double det = a00 * c00 + a01 * c01 + a02 * c02;
  if (!(std::abs(det) > 1e-18)) return {};
  const double b0 = -m.xz, b1 = -m.yz, b2 = -m.z;
  const double d = (c00 * b0 + c01 * b1 + c02 * b2) / det;
  const double e = (c01 * b0 + c11 * b1 + c12 * b2) / det;
  const double f = (c02 * b0 + c12 * b1 + c22 * b2) / det;
  const double r2 = 0.25 * (d * d + e * e) - f;
  if (!(r2 > 0.0)) return {};
  const double alg = m.zz + d * m.xz + e * m.yz + f * m.z;
  return {.sse = std::max(0.0, alg) / (4.0 * r2), .radius = std::sqrt(r2), .center = {-0.5 * d, -0.5 * e}};
}

struct Segmentation {
  std::vector<std::size_t> breaks;  // indices into the segmented sequence, first 0, last n-1
  std::vector<bool> arc;            // per segment
  double sse = 0.0;                 // sum over points, normalised units
  double max_deviation = 0.0;       // largest distance of a point to its piece's fit, normalised units
};

// What a split into k pieces costs: its mean squared deviation (with the arc penalties, normalised units)
// plus split_gain² per piece.
double split_objective(double sse, std::size_t n, std::size_t k, const BeautifyOptions& o) {
  return sse / double(n) + o.split_gain * o.split_gain * double(k);
}

// Optimal splits of `pts` (already normalised by size) into k = 1..kmax pieces.
std::vector<std::optional<Segmentation>> segment_all(std::span<const glm::dvec2> pts, std::size_t kmax,
                                                     const BeautifyOptions& o, bool allow_arcs = true) {
  const std::size_t n = pts.size();
  std::vector<Moments> prefix(n + 1);

  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = pts[i];
    const double z = p.x * p.x + p.y * p.y;
    Moments m = prefix[i];
    m.n += 1;
    m.x += p.x;
    m.y += p.y;
    m.xx += p.x * p.x;
    m.xy += p.x * p.y;
    m.yy += p.y * p.y;
    m.xz += p.x * z;
    m.yz += p.y * z;
    m.z += z;
    m.zz += z * z;
    prefix[i + 1] = m;
  }
  constexpr std::size_t kMinGap = 2;  // a piece spans at least 3 points
  // Objective: mean squared deviation (in size^2) + split_gain^2 per segment; an arc must lower its own
  // piece's mean squared deviation by arc_gain^2 below the line's.
  const double arc_gain2 = o.arc_gain * o.arc_gain;
  // Scratch kept per thread: at ~n² = 14,400 entries these would otherwise go back to the system on every
  // call (glibc trims the heap top) and page-fault in again, costing more than the search itself.
  thread_local std::vector<double> cost;
  thread_local std::vector<char> is_arc;
  cost.assign(n * n, kInf);
  is_arc.assign(n * n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + kMinGap; j < n; ++j) {
      const Moments m = prefix[j + 1] - prefix[i];
      const double ls = line_sse(m);
      double c = ls;
      // An arc costs at least its gain term: it can only win where the line leaves more than that.
      if (allow_arcs && j - i >= 4 && ls > double(j - i + 1) * arc_gain2) {
        const auto k = kasa_sse(m);
        const double arc_cost = k.sse + double(j - i + 1) * arc_gain2;
        if (arc_cost < ls && k.radius < o.arc_max_radius_fraction) {
          c = arc_cost;
          is_arc[i * n + j] = 1;
        }
      }
      cost[i * n + j] = c;
    }
  }
  kmax = std::min(kmax, (n - 1) / kMinGap);
  std::vector<std::optional<Segmentation>> out(kmax + 1);
  std::vector<double> prev(n, kInf), cur(n, kInf);
  std::vector<std::vector<std::size_t>> back(kmax + 1, std::vector<std::size_t>(n, 0));
  for (std::size_t j = 0; j < n; ++j) prev[j] = cost[j];  // k = 1: from 0 to j
  auto record = [&](std::size_t k, const std::vector<double>& best) {
    if (!(best[n - 1] < kInf)) return;
    Segmentation s;
    s.sse = best[n - 1];
    std::vector<std::size_t> b{n - 1};
    std::size_t j = n - 1;
    for (std::size_t kk = k; kk > 1; --kk) {
      j = back[kk][j];
      b.push_back(j);
    }
    b.push_back(0);
    std::reverse(b.begin(), b.end());
    s.breaks = b;
    for (std::size_t q = 0; q + 1 < b.size(); ++q) {
      const bool arc = is_arc[b[q] * n + b[q + 1]] != 0;
      s.arc.push_back(arc);
      const Moments m = prefix[b[q + 1] + 1] - prefix[b[q]];
      if (arc) {
        const auto c = kasa_sse(m);
        for (std::size_t i = b[q]; i <= b[q + 1]; ++i)
          s.max_deviation = std::max(s.max_deviation, std::abs(glm::length(pts[i] - c.center) - c.radius));
      } else {
        const glm::dvec2 mean(m.x / m.n, m.y / m.n);
        const double cxx = m.xx / m.n - mean.x * mean.x, cyy = m.yy / m.n - mean.y * mean.y;
        const double cxy = m.xy / m.n - mean.x * mean.y;
        const double angle = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
        const glm::dvec2 normal(-std::sin(angle), std::cos(angle));
        for (std::size_t i = b[q]; i <= b[q + 1]; ++i)
          s.max_deviation = std::max(s.max_deviation, std::abs(glm::dot(pts[i] - mean, normal)));
      }
    }
    out[k] = std::move(s);
  };
  record(1, prev);
  // The caller picks the k minimising sse / n + split_gain² k, uses its neighbour k + 1, and the fewest
  // pieces within corner_max_deviation_fraction: once all of those are known and split_gain² k alone
  // exceeds the best objective, no larger k can matter, and the search stops.
  const double gain2 = o.split_gain * o.split_gain;
  double best_j = out[1] ? split_objective(out[1]->sse, n, 1, o) : kInf;
  std::size_t best_k = 1;
  bool dev_found = false;
  for (std::size_t k = 2; k <= kmax; ++k) {
    if (k >= best_k + 2 && dev_found && gain2 * double(k) > best_j) break;
    std::fill(cur.begin(), cur.end(), kInf);
    for (std::size_t j = k * kMinGap; j < n; ++j) {
      double best = kInf;
      std::size_t arg = 0;
      for (std::size_t i = (k - 1) * kMinGap; i + kMinGap <= j; ++i) {
        if (!(prev[i] < kInf)) continue;
        const double c = prev[i] + cost[i * n + j];
        if (c < best) {
          best = c;
          arg = i;
        }
      }
      cur[j] = best;
      back[k][j] = arg;
    }
    record(k, cur);
    if (out[k]) {
      const double j = split_objective(out[k]->sse, n, k, o);
      if (j < best_j) {
        best_j = j;
        best_k = k;
      }
      dev_found = dev_found || out[k]->max_deviation <= o.corner_max_deviation_fraction;
    }
    std::swap(prev, cur);
  }
  return out;
}

// The split count split_objective picks, over k >= k_min (0 when none).
std::size_t best_split(const std::vector<std::optional<Segmentation>>& segs, std::size_t n, const BeautifyOptions& o,
                       std::size_t k_min = 1) {
  double best_j = kInf;
  std::size_t best_k = 0;
  for (std::size_t k = k_min; k < segs.size(); ++k) {
    if (!segs[k]) continue;
    const double j = split_objective(segs[k]->sse, n, k, o);
    if (j < best_j) {
      best_j = j;
      best_k = k;
    }
  }
  return best_k;
}

// Degrees between two directions (any lengths).
double turn_deg(glm::dvec2 u, glm::dvec2 v) {
  return deg(std::acos(std::clamp(glm::dot(unit(u), unit(v)), -1.0, 1.0)));
}

// Hooks at the ends of a split of `pts` (breaks index it): a first or last piece shorter than
// hook_fraction of the length turning at least hook_min_turn_deg into its neighbour (which must be a line
// when `off_a_line`). Returns the break indices the kept part runs between (0 and pts.size() - 1: none).
std::pair<std::size_t, std::size_t> hook_ends(std::span<const glm::dvec2> pts, const Segmentation& split,
                                              const BeautifyOptions& o, bool off_a_line) {
  const auto& b = split.breaks;
  const auto s = arc_lengths(pts);
  auto turn_at = [&](std::size_t bi) { return turn_deg(pts[b[bi]] - pts[b[bi - 1]], pts[b[bi + 1]] - pts[b[bi]]); };
  std::size_t first = 0, last = pts.size() - 1;
  if (b.size() < 3) return {first, last};
  if (s[b[1]] < o.hook_fraction * s.back() && turn_at(1) >= o.hook_min_turn_deg && !(off_a_line && split.arc[1]))
    first = b[1];
  if (s.back() - s[b[b.size() - 2]] < o.hook_fraction * s.back() && turn_at(b.size() - 2) >= o.hook_min_turn_deg &&
      !(off_a_line && split.arc[split.arc.size() - 2]))
    last = b[b.size() - 2];
  return {first, last};
}

// Total turning of a sampled curve, radians: absolute (how much it bends) or signed (waves cancel).
double turning(std::span<const glm::dvec2> pts, bool signed_sum) {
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

// ---- Composite construction ---------------------------------------------------------------------------

struct Piece {
  bool arc = false;
  LineFit line;
  CircleFit circle;
  glm::dvec2 p0{0.0}, p1{0.0};  // fitted end points
  glm::dvec2 t0{0.0}, t1{0.0};  // unit tangents at the ends, drawing direction
};

glm::dvec2 arc_tangent(double angle, double sign) { return sign * glm::dvec2(-std::sin(angle), std::cos(angle)); }

struct ExactArc {
  glm::dvec2 center{0.0};
  double radius = 0.0, start = 0.0, sweep = 0.0;
};

double sweep_towards(glm::dvec2 c, glm::dvec2 p, glm::dvec2 q, double sign) {
  double d = wrap(std::atan2(q.y - c.y, q.x - c.x) - std::atan2(p.y - c.y, p.x - c.x));
  if (sign > 0 && d < 0) d += 2.0 * kPi;
  if (sign < 0 && d > 0) d -= 2.0 * kPi;
  return d;
}

// Arc from p with unit tangent t there, through q. Nullopt when q is (nearly) on the tangent line.
std::optional<ExactArc> arc_tangent_through(glm::dvec2 p, glm::dvec2 t, glm::dvec2 q) {
  const glm::dvec2 n = perp(t), w = q - p;
  const double denom = 2.0 * glm::dot(w, n);
  if (std::abs(denom) < 1e-9 * glm::dot(w, w) + 1e-300) return std::nullopt;
  const double r = glm::dot(w, w) / denom;
  ExactArc a;
  a.center = p + r * n;
  a.radius = std::abs(r);
  a.start = std::atan2(p.y - a.center.y, p.x - a.center.x);
  a.sweep = sweep_towards(a.center, p, q, r > 0 ? 1.0 : -1.0);
  return a;
}

ExactArc arc_through_with_radius(glm::dvec2 p, glm::dvec2 q, double radius, glm::dvec2 fitted_center, double sign) {
  const double d = glm::length(q - p);
  const double r = std::max(radius, 0.5 * d * (1.0 + 1e-9));
  const double h = std::sqrt(std::max(0.0, r * r - 0.25 * d * d));
  const glm::dvec2 m = 0.5 * (p + q), n = perp(unit(q - p));
  const glm::dvec2 c1 = m + h * n, c2 = m - h * n;
  ExactArc a;
  a.center = glm::length(c1 - fitted_center) <= glm::length(c2 - fitted_center) ? c1 : c2;
  a.radius = r;
  a.start = std::atan2(p.y - a.center.y, p.x - a.center.x);
  a.sweep = sweep_towards(a.center, p, q, sign);
  return a;
}

std::vector<glm::dvec2> sample_arc(const ExactArc& a, std::size_t count) {
  std::vector<glm::dvec2> out;
  for (std::size_t i = 0; i < count; ++i) {
    const double t = a.start + a.sweep * double(i) / double(count - 1);
    out.push_back(a.center + a.radius * glm::dvec2(std::cos(t), std::sin(t)));
  }
  return out;
}

std::vector<glm::dvec2> sample_line(glm::dvec2 a, glm::dvec2 b, std::size_t count) {
  std::vector<glm::dvec2> out;
  for (std::size_t i = 0; i < count; ++i) out.push_back(glm::mix(a, b, double(i) / double(count - 1)));
  return out;
}

Candidate line_candidate(glm::dvec2 a, glm::dvec2 b, std::size_t samples) {
  Candidate c;
  c.kind = CandidateKind::line;
  const double len = glm::length(b - a);
  c.label = fmt("line %.1f mm", len);
  c.params = {{"x0_mm", a.x}, {"y0_mm", a.y}, {"x1_mm", b.x}, {"y1_mm", b.y}, {"length_mm", len},
              {"angle_deg", deg(std::atan2(b.y - a.y, b.x - a.x))}};
  c.points = sample_line(a, b, std::max<std::size_t>(2, samples));
  return c;
}

Candidate arc_candidate(const ExactArc& a, bool closed, std::size_t samples) {
  Candidate c;
  c.closed = closed;
  c.kind = closed ? CandidateKind::circle : CandidateKind::arc;
  c.label = closed ? fmt("circle R %.1f mm", a.radius) : fmt("arc R %.1f mm, %.0f°", a.radius, std::abs(deg(a.sweep)));
  c.params = {{"cx_mm", a.center.x}, {"cy_mm", a.center.y}, {"radius_mm", a.radius}};
  if (!closed) {
    c.params.push_back({"start_deg", deg(a.start)});
    c.params.push_back({"sweep_deg", deg(a.sweep)});
  }
  ExactArc s = a;
  if (closed) s.sweep = a.sweep >= 0 ? 2.0 * kPi : -2.0 * kPi;
  c.points = sample_arc(s, std::max<std::size_t>(3, samples));
  return c;
}

Candidate ellipse_candidate(const EllipseFit& e, bool closed, std::size_t samples) {
  Candidate c;
  c.closed = closed;
  c.kind = closed ? CandidateKind::ellipse : CandidateKind::elliptic_arc;
  c.label = closed ? fmt("ellipse %.1f × %.1f mm", e.semi_major_mm, e.semi_minor_mm)
                   : fmt("elliptic arc %.1f × %.1f mm, %.0f°", e.semi_major_mm, e.semi_minor_mm,
                         std::abs(deg(e.sweep_param)));
  c.params = {{"cx_mm", e.center.x},
              {"cy_mm", e.center.y},
              {"semi_major_mm", e.semi_major_mm},
              {"semi_minor_mm", e.semi_minor_mm},
              {"rotation_deg", deg(e.rotation_rad)}};
  double sweep = e.sweep_param;
  if (closed) {
    sweep = sweep >= 0 ? 2.0 * kPi : -2.0 * kPi;
  } else {
    c.params.push_back({"start_param_deg", deg(e.start_param)});
    c.params.push_back({"sweep_param_deg", deg(e.sweep_param)});
  }
  for (std::size_t i = 0; i < samples; ++i) c.points.push_back(e.point(e.start_param + sweep * double(i) / double(samples - 1)));
  return c;
}

struct Context {
  const BeautifyOptions& o;
  double size = 1.0;                    // mm, bounding-box diagonal
  FitOptions fit;                       // with the coverage tolerance in mm
  std::vector<glm::dvec2> scoring;      // prepared stroke points candidates are measured against
  SegmentGrid scoring_grid;             // over `scoring`, for "is this part of a candidate drawn?"
  SegmentGrid stroke_grid;              // over the fit samples (finer), for distances to the drawing
  std::vector<glm::dvec2> fit_points;   // the fit samples themselves
  double uncovered_tolerance_mm = 0.0;
};

// Builds the exact composite for one segmentation of the work sequence (in drawing order; closed: first ==
// last). `breaks` index into it; piece_points(from, to) gives prepared points of that span.
template <typename PiecePoints>
std::optional<Candidate> build_composite(const PiecePoints& piece_points, const std::vector<std::size_t>& breaks,
                                         const std::vector<bool>& arc, bool closed, const Context& cx) {
  const std::size_t k = breaks.size() - 1;
  assert(k >= 2 && arc.size() == k);
  std::vector<Piece> pieces(k);
  for (std::size_t i = 0; i < k; ++i) {
    const auto sub = piece_points(breaks[i], breaks[i + 1]);
    Piece& pc = pieces[i];
    if (arc[i]) {
      auto c = fit_circle(sub, cx.fit);
      if (c && c->radius_mm < cx.o.arc_max_radius_fraction * cx.size) {
        pc.arc = true;
        pc.circle = *c;
        const double sign = c->sweep_rad >= 0 ? 1.0 : -1.0;
        pc.p0 = c->point(c->start_rad);
        pc.p1 = c->point(c->start_rad + c->sweep_rad);
        pc.t0 = arc_tangent(c->start_rad, sign);
        pc.t1 = arc_tangent(c->start_rad + c->sweep_rad, sign);
      }
    }
    if (!pc.arc) {
      auto l = fit_line(sub, cx.fit);
      if (!l) return std::nullopt;
      pc.line = *l;
      pc.p0 = l->start;
      pc.p1 = l->end;
      pc.t0 = pc.t1 = unit(l->end - l->start);
    }
  }
  // Joins and junction points. Junction j is between piece j and piece j+1 (closed: k junctions).
  const std::size_t njoins = closed ? k : k - 1;
  std::vector<Join> joins(njoins);
  std::vector<glm::dvec2> junction(njoins);
  const double smooth_cos = std::cos(cx.o.smooth_join_deg * kPi / 180.0);
  for (std::size_t j = 0; j < njoins; ++j) {
    const Piece& a = pieces[j];
    const Piece& b = pieces[(j + 1) % k];
    const bool smooth = glm::dot(a.t1, b.t0) >= smooth_cos;
    joins[j] = (smooth && (a.arc || b.arc)) ? Join::tangent : Join::corner;
    junction[j] = 0.5 * (a.p1 + b.p0);
    if (!a.arc && !b.arc) {
      const double s = cross(a.t1, b.t0);
      if (std::abs(s) > kParallelSin) {
        // Intersection of the two lines.
        const double u = cross(b.p0 - a.p1, b.t0) / s;
        const glm::dvec2 x = a.p1 + u * a.t1;
        const double reach = 0.5 * std::min(a.line.length_mm, b.line.length_mm);
        if (glm::length(x - junction[j]) <= reach) junction[j] = x;
      }
    }
  }
  auto start_of = [&](std::size_t i) { return i == 0 ? (closed ? junction[k - 1] : pieces[0].p0) : junction[i - 1]; };
  auto end_of = [&](std::size_t i) { return (i == k - 1 && !closed) ? pieces[k - 1].p1 : junction[i]; };
  auto join_before = [&](std::size_t i) -> std::optional<Join> {
    if (i == 0) return closed ? std::optional(joins[k - 1]) : std::nullopt;
    return joins[i - 1];
  };
  auto join_after = [&](std::size_t i) -> std::optional<Join> {
    if (i == k - 1) return closed ? std::optional(joins[k - 1]) : std::nullopt;
    return joins[i];
  };
  auto prev_index = [&](std::size_t i) { return i == 0 ? k - 1 : i - 1; };
  auto next_index = [&](std::size_t i) { return i == k - 1 ? 0 : i + 1; };

  // Fillets: an arc between two lines with smooth joins on both sides is the exact fillet of the lines.
  std::vector<std::optional<ExactArc>> exact(k);
  for (std::size_t i = 0; i < k; ++i) {
    if (!pieces[i].arc || join_before(i) != Join::tangent || join_after(i) != Join::tangent) continue;
    const Piece& l1 = pieces[prev_index(i)];
    const Piece& l2 = pieces[next_index(i)];
    if (l1.arc || l2.arc || (!closed && (i == 0 || i == k - 1))) continue;
    const glm::dvec2 u1 = l1.t1, u2 = l2.t0;
    const double s = cross(u1, u2);
    if (std::abs(s) < kParallelSin) continue;
    const double sign = s > 0 ? 1.0 : -1.0;
    const glm::dvec2 n1 = sign * perp(u1), n2 = sign * perp(u2);
    const double r = pieces[i].circle.radius_mm;
    // (c - a1) . n1 = r and (c - a2) . n2 = r, with a1, a2 points on the lines.
    const double b1 = r + glm::dot(l1.p1, n1), b2 = r + glm::dot(l2.p0, n2);
    const double det = n1.x * n2.y - n1.y * n2.x;
    if (std::abs(det) < 1e-12) continue;
    const glm::dvec2 c((b1 * n2.y - b2 * n1.y) / det, (n1.x * b2 - n2.x * b1) / det);
    const glm::dvec2 t1 = c - r * n1, t2 = c - r * n2;
    // The tangent points must stay within the lines' drawn extents.
    if (glm::dot(t1 - l1.p0, u1) <= 0.0 || glm::dot(l2.p1 - t2, u2) <= 0.0) continue;
    const std::size_t jb = i == 0 ? k - 1 : i - 1;
    junction[jb] = t1;
    junction[i] = t2;
    ExactArc a{.center = c, .radius = r, .start = std::atan2(t1.y - c.y, t1.x - c.x), .sweep = 0.0};
    a.sweep = sweep_towards(c, t1, t2, sign);
    exact[i] = a;
  }
  // Lines between their end points; then arcs, tangent to a neighbouring line or the previous arc.
  Candidate comp;
  comp.kind = CandidateKind::composite;
  comp.closed = closed;
  comp.joins = joins;
  std::vector<Candidate> seg(k);
  std::vector<glm::dvec2> end_tangent(k), start_tangent(k);
  for (std::size_t i = 0; i < k; ++i) {
    if (pieces[i].arc) continue;
    seg[i] = line_candidate(start_of(i), end_of(i), 2);
    start_tangent[i] = end_tangent[i] = unit(end_of(i) - start_of(i));
  }
  std::vector<bool> built(k, false);
  for (std::size_t i = 0; i < k; ++i) built[i] = !pieces[i].arc;
  for (std::size_t i = 0; i < k; ++i) {
    if (!pieces[i].arc) continue;
    const Piece& pc = pieces[i];
    const glm::dvec2 p = start_of(i), q = end_of(i);
    const double sign = pc.circle.sweep_rad >= 0 ? 1.0 : -1.0;
    std::optional<ExactArc> a = exact[i];
    if (!a && join_before(i) == Join::tangent && built[prev_index(i)] && (i > 0 || closed))
      a = arc_tangent_through(p, end_tangent[prev_index(i)], q);
    if (!a && join_after(i) == Join::tangent && !pieces[next_index(i)].arc && (i + 1 < k || closed)) {
      if (auto r = arc_tangent_through(q, -start_tangent[next_index(i)], p)) {
        // Reverse it: from p to q.
        a = ExactArc{.center = r->center, .radius = r->radius, .start = r->start + r->sweep, .sweep = -r->sweep};
      }
    }
    if (!a) a = arc_through_with_radius(p, q, pc.circle.radius_mm, pc.circle.center, sign);
    seg[i] = arc_candidate(*a, false, 2);
    const double s = a->sweep >= 0 ? 1.0 : -1.0;
    start_tangent[i] = arc_tangent(a->start, s);
    end_tangent[i] = arc_tangent(a->start + a->sweep, s);
    built[i] = true;
    // Sample the arc densely enough to look round.
    seg[i].points = sample_arc(*a, std::max<std::size_t>(8, std::size_t(std::abs(a->sweep) / (2.0 * kPi) * 96.0)));
  }
  std::size_t lines = 0, arcs = 0;
  for (std::size_t i = 0; i < k; ++i) {
    (pieces[i].arc ? arcs : lines) += 1;
    const auto& pts_i = seg[i].points;
    comp.points.insert(comp.points.end(), comp.points.empty() ? pts_i.begin() : pts_i.begin() + 1, pts_i.end());
  }
  std::size_t tangents = 0, weak = 0, fillets = 0;
  for (const auto& e : exact) fillets += e ? 1u : 0u;
  for (auto j : joins) tangents += j == Join::tangent ? 1 : 0;
  for (std::size_t j = 0; j < njoins; ++j) {
    const Piece& a = pieces[j];
    const Piece& b = pieces[(j + 1) % k];
    if (!a.arc && !b.arc && deg(std::acos(std::clamp(glm::dot(a.t1, b.t0), -1.0, 1.0))) < cx.o.weak_corner_deg) ++weak;
  }
  std::string what;
  if (lines) what += fmt("%zu line%s", lines, lines > 1 ? "s" : "");
  if (arcs) what += fmt("%s%zu arc%s", lines ? " + " : "", arcs, arcs > 1 ? "s" : "");
  comp.label = fmt("%s%s%s", what.c_str(), closed ? ", closed" : "",
                   tangents ? fmt(", %zu tangent join%s", tangents, tangents > 1 ? "s" : "").c_str() : "");
  comp.params = {{"segment_count", double(k)}, {"line_count", double(lines)}, {"arc_count", double(arcs)},
                 {"tangent_joins", double(tangents)}, {"weak_corners", double(weak)},
                 {"fillet_count", double(fillets)}};
  comp.segments = std::move(seg);
  return comp;
}

// One exact piece of a line, arc, circle or composite candidate, read back from its parameters, so that
// scoring measures distances to the exact geometry (cheaply) instead of to its sampled polyline.
struct Element {
  bool arc = false;
  glm::dvec2 a{0.0}, b{0.0};    // end points (line: from a to b; arc: start and end)
  glm::dvec2 c{0.0};            // arc centre
  double r = 0.0;               // arc radius
  glm::dvec2 d0{0.0}, d1{0.0};  // arc: unit directions from the centre to its start and end
  double sign = 1.0;            // arc: +1 counter-clockwise
  bool full = false;            // arc: the whole circle
  bool big = false;             // arc: sweeps more than half a turn
};

void add_elements(const Candidate& c, std::vector<Element>& out, bool& exact) {
  const double to_rad = kPi / 180.0;
  switch (c.kind) {
    case CandidateKind::line:
      out.push_back({.a = {c.param("x0_mm"), c.param("y0_mm")}, .b = {c.param("x1_mm"), c.param("y1_mm")}});
      break;
    case CandidateKind::circle:
    case CandidateKind::arc: {
      Element e{.arc = true, .c = {c.param("cx_mm"), c.param("cy_mm")}, .r = c.param("radius_mm")};
      if (c.kind == CandidateKind::circle) {
        e.full = true;
      } else {
        const double s0 = c.param("start_deg") * to_rad, sw = c.param("sweep_deg") * to_rad;
        e.d0 = {std::cos(s0), std::sin(s0)};
        e.d1 = {std::cos(s0 + sw), std::sin(s0 + sw)};
        e.a = e.c + e.r * e.d0;
        e.b = e.c + e.r * e.d1;
        e.sign = sw >= 0 ? 1.0 : -1.0;
        e.big = std::abs(sw) > kPi;
        e.full = std::abs(sw) >= 2.0 * kPi;
      }
      out.push_back(e);
      break;
    }
    case CandidateKind::composite:
      for (const auto& s : c.segments) add_elements(s, out, exact);
      break;
    default:
      exact = false;
  }
}

double element_distance(const Element& e, glm::dvec2 p) {
  if (!e.arc) return point_segment_distance(p, e.a, e.b);
  const glm::dvec2 v = p - e.c;
  bool inside = e.full;
  if (!inside) {
    // Within the swept wedge: between d0 and d1 turning with `sign` (or outside the complementary wedge).
    const bool in_small = e.sign * cross(e.d0, v) >= 0.0 && e.sign * cross(v, e.d1) >= 0.0;
    const bool in_rest = e.sign * cross(e.d1, v) > 0.0 && e.sign * cross(v, e.d0) > 0.0;
    inside = e.big ? !in_rest : in_small;
  }
  if (inside) return std::abs(glm::length(v) - e.r);
  return std::min(glm::length(p - e.a), glm::length(p - e.b));
}

// Two composites of the same pieces whose every piece starts and ends within `tolerance` (mm) of the
// other's: one shape, found twice.
bool same_shape(const Candidate& a, const Candidate& b, double tolerance) {
  if (a.kind != CandidateKind::composite || b.kind != CandidateKind::composite) return false;
  if (a.closed != b.closed || a.segments.size() != b.segments.size()) return false;
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    const auto& p = a.segments[i].points;
    const auto& q = b.segments[i].points;
    if (a.segments[i].kind != b.segments[i].kind || p.empty() || q.empty()) return false;
    if (glm::length(p.front() - q.front()) > tolerance || glm::length(p.back() - q.back()) > tolerance) return false;
  }
  return true;
}

// Fills quality and score. `complexity` is the simplicity penalty of the candidate's kind.
void score(Candidate& c, double complexity, const Context& cx) {
  const auto& poly = c.points;
  std::vector<Element> elements;
  bool exact = true;
  add_elements(c, elements, exact);
  const SegmentGrid grid = exact ? SegmentGrid() : SegmentGrid(poly, cx.size / 24.0);
  double sum2 = 0.0, maxd = 0.0;
  std::size_t on = 0;
  // Beyond a quarter of the size a candidate is hopeless anyway: its distances are capped there.
  const double cap = kScoreDistanceCap * cx.size;
  for (const auto& p : cx.scoring) {
    double d = cap;
    if (exact) {
      for (const auto& e : elements) d = std::min(d, element_distance(e, p));
    } else {
      d = grid.nearest(p, cap);
    }
    sum2 += d * d;
    maxd = std::max(maxd, d);
    if (d <= cx.fit.coverage_tolerance_mm) ++on;
  }
  c.quality = {.rms_mm = std::sqrt(sum2 / double(cx.scoring.size())), .max_mm = maxd,
               .coverage = double(on) / double(cx.scoring.size())};
  // Fraction of the candidate's length that is far from anything drawn.
  // (Long candidate polylines are probed on at most kUncoveredProbes of their segments.)
  double total = 0.0, far = 0.0;
  const std::size_t stride = std::max<std::size_t>(1, poly.size() / kUncoveredProbes);
  for (std::size_t i = 0; i + 1 < poly.size(); i += stride) {
    const std::size_t j = std::min(i + stride, poly.size() - 1);
    double l = 0.0;
    for (std::size_t k = i; k < j; ++k) l += glm::length(poly[k + 1] - poly[k]);
    total += l;
    if (!cx.scoring_grid.within(0.5 * (poly[i] + poly[i + 1]), cx.uncovered_tolerance_mm)) far += l;
  }
  const double uncovered = total > 0.0 ? far / total : 0.0;
  c.score = cx.o.error_weight * c.quality.rms_mm / cx.size + complexity + cx.o.uncovered_weight * uncovered +
            cx.o.max_deviation_weight * std::max(0.0, c.quality.max_mm / cx.size - cx.o.corner_max_deviation_fraction);
}

// The rounded reading of a lines-only composite: every corner the drawing cuts by more than
// `fillet_min_fraction` of the size gets the fillet tangent to both lines whose middle passes where the
// drawing does (radius from the corner's distance to the stroke and the corner angle). Lines are trimmed
// to the tangent points, so every fillet joins tangentially (G1) by construction.
std::optional<Candidate> filleted(const Candidate& lines, const Context& cx) {
  const std::size_t k = lines.segments.size();
  if (k < 2) return std::nullopt;
  for (const auto& sgm : lines.segments)
    if (sgm.kind != CandidateKind::line) return std::nullopt;
  const bool closed = lines.closed;
  std::vector<glm::dvec2> a(k), b(k);
  for (std::size_t i = 0; i < k; ++i) {
    a[i] = lines.segments[i].points.front();
    b[i] = lines.segments[i].points.back();
  }
  // Refit each side to the drawing away from the corners (a rounded corner pulls a fitted side inwards),
  // then re-intersect neighbouring sides.
  {
    std::vector<std::vector<glm::dvec2>> side(k);
    const double keep_out = 0.25;  // fraction of each side's length at both ends left out
    for (const auto& q : cx.fit_points) {
      std::size_t best = 0;
      double bd = kInf, bt = 0.0;
      for (std::size_t i = 0; i < k; ++i) {
        const auto hit = closest_on_segment(q, a[i], b[i]);
        if (hit.distance < bd) {
          bd = hit.distance;
          best = i;
          bt = hit.t;
        }
      }
      if (bt > keep_out && bt < 1.0 - keep_out) side[best].push_back(q);
    }
    std::vector<glm::dvec2> dir(k), mid(k);
    for (std::size_t i = 0; i < k; ++i) {
      dir[i] = unit(b[i] - a[i]);
      mid[i] = 0.5 * (a[i] + b[i]);
      if (side[i].size() >= 4)
        if (auto f = fit_line(side[i], cx.fit)) {
          glm::dvec2 d = unit(f->end - f->start);
          if (glm::dot(d, dir[i]) < 0) d = -d;
          dir[i] = d;
          mid[i] = 0.5 * (f->start + f->end);
        }
    }
    auto meet = [&](std::size_t i, std::size_t j, glm::dvec2 fallback) {
      const double den = cross(dir[i], dir[j]);
      if (std::abs(den) < kParallelSin) return fallback;
      const double u = cross(mid[j] - mid[i], dir[j]) / den;
      return mid[i] + u * dir[i];
    };
    std::vector<glm::dvec2> na = a, nb = b;
    for (std::size_t j = 0; j + 1 < k || (closed && j < k); ++j) {
      const std::size_t i2 = (j + 1) % k;
      const glm::dvec2 x = meet(j, i2, b[j]);
      nb[j] = x;
      na[i2] = x;
    }
    if (!closed) {  // open ends: project the original ends onto the refitted sides
      na[0] = mid[0] + glm::dot(a[0] - mid[0], dir[0]) * dir[0];
      nb[k - 1] = mid[k - 1] + glm::dot(b[k - 1] - mid[k - 1], dir[k - 1]) * dir[k - 1];
    }
    a = na;
    b = nb;
  }
  struct Corner {
    bool used = false;
    ExactArc arc;
    glm::dvec2 t1{0.0}, t2{0.0};
  };
  std::vector<Corner> corners(k);
  std::size_t count = 0;
  double rmin = kInf, rmax = 0.0;
  const std::size_t njoin = closed ? k : k - 1;
  std::vector<double> trim_start(k, 0.0), trim_end(k, 0.0);
  for (std::size_t j = 0; j < njoin; ++j) {
    const std::size_t i2 = (j + 1) % k;
    const glm::dvec2 p = b[j];
    const glm::dvec2 u1 = unit(b[j] - a[j]), u2 = unit(b[i2] - a[i2]);
    const double phi = std::acos(std::clamp(glm::dot(-u1, u2), -1.0, 1.0));  // interior angle
    if (phi < 10.0 * kPi / 180.0 || phi > 170.0 * kPi / 180.0) continue;
    const double d = cx.stroke_grid.nearest(p);
    if (d < cx.o.fillet_min_fraction * cx.size) continue;
    double r = d / (1.0 / std::sin(phi / 2.0) - 1.0);
    double tlen = r / std::tan(phi / 2.0);
    const double room = 0.45 * std::min(glm::length(b[j] - a[j]), glm::length(b[i2] - a[i2]));
    if (tlen > room) {
      tlen = room;
      r = tlen * std::tan(phi / 2.0);
    }
    Corner c;
    c.used = true;
    c.t1 = p - u1 * tlen;
    c.t2 = p + u2 * tlen;
    const glm::dvec2 bis = unit(u2 - u1);
    const glm::dvec2 centre = p + bis * (r / std::sin(phi / 2.0));
    const double sign = cross(u1, u2) > 0 ? 1.0 : -1.0;
    c.arc = {.center = centre, .radius = r, .start = std::atan2(c.t1.y - centre.y, c.t1.x - centre.x), .sweep = 0.0};
    c.arc.sweep = sweep_towards(centre, c.t1, c.t2, sign);
    corners[j] = c;
    ++count;
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
  }
  if (count == 0) return std::nullopt;
  Candidate out;
  out.kind = CandidateKind::composite;
  out.closed = closed;
  for (std::size_t i = 0; i < k; ++i) {
    const std::size_t before = i == 0 ? (closed ? k - 1 : k) : i - 1;  // corner index ending at this line's start
    const glm::dvec2 s0 = before < k && corners[before].used ? corners[before].t2 : a[i];
    const glm::dvec2 s1 = corners[i].used ? corners[i].t1 : b[i];
    out.segments.push_back(line_candidate(s0, s1, 2));
    if (i + 1 < k || closed) out.joins.push_back(corners[i].used ? Join::tangent : Join::corner);
    if (corners[i].used) {
      Candidate arc = arc_candidate(corners[i].arc, false, 2);
      arc.points = sample_arc(corners[i].arc, std::max<std::size_t>(6, std::size_t(std::abs(corners[i].arc.sweep) / (2 * kPi) * 96)));
      out.segments.push_back(std::move(arc));
      if (i + 1 < k || closed) out.joins.push_back(Join::tangent);
    }
  }
  for (const auto& sgm : out.segments) {
    const auto& pts = sgm.points;
    out.points.insert(out.points.end(), out.points.empty() ? pts.begin() : pts.begin() + 1, pts.end());
  }
  out.label = rmax - rmin < 0.05 * rmax
                  ? fmt("%zu lines, %zu fillets R %.1f mm%s", k, count, 0.5 * (rmin + rmax), closed ? ", closed" : "")
                  : fmt("%zu lines, %zu fillets R %.1f–%.1f mm%s", k, count, rmin, rmax, closed ? ", closed" : "");
  out.params = {{"segment_count", double(out.segments.size())}, {"line_count", double(k)},
                {"arc_count", double(count)}, {"tangent_joins", double(2 * count)}, {"weak_corners", 0.0},
                {"fillet_count", double(count)}};
  return out;
}

// Index (into p) of the point closest to q among p[lo, hi).
std::pair<std::size_t, double> closest_in(std::span<const glm::dvec2> p, glm::dvec2 q, std::size_t lo, std::size_t hi) {
  std::size_t best = lo;
  double d = kInf;
  for (std::size_t i = lo; i < hi; ++i) {
    const double di = glm::length(p[i] - q);
    if (di < d) {
      d = di;
      best = i;
    }
  }
  return {best, d};
}

}  // namespace

std::string_view to_string(CandidateKind kind) {
  switch (kind) {
    case CandidateKind::line: return "line";
    case CandidateKind::circle: return "circle";
    case CandidateKind::arc: return "arc";
    case CandidateKind::ellipse: return "ellipse";
    case CandidateKind::elliptic_arc: return "elliptic_arc";
    case CandidateKind::composite: return "composite";
    case CandidateKind::freeform: return "freeform";
  }
  return "?";
}

double Candidate::param(std::string_view name) const {
  for (const auto& p : params)
    if (p.name == name) return p.value;
  return std::numeric_limits<double>::quiet_NaN();
}

const Candidate& cycle_next(CandidateList& list) {
  assert(!list.candidates.empty());
  list.current = (list.current + 1) % list.candidates.size();
  return list.candidates[list.current];
}

const Candidate& cycle_prev(CandidateList& list) {
  assert(!list.candidates.empty());
  list.current = (list.current + list.candidates.size() - 1) % list.candidates.size();
  return list.candidates[list.current];
}

tl::expected<CandidateList, std::string> beautify(const Stroke& stroke, const BeautifyOptions& o) {
  if (auto ok = check_stroke(stroke); !ok) return tl::unexpected(ok.error());
  std::vector<glm::dvec2> raw;
  raw.reserve(stroke.samples.size());
  for (const auto& s : stroke.samples) raw.push_back(s.position);

  // Preparation: even re-sampling, size.
  ResampleOptions prep = o.resample;
  prep.max_points = std::min(prep.max_points, std::max<std::size_t>(o.prepared_max_points, 16));
  const Resampled fine = resample(raw, prep);
  glm::dvec2 lo(kInf), hi(-kInf);
  for (const auto& p : fine.points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  Context cx{.o = o, .size = std::max(glm::length(hi - lo), 1e-9), .fit = {}, .scoring = {}};
  cx.fit.coverage_tolerance_mm = o.coverage_tolerance_fraction * cx.size;
  cx.fit.closed_sweep_turns = o.closed_sweep_turns;
  cx.uncovered_tolerance_mm = o.uncovered_tolerance_fraction * cx.size;
  const double h = fine.spacing_mm;
  SmoothOptions smooth = o.smooth;
  smooth.window_mm = std::max(smooth.window_mm, o.smooth_window_fraction * cx.size);

  // Closed? The end comes back near the start (allowing a small overshoot either way).
  const auto& P = fine.points;
  const std::size_t n = P.size();
  const std::size_t tail = std::max<std::size_t>(1, n * 35 / 100);
  const double gap = glm::length(P.back() - P.front());
  const auto [end_hit, end_d] = closest_in(P, P.back(), 0, tail);         // end near an early point
  const auto [start_hit, start_d] = closest_in(P, P.front(), n - tail, n);  // start near a late point
  const double close_tol = o.closed_gap_fraction * cx.size;
  // A closed outline is at least ~2 diagonals long (a circle: 2.2); a hooked line is not.
  const bool closed = n >= 8 && fine.length_mm > kClosedMinLengthRatio * cx.size && std::min({gap, end_d, start_d}) <= close_tol;
  std::size_t first = 0, last = n - 1;
  if (closed && start_d < gap && start_d <= end_d) last = start_hit;
  if (closed && end_d < gap && end_d < start_d) first = end_hit;

  // The sequence composites are built on, as indices into P: trimmed, for closed strokes rotated to start
  // at the sharpest turn and closed by repeating its first point.
  std::vector<std::size_t> widx;
  for (std::size_t i = first; i <= last; ++i) widx.push_back(i);
  const double coarse_spacing =
      std::max({o.segmentation_spacing_fraction * cx.size, h,
                fine.length_mm / double(std::max<std::size_t>(o.segmentation_max_points, 8) - 1)});
  // Coarse copy of a work sequence: every m-th prepared sample (they are evenly spaced), with its index.
  struct Coarse {
    std::vector<glm::dvec2> points;
    std::vector<std::size_t> work_index;
  };
  const auto stride = std::max<std::size_t>(1, std::size_t(std::llround(coarse_spacing / h)));
  auto coarse_of = [&](const std::vector<std::size_t>& idx) {
    Coarse c;
    for (std::size_t i = 0; i < idx.size(); i += stride) c.work_index.push_back(i);
    if (c.work_index.back() + stride / 2 >= idx.size() - 1 && c.work_index.size() > 1) c.work_index.pop_back();
    c.work_index.push_back(idx.size() - 1);
    for (auto i : c.work_index) c.points.push_back(P[idx[i]]);
    return c;
  };
  // A closed outline's hooks where the pen came down or lifted: as for open strokes (below), a short end
  // piece of its corner split turning sharply; they are left out of everything that follows.
  bool closed_hooks = false;
  for (int pass = 0; pass < 3 && closed && o.closed_hooks && widx.size() >= 16; ++pass) {
    bool trimmed = false;
    const auto c = coarse_of(widx);
    std::vector<glm::dvec2> q(c.points.size());
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = (c.points[i] - 0.5 * (lo + hi)) / cx.size;
    const auto split = segment_all(q, o.max_segments, o);
    // (Off a straight side: a short turn between arcs is the drawing's own shape.)
    if (const std::size_t k = best_split(split, q.size(), o); k >= 3) {
      const auto [b0, b1] = hook_ends(c.points, *split[k], o, true);
      const std::size_t f0 = c.work_index[b0], f1 = c.work_index[b1];
      if ((f0 > 0 || f1 < widx.size() - 1) && f1 >= f0 + 16) {
        widx = std::vector<std::size_t>(widx.begin() + std::ptrdiff_t(f0), widx.begin() + std::ptrdiff_t(f1) + 1);
        closed_hooks = trimmed = true;
      }
    }
    if (!trimmed) break;  // (a hook out and back is two pieces: the next pass takes the second)
  }
  // What the candidates are fitted to and measured against: all of the prepared stroke, or without the
  // hooks of a closed outline.
  const std::size_t keep_lo = closed_hooks ? widx.front() : 0, keep_hi = closed_hooks ? widx.back() : n - 1;
  const std::size_t kept = keep_hi - keep_lo + 1;
  if (closed && widx.size() >= 8) {
    const auto c = coarse_of(widx);
    const std::size_t m = c.points.size();
    std::size_t best = 0;
    double best_turn = -1.0;
    for (std::size_t i = 0; i + 1 < m; ++i) {  // the last coarse point is (nearly) the first
      const std::size_t mm = m - 1;
      const glm::dvec2 a = c.points[(i + mm - 2) % mm], q = c.points[i], d = c.points[(i + 2) % mm];
      const double turn = std::acos(std::clamp(glm::dot(unit(q - a), unit(d - q)), -1.0, 1.0));
      if (turn > best_turn) {
        best_turn = turn;
        best = i;
      }
    }
    const std::size_t rot = c.work_index[best];
    std::vector<std::size_t> r(widx.begin() + std::ptrdiff_t(rot), widx.end());
    r.insert(r.end(), widx.begin(), widx.begin() + std::ptrdiff_t(rot));
    r.push_back(r.front());
    widx = std::move(r);
  }

  // Corner segmentation on a coarse copy (normalised by size), hooks at open ends dropped.
  std::vector<std::optional<Segmentation>> segs;
  Coarse coarse;
  const glm::dvec2 centre = 0.5 * (lo + hi);
  std::size_t best_k = 1;
  std::vector<glm::dvec2> norm;
  for (int pass = 0; pass < 3; ++pass) {
    coarse = coarse_of(widx);
    norm.assign(coarse.points.size(), glm::dvec2(0.0));
    for (std::size_t i = 0; i < norm.size(); ++i) norm[i] = (coarse.points[i] - centre) / cx.size;
    segs = norm.size() >= 3 ? segment_all(norm, o.max_segments, o) : std::vector<std::optional<Segmentation>>{};
    best_k = std::max<std::size_t>(1, best_split(segs, norm.size(), o));
    if (closed || best_k < 2 || pass == 2) break;
    // Hooks: a short end piece turning sharply.
    const auto [b0, b1] = hook_ends(coarse.points, *segs[best_k], o, false);
    const std::size_t f0 = coarse.work_index[b0], f1 = coarse.work_index[b1];
    if (f0 == 0 && f1 == widx.size() - 1) break;
    if (f1 < f0 + 8) break;
    widx = std::vector<std::size_t>(widx.begin() + std::ptrdiff_t(f0), widx.begin() + std::ptrdiff_t(f1) + 1);
  }

  // Smoothing, once, pinned at the chosen corners; then the fits.
  std::vector<std::size_t> pins;
  if (best_k >= 2 && segs[best_k])
    for (auto b : segs[best_k]->breaks) pins.push_back(widx[coarse.work_index[b]]);
  const SavitzkyGolaySmoother smoother(P, h, pins, smooth);
  std::vector<glm::dvec2> smooth_cache(n);
  std::vector<char> smooth_done(n, 0);
  auto smoothed = [&](std::size_t i) {
    if (!smooth_done[i]) {
      smooth_cache[i] = smoother(i);
      smooth_done[i] = 1;
    }
    return smooth_cache[i];
  };
  auto smooth_subsample = [&](std::size_t count) {
    std::vector<glm::dvec2> out;
    if (kept <= count) {
      for (std::size_t i = keep_lo; i <= keep_hi; ++i) out.push_back(smoothed(i));
    } else {
      for (std::size_t i = 0; i < count; ++i) out.push_back(smoothed(keep_lo + i * (kept - 1) / (count - 1)));
    }
    return out;
  };
  cx.scoring = smooth_subsample(o.scoring_points);
  cx.scoring_grid = SegmentGrid(cx.scoring, cx.uncovered_tolerance_mm);
  const auto fit_pts = smooth_subsample(o.fit_points);
  cx.stroke_grid = SegmentGrid(fit_pts, cx.size / 32.0);
  cx.fit_points = fit_pts;
  // Composite pieces take evenly spaced smoothed samples of their own span of the work sequence.
  const auto piece_points = [&](std::size_t from, std::size_t to) {
    std::vector<glm::dvec2> out;
    const std::size_t count = std::min(to - from + 1, o.piece_fit_points);
    for (std::size_t i = 0; i < count; ++i)
      out.push_back(smoothed(widx[from + (count > 1 ? i * (to - from) / (count - 1) : 0)]));
    return out;
  };

  CandidateList list;
  const std::size_t ns = o.curve_samples;
  if (auto l = fit_line(fit_pts, cx.fit)) {
    // The segment covers the whole drawing (a line gone over twice, out and back, is still the line),
    // in the direction it was drawn.
    const glm::dvec2 dir = l->direction;
    double lo_t = kInf, hi_t = -kInf;
    for (const auto& p : fit_pts) {
      const double t = glm::dot(p - l->start, dir);
      lo_t = std::min(lo_t, t);
      hi_t = std::max(hi_t, t);
    }
    Candidate c = line_candidate(l->start + lo_t * dir, l->start + hi_t * dir, ns);
    score(c, o.segment_penalty, cx);
    list.candidates.push_back(std::move(c));
  }
  // "Shallow" by sweep (or, for any arc, elliptic or not, by its own total turning).
  auto shallow = [&](double sweep_rad) {
    const double sweep = std::abs(deg(sweep_rad));
    if (sweep >= o.shallow_arc_deg) return 0.0;
    if (sweep <= o.shallow_arc_full_deg) return o.shallow_arc_penalty;
    return o.shallow_arc_penalty * (o.shallow_arc_deg - sweep) / (o.shallow_arc_deg - o.shallow_arc_full_deg);
  };
  // A loop: the stroke closes, or turns (signed, so waves cancel) round once — not several times, as
  // spirals and looped scribbles do.
  const double signed_turn = turning(fit_pts, true);
  const bool loop = closed || (std::abs(signed_turn) >= o.closed_sweep_turns * 2.0 * kPi &&
                               std::abs(signed_turn) <= o.loop_max_turns * 2.0 * kPi);
  if (auto c = fit_circle(fit_pts, cx.fit); c && c->radius_mm < o.arc_max_radius_fraction * cx.size) {
    const bool full = c->closed || closed;
    const ExactArc a{.center = c->center, .radius = c->radius_mm, .start = c->start_rad, .sweep = c->sweep_rad};
    Candidate best = arc_candidate(a, full, ns);
    score(best, o.segment_penalty + o.circle_penalty + (full ? 0.0 : shallow(c->sweep_rad)), cx);
    list.candidates.push_back(std::move(best));
    // The other reading: the arc as drawn, or the whole circle of a generous arc.
    if (full ? std::abs(c->sweep_rad) < 2.0 * kPi : std::abs(c->sweep_rad) >= kPi) {
      Candidate other = arc_candidate(a, !full, ns);
      score(other, o.segment_penalty + o.circle_penalty + o.alternative_penalty + (full ? shallow(c->sweep_rad) : 0.0),
            cx);
      list.candidates.push_back(std::move(other));
    }
  }
  FitOptions ellipse_fit = cx.fit;
  ellipse_fit.max_iterations = o.ellipse_iterations;
  if (auto e = fit_ellipse(smooth_subsample(o.ellipse_fit_points), ellipse_fit);
      e && e->semi_major_mm < o.arc_max_radius_fraction * cx.size) {
    const bool full = e->closed || closed;
    const double flat = e->semi_minor_mm < o.flat_ellipse_ratio * e->semi_major_mm ? o.flat_ellipse_penalty : 0.0;
    Candidate best = ellipse_candidate(*e, full, ns);
    // A shallow elliptic arc is, like a shallow circular arc, a line drawn with a sag.
    score(best, o.segment_penalty + o.circle_penalty + o.ellipse_penalty + flat + (full ? 0.0 : shallow(turning(best.points, false))), cx);
    list.candidates.push_back(std::move(best));
    if (full ? std::abs(e->sweep_param) < 2.0 * kPi : std::abs(e->sweep_param) >= kPi) {
      Candidate other = ellipse_candidate(*e, !full, ns);
      score(other,
            o.segment_penalty + o.circle_penalty + o.ellipse_penalty + o.alternative_penalty + flat +
                (full ? shallow(turning(other.points, false)) : 0.0),
            cx);
      list.candidates.push_back(std::move(other));
    }
  }
  // Composites: the chosen segment count and its neighbours.
  // ... and the fewest pieces that follow the drawing within corner_max_deviation (a deliberate fillet).
  std::size_t dev_k = 0;
  for (std::size_t k = 2; k < segs.size() && dev_k == 0; ++k)
    if (segs[k] && segs[k]->max_deviation <= o.corner_max_deviation_fraction) dev_k = k;
  std::vector<std::size_t> ks{best_k, best_k + 1, best_k - 1};
  if (std::find(ks.begin(), ks.end(), dev_k) == ks.end()) ks.push_back(dev_k);
  std::vector<std::pair<std::vector<std::size_t>, std::vector<bool>>> built_splits;
  // Builds, scores and adds the composite of one segmentation (breaks index the coarse sequence).
  auto add_composite = [&](const std::vector<std::size_t>& coarse_breaks, const std::vector<bool>& arcs,
                           double extra = 0.0) {
    std::vector<std::size_t> breaks;
    for (auto b : coarse_breaks) breaks.push_back(coarse.work_index[b]);
    if (std::adjacent_find(breaks.begin(), breaks.end(), [](auto a, auto b) { return b <= a + 2; }) != breaks.end())
      return;
    // The same split read the same way twice is one candidate.
    for (const auto& [b, a] : built_splits)
      if (b == coarse_breaks && a == arcs) return;
    built_splits.emplace_back(coarse_breaks, arcs);
    auto c = build_composite(piece_points, breaks, arcs, closed, cx);
    if (!c) return;
    const double k = double(arcs.size());
    const double fillets = c->param("fillet_count");
    double shallow_arcs = 0.0;
    for (const auto& seg : c->segments)
      if (seg.kind == CandidateKind::arc) shallow_arcs += shallow(seg.param("sweep_deg") * kPi / 180.0);
    score(*c,
          o.segment_penalty * (k - fillets) + o.arc_segment_penalty * (c->param("arc_count") - fillets) +
              o.fillet_penalty * fillets + o.weak_corner_penalty * c->param("weak_corners") +
              o.composite_shallow_weight * shallow_arcs + extra,
          cx);
    // The same composite twice (corners found again a sample or two away) is one candidate: the better.
    for (auto& other : list.candidates)
      if (same_shape(other, *c, o.duplicate_tolerance_fraction * cx.size)) {
        if (c->score < other.score) other = std::move(*c);
        return;
      }
    list.candidates.push_back(std::move(*c));
  };
  for (std::size_t k : ks) {
    if (k < 2 || k >= segs.size() || !segs[k]) continue;
    // The segmentation as found, and for the chosen count (when it has arcs) its all-lines reading: the
    // same corners, straight sides — a hand-drawn side bulges.
    add_composite(segs[k]->breaks, segs[k]->arc);
    const bool has_arcs = k == best_k && std::find(segs[k]->arc.begin(), segs[k]->arc.end(), true) != segs[k]->arc.end();
    if (has_arcs) add_composite(segs[k]->breaks, std::vector<bool>(segs[k]->arc.size(), false));
  }
  // Polygon readings: the best split into lines only (hand-drawn sides bulge, so its corners may sit
  // elsewhere than the line-and-arc split's), and that polygon with its weak corners straightened (a bend
  // in a hand-drawn side is a slip, not a corner).
  if (norm.size() >= 3 && (o.polygon || o.simplified_polygon)) {
    const auto lines = segment_all(norm, o.max_segments, o, false);
    const std::size_t best_kl = best_split(lines, norm.size(), o, 2);
    // The best lines-only split itself: for closed strokes, and for open ones where it has no more pieces
    // than the line-and-arc split (more straight pieces than that is a curve drawn in lines).
    if (o.polygon && best_kl >= 2 && lines[best_kl] && (closed || best_kl <= best_k))
      add_composite(lines[best_kl]->breaks, std::vector<bool>(best_kl, false), o.polygon_penalty);
    if (o.simplified_polygon && best_kl >= 3 && lines[best_kl]) {
      std::vector<std::size_t> b = lines[best_kl]->breaks;
      bool merged = false;
      // Corners turning less than weak_corner_deg straightened, weakest first.
      for (bool again = true; again && b.size() >= 4;) {
        again = false;
        std::size_t pick = 0;
        double weakest = o.weak_corner_deg;
        for (std::size_t i = 1; i + 1 < b.size(); ++i) {
          const double turn = turn_deg(norm[b[i]] - norm[b[i - 1]], norm[b[i + 1]] - norm[b[i]]);
          if (turn < weakest) {
            weakest = turn;
            pick = i;
          }
        }
        if (pick) {
          b.erase(b.begin() + std::ptrdiff_t(pick));
          merged = again = true;
        }
      }
      if (merged && b.size() >= 3) add_composite(b, std::vector<bool>(b.size() - 1, false), o.simplified_polygon_penalty);
    }
  }
  // The rounded reading of the best lines-only composite.
  {
    const Candidate* best_lines = nullptr;
    for (const auto& c : list.candidates)
      if (c.kind == CandidateKind::composite && c.param("arc_count") == 0.0 && (!best_lines || c.score < best_lines->score))
        best_lines = &c;
    if (best_lines)
      if (auto f = filleted(*best_lines, cx)) {
        const double k = f->param("line_count"), fillets = f->param("fillet_count");
        score(*f, o.segment_penalty * k + o.fillet_penalty * fillets + o.weak_corner_penalty * best_lines->param("weak_corners"), cx);
        list.candidates.push_back(std::move(*f));
      }
  }
  // The free-form fallback, always offered.
  {
    const auto spline_pts = smooth_subsample(o.freeform_fit_points);
    // Hand jitter the smoothing removed: the spline need not follow it.
    double jitter2 = 0.0;
    const std::size_t probes = std::min<std::size_t>(kept, o.scoring_points);
    for (std::size_t i = 0; i < probes; ++i) {
      const std::size_t at = keep_lo + (probes > 1 ? i * (kept - 1) / (probes - 1) : 0);
      const glm::dvec2 d = P[at] - smoothed(at);
      jitter2 += glm::dot(d, d);
    }
    const double jitter = std::sqrt(jitter2 / double(probes));
    const double tolerance = std::max({o.freeform_tolerance_fraction * cx.size, o.freeform_jitter_factor * jitter, 1e-6});
    auto bs = fit_bspline(spline_pts, {.tolerance_mm = tolerance});
    Candidate c;
    c.kind = CandidateKind::freeform;
    c.closed = false;
    c.label = fmt("free-form B-spline, %zu control points", bs.spline.control.size());
    c.params = {{"degree", double(bs.spline.degree)}, {"control_points", double(bs.spline.control.size())},
                {"max_deviation_mm", bs.max_deviation_mm}};
    c.points = bs.spline.sample(std::max<std::size_t>(ns, 4 * bs.spline.control.size()));
    c.spline = std::move(bs.spline);
    score(c,
          o.freeform_penalty + o.freeform_control_penalty * double(c.spline->control.size()) +
              (loop ? o.closed_freeform_penalty : 0.0),
          cx);
    list.candidates.push_back(std::move(c));
  }
  std::stable_sort(list.candidates.begin(), list.candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
  // The simpler relative of a best conic comes next: ellipse -> circle, elliptic arc -> arc.
  if (list.candidates.size() > 2) {
    const auto best = list.candidates.front().kind;
    const auto relative = best == CandidateKind::ellipse        ? CandidateKind::circle
                          : best == CandidateKind::elliptic_arc ? CandidateKind::arc
                                                                : best;
    if (relative != best) {
      auto it = std::find_if(list.candidates.begin() + 1, list.candidates.end(),
                             [&](const Candidate& c) { return c.kind == relative; });
      if (it != list.candidates.end() && it->score <= list.candidates.front().score + o.relative_window)
        std::rotate(list.candidates.begin() + 1, it, it + 1);
    }
  }
  return list;
}

}  // namespace tapeline::geometry
