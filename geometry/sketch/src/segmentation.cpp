// Corner segmentation by dynamic programming over line / arc pieces (see beautify_steps.hpp).
#include "beautify_steps.hpp"

namespace tapeline::geometry::beautify_steps {

namespace {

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

}  // namespace

double split_objective(double sse, std::size_t n, std::size_t k, const BeautifyOptions& o) {
  return sse / double(n) + o.split_gain * o.split_gain * double(k);
}

std::vector<std::optional<Segmentation>> segment_all(std::span<const glm::dvec2> pts, std::size_t kmax,
                                                     const BeautifyOptions& o, bool allow_arcs) {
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
                       std::size_t k_min) {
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

}  // namespace tapeline::geometry::beautify_steps
