// The line – arc – line cross-section fit (see section_fit.hpp): side lines, their corner, the arc's radius.
#include "section_fit.hpp"

#include "feature_common.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

namespace tapeline::geometry::feature_steps {

namespace {

// A side's total-least-squares line: centroid c, direction d.
struct SideLine {
  glm::dvec2 c{0.0}, d{1.0, 0.0};
  bool ok = false;
};

// The unit eigenvector of the larger eigenvalue of the covariance [[cxx, cxy], [cxy, cyy]]: (cos a, sin a) with
// a = atan2(2 cxy, cxx - cyy) / 2 in (-π/2, π/2], by the half-angle formulas (no trigonometric call; equal to
// rounding), the smaller of cos a and sin a from the larger (2 sin a cos a = sin 2a) where the formula cancels.
glm::dvec2 principal_direction(double cxx, double cxy, double cyy) {
  const double a = cxx - cyy, b = 2.0 * cxy, r = std::hypot(a, b);
  if (!(r > 0)) {
    const double ang = 0.5 * std::atan2(b, a);  // isotropic: atan2's own choice for (±0, ±0)
    return {std::cos(ang), std::sin(ang)};
  }
  const double c2 = a / r, s2 = b / r;  // cos 2a, sin 2a
  if (c2 >= 0) {
    const double c = std::sqrt(0.5 * (1.0 + c2));  // >= 1/√2
    return {c, s2 / (2.0 * c)};
  }
  const double s = std::copysign(std::sqrt(0.5 * (1.0 - c2)), b);  // |s| >= 1/√2, the sign of 2a's sine
  return {s2 / (2.0 * s), s};
}

// The points taken are copied to `side` (the caller's storage, reused) on the first pass; the centroid's, the
// covariance's and the extent's passes read only them.
template <typename Take>
SideLine fit_side_line(const std::vector<glm::dvec3>& pts, double reach, std::vector<glm::dvec3>& side, Take&& take) {
  SideLine l;
  side.resize(pts.size());
  std::size_t n = 0;
  for (const auto& q : pts) {
    side[n] = q;
    n += std::size_t(take(q));
  }
  side.resize(n);
  double w = 0, sx = 0, sy = 0;
  for (const auto& q : side) {
    w += q.z;
    sx += q.z * q.x;
    sy += q.z * q.y;
  }
  if (n < 4 || !(w > 0)) return l;
  l.c = {sx / w, sy / w};
  double cxx = 0, cxy = 0, cyy = 0;
  for (const auto& q : side) {
    const double dx = q.x - l.c.x, dy = q.y - l.c.y;
    cxx += q.z * dx * dx;
    cxy += q.z * dx * dy;
    cyy += q.z * dy * dy;
  }
  l.d = principal_direction(cxx, cxy, cyy);
  double lo = kInf, hi = -kInf;
  for (const auto& q : side) {
    const double a = glm::dot(glm::dvec2(q.x, q.y) - l.c, l.d);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  l.ok = hi - lo >= 0.25 * reach;
  return l;
}

// Where the two side lines meet, with the directions towards (d1) and away from (d2) the corner and the
// first side's normal towards the second (n1).
struct Corner {
  bool ok = false;
  glm::dvec2 x{0.0}, d1{0.0}, d2{0.0}, n1{0.0};
  double turn = 0.0;      // rad
  double tan_half = 0.0;  // tan(turn / 2)
};

Corner corner_of(const SideLine& L1, const SideLine& L2) {
  Corner k;
  const double den = L1.d.x * L2.d.y - L1.d.y * L2.d.x;
  if (std::abs(den) < std::sin(kMinTurnRad)) return k;
  const glm::dvec2 w = L2.c - L1.c;
  const double a1 = (w.x * L2.d.y - w.y * L2.d.x) / den;
  const glm::dvec2 X = L1.c + a1 * L1.d;
  glm::dvec2 d1 = L1.d;
  if (glm::dot(X - L1.c, d1) < 0) d1 = -d1;  // towards the corner
  glm::dvec2 d2 = L2.d;
  if (glm::dot(L2.c - X, d2) < 0) d2 = -d2;  // away from it
  const double turn = std::acos(std::clamp(glm::dot(d1, d2), -1.0, 1.0));
  if (turn < kMinTurnRad || turn > kPi - kMinTurnRad) return k;
  glm::dvec2 n1(-d1.y, d1.x);
  if (glm::dot(n1, d2) < 0) n1 = -n1;
  // tan(turn / 2) = sin turn / (1 + cos turn), the turn under π - kMinTurnRad.
  const double tan_half = std::abs(d1.x * d2.y - d1.y * d2.x) / (1.0 + std::clamp(glm::dot(d1, d2), -1.0, 1.0));
  return {.ok = true, .x = X, .d1 = d1, .d2 = d2, .n1 = n1, .turn = turn, .tan_half = tan_half};
}

// Summed squared distances of the points to the line – arc (radius r) – line through the corner, over the
// window of radius r_window (the same points for every r compared); weight and count sum what it saw.
double arc_cost(const std::vector<glm::dvec3>& pts, const Corner& k, double reach, double r, double r_window,
                double* weight, int* count) {
  const glm::dvec2 X = k.x, d1 = k.d1, d2 = k.d2, n1 = k.n1;
  const double dt = r * k.tan_half, dw = r_window * k.tan_half;
  const glm::dvec2 A = X - dt * d1, B = X + dt * d2, C = A + r * n1;
  const glm::dvec2 Aw = X - dw * d1, Bw = X + dw * d2;
  double sum = 0.0;
  for (const auto& q : pts) {
    const glm::dvec2 P(q.x, q.y);
    if (q.x < Aw.x - reach || glm::dot(P - Bw, d2) > reach) continue;
    if (weight) *weight += q.z;
    if (count) ++*count;
    double dist;
    if (glm::dot(P - A, d1) <= 0)
      dist = glm::dot(P - A, n1);
    else if (glm::dot(P - B, d2) >= 0)
      dist = glm::cross(glm::dvec3(d2, 0.0), glm::dvec3(P - B, 0.0)).z;
    else
      dist = glm::length(P - C) - r;
    sum += q.z * dist * dist;
  }
  return sum;
}

// The coarse scan's steps over [0, r_max].
constexpr int kScan = 24;
// CornerWindow::scan_costs agrees with cost() to this share of the window's summed squares (debug builds check).
[[maybe_unused]] constexpr double kScanAgreement = 1e-9;

// The radius search's cost, arc_cost(pts, k, reach, r, r) for any r in [0, r_cap]: the points that can lie in
// the window of some such r, each in the corner's frame (u along d1 from the corner, h along n1; u2, h2 the same
// for the second line), so that a radius tried costs a few operations per point, not the frames' products.
class CornerWindow {
 public:
  CornerWindow(const std::vector<glm::dvec3>& pts, const Corner& k, double reach, double r_cap)
      : m_k(k), m_reach(reach) {
    const glm::dvec2 X = k.x, d1 = k.d1, d2 = k.d2, n1 = k.n1;
    // A point outside the window at both ends of [0, r_cap] is outside it for every r between (both bounds
    // move monotonically with r).
    const double dw_cap = r_cap * k.tan_half;
    const double x_lim = X.x - (d1.x >= 0 ? dw_cap : 0.0) * d1.x - reach;
    m_points.reserve(pts.size());
    for (const auto& q : pts) {
      const glm::dvec2 v = glm::dvec2(q.x, q.y) - X;
      const double u2 = glm::dot(v, d2);
      if (q.x < x_lim || u2 - dw_cap > reach) continue;
      m_points.push_back({q.x, glm::dot(v, d1), glm::dot(v, n1), u2, d2.x * v.y - d2.y * v.x, q.z});
    }
  }
  [[nodiscard]] double cost(double r) const {
    const double dt = r * m_k.tan_half;
    const double x_lim = m_k.x.x - dt * m_k.d1.x - m_reach;
    double sum = 0.0;
    for (const Point& p : m_points) {
      if (p.x < x_lim || p.u2 - dt > m_reach) continue;
      // Before the arc on the first line, after it on the second, else on the arc (its centre at (-dt, r)).
      const double a1 = p.u1 + dt, a2 = p.u2 - dt;
      const double dist = a1 <= 0 ? p.h1 : (a2 >= 0 ? p.h2 : std::sqrt(a1 * a1 + (p.h1 - r) * (p.h1 - r)) - r);
      sum += p.w * dist * dist;
    }
    return sum;
  }

  // cost(r_max * k / kScan) for every k in [k_lo, k_hi] (0 <= k_lo <= k_hi <= kScan), into out[k]: the same sums
  // as cost() taken k by k, in another order (equal to rounding), with each point's tests done once. The arc's
  // tangent offset dt grows linearly with k, so each test holds for a range of k: the window's two bounds each
  // admit the point from some k on (or, where the first line points back, up to some k); it lies on the first line
  // up to one k, on the second up to another, on the arc beyond both. A line's share is the same over its range
  // (added once, by a difference array); only the arc's is computed at each k.
  void scan_costs(double r_max, int k_lo, int k_hi, std::array<double, kScan + 1>& out) const {
    assert(0 <= k_lo && k_lo <= k_hi && k_hi <= kScan);
    std::array<double, kScan + 2> diff{};  // the lines' shares: + at the range's first k, - after its last
    std::array<double, kScan + 1> radius{}, dt{};
    for (int k = k_lo; k <= k_hi; ++k) {
      radius[std::size_t(k)] = r_max * double(k) / kScan;  // as best_radius's cost(r) calls had it
      dt[std::size_t(k)] = radius[std::size_t(k)] * m_k.tan_half;
      out[std::size_t(k)] = 0.0;
    }
    const double c = r_max / kScan * m_k.tan_half;  // dt per step of k (> 0: the turn is at least kMinTurnRad)
    const double d1x = m_k.d1.x, x_lim0 = m_k.x.x - m_reach;
    const double lo_k = k_lo, hi_k = k_hi;
    // A bound's k, clamped to [k_lo - 1, k_hi + 1] (an infinite or huge quotient is off the scan either way).
    auto clamp_k = [&](double k) { return std::clamp(k, lo_k - 1.0, hi_k + 1.0); };
    for (const Point& p : m_points) {
      // In the window (cost()'s two tests): p.u2 - dt <= reach and p.x >= x_lim0 - dt * d1x.
      double lo = std::max(lo_k, clamp_k(std::ceil((p.u2 - m_reach) / c)));
      double hi = hi_k;
      if (d1x > 0)
        lo = std::max(lo, clamp_k(std::ceil((x_lim0 - p.x) / (c * d1x))));
      else if (d1x < 0)
        hi = std::min(hi, clamp_k(std::floor((x_lim0 - p.x) / (c * d1x))));
      else if (p.x < x_lim0)
        continue;
      if (lo > hi) continue;
      const double k1 = clamp_k(std::floor(-p.u1 / c));  // on the first line (a1 <= 0) up to k1
      const double k2 = clamp_k(std::floor(p.u2 / c));   // else on the second (a2 >= 0) up to k2
      add_range(diff, lo, std::min(hi, k1), p.w * p.h1 * p.h1);
      add_range(diff, std::max(lo, k1 + 1), std::min(hi, k2), p.w * p.h2 * p.h2);
      for (int k = int(std::max({lo, k1 + 1, k2 + 1})); k <= int(hi); ++k) {
        const double r = radius[std::size_t(k)], a1 = p.u1 + dt[std::size_t(k)];
        const double dist = std::sqrt(a1 * a1 + (p.h1 - r) * (p.h1 - r)) - r;
        out[std::size_t(k)] += p.w * dist * dist;
      }
    }
    double run = 0.0;
    for (int k = k_lo; k <= k_hi; ++k) {
      run += diff[std::size_t(k)];
      out[std::size_t(k)] += run;
    }
#ifndef NDEBUG
    // The same costs as cost() k by k, to rounding: the two orders of summation differ by ~1e-14 of the window's
    // summed squares (the difference array's partial sums are at most that); a point in a wrong range would move
    // a cost by its whole share.
    double squares = 1.0;  // mm²: a bound of every point's share at any radius scanned
    for (const Point& p : m_points) {
      const double reach = std::abs(p.u1) + std::abs(p.h1) + std::abs(p.u2) + std::abs(p.h2) + 2.0 * r_max;
      squares += p.w * reach * reach;
    }
    for (int k = k_lo; k <= k_hi; ++k)
      assert(std::abs(out[std::size_t(k)] - cost(radius[std::size_t(k)])) <= kScanAgreement * squares);
#endif
  }

 private:
  // Adds v to the k in [from, to] (integral values; nothing when the range is empty).
  static void add_range(std::array<double, kScan + 2>& diff, double from, double to, double v) {
    if (from > to) return;
    diff[std::size_t(from)] += v;
    diff[std::size_t(to) + 1] -= v;
  }

  struct Point {
    double x, u1, h1, u2, h2, w;  // mm (x: the section's s), weight
  };
  Corner m_k;
  double m_reach;
  std::vector<Point> m_points;
};

// The precise search places the radius to about this, mm: a radius's error moves the tangent points by about
// as much (times tan(turn / 2) <= 1 for the turns of a fillet), far under the positions' noise (a scan's
// 0.05 mm) and the 0.5 mm the curves are matched to.
constexpr double kRadiusToleranceMm = 1e-3;

// A point of a one-dimensional search with its cost.
struct Probe {
  double x = 0.0, c = kInf;
};

// Brent's minimisation in [a, b] (parabolic steps through the three best points where they fall inside the
// bracket and shrink the steps, golden-section steps otherwise), from the best point known, x, and the two next
// best, w and v (their costs known: the coarse scan's), until x is within about tol of the minimum.
// The cost (squared distances to a line - arc - line whose arc stays tangent to the lines) changes smoothly with
// the radius, so the parabola converges in a few steps: on the 1M-face scan a fit costs 35.5 evaluations of it
// on average with this search, 41 with the golden section it replaces (about 14 to reach the same tolerance).
template <typename Cost>
double brent_minimum(double a, double b, Probe x, Probe w, Probe v, double tol, Cost&& cost) {
  constexpr double kGoldenStep = 0.3819660112501051;  // 2 - the golden ratio
  double d = 0.0, e = 0.0;                            // the last step and the one before it
  for (int it = 0; it < 60; ++it) {
    const double m = 0.5 * (a + b);
    if (std::abs(x.x - m) <= 2.0 * tol - 0.5 * (b - a)) break;
    bool parabolic = false;
    if (std::abs(e) > tol) {
      // The parabola's vertex through x, w, v, as x + p / q; taken when it lies inside the bracket and moves less
      // than half the step before last (else the steps might not shrink).
      const double r = (x.x - w.x) * (x.c - v.c);
      double q = (x.x - v.x) * (x.c - w.c);
      double p = (x.x - v.x) * q - (x.x - w.x) * r;
      q = 2.0 * (q - r);
      if (q > 0) p = -p;
      q = std::abs(q);
      if (std::abs(p) < std::abs(0.5 * q * e) && p > q * (a - x.x) && p < q * (b - x.x)) {
        e = d;
        d = p / q;
        if ((x.x + d) - a < 2.0 * tol || b - (x.x + d) < 2.0 * tol) d = x.x < m ? tol : -tol;
        parabolic = true;
      }
    }
    if (!parabolic) {
      e = (x.x < m ? b : a) - x.x;
      d = kGoldenStep * e;
    }
    const double ux = std::abs(d) >= tol ? x.x + d : x.x + (d > 0 ? tol : -tol);  // never closer than tol
    const Probe fu{ux, cost(ux)};
    if (fu.c <= x.c) {
      (fu.x < x.x ? b : a) = x.x;
      v = w;
      w = x;
      x = fu;
    } else {
      (fu.x < x.x ? a : b) = fu.x;
      if (fu.c <= w.c || w.x == x.x) {
        v = w;
        w = fu;
      } else if (fu.c <= v.c || v.x == x.x || v.x == w.x) {
        v = fu;
      }
    }
  }
  return x.x;
}
// best_radius tries radii up to r_max and a coarse step beyond (its golden section's bracket): the windows
// are made for radii up to this many r_max (two steps, for margin).
constexpr double kSearchCap = 1.0 + 2.0 / kScan;

// Later rounds move the lines by a fraction of the noise: their coarse scan covers this many steps either side
// of the last round's radius (a step is r_max / 24, ~0.3 mm on a 4 mm fillet) instead of all of [0, r_max].
constexpr int kLocalScanSteps = 3;
// The radius in [0, r_max] of least cost: a coarse scan (of the whole range, or only of kLocalScanSteps steps
// about `around` when that is >= 0), then (when `precise`) a golden-section search around its best. Rounds before
// the last are not precise: they only place the side lines' windows for the next (a point more or less in a
// window of 2 normal radii), so the coarse scan's best, r_max / 24 apart, does; where a later round fails, the
// returned round's radius is searched precisely then.
double best_radius(const CornerWindow& window, double r_max, double around, bool precise) {
  auto cost = [&window](double r) { return window.cost(r); };
  int k_lo = 0, k_hi = kScan;
  if (around >= 0) {
    const int kc = int(std::lround(around / r_max * kScan));
    k_lo = std::clamp(kc - kLocalScanSteps, 0, kScan);
    k_hi = std::clamp(kc + kLocalScanSteps, 0, kScan);
  }
  std::array<double, kScan + 3> scan{};  // the coarse costs of steps -1 .. kScan + 1 (kInf: not tried)
  scan.fill(kInf);
  auto at = [&scan](int k) -> double& { return scan[std::size_t(std::clamp(k + 1, 0, kScan + 2))]; };
  std::array<double, kScan + 1> coarse{};
  window.scan_costs(r_max, k_lo, k_hi, coarse);
  int best_k = k_lo;
  for (int k = k_lo; k <= k_hi; ++k) {
    const double c = coarse[std::size_t(k)];
    at(k) = c;
    if (c < at(best_k)) best_k = k;
  }
  const double step = r_max / kScan, best_r = step * best_k;
  if (!precise) return best_r;
  // Within a step of the best (r >= 0); the scan's neighbours of the best start the parabola (a neighbour not
  // scanned: tried now, or, below 0, the best itself twice, which the first step takes as a golden one).
  auto neighbour = [&](int k) {
    if (k < 0) return Probe{best_r, at(best_k)};
    double& c = at(k);
    if (c == kInf) c = cost(step * k);
    return Probe{step * k, c};
  };
  const Probe below = neighbour(best_k - 1), above = neighbour(best_k + 1);
  const bool above_better = above.c <= below.c;
  return brent_minimum(std::max(0.0, best_r - step), best_r + step, {best_r, at(best_k)}, above_better ? above : below,
                       above_better ? below : above, 0.25 * kRadiusToleranceMm, cost);
}

}  // namespace

SectionFit fit_section(const std::vector<glm::dvec3>& pts, double e1, double e2, double reach) {
  SectionFit out;
  glm::dvec2 T1(e1, 0.0), T2(e2, 0.0);
  glm::dvec2 d2_prev(0.0);
  bool have_t2_dir = false;
  // The last round's corner and radius: the F statistic is computed once, for the round returned.
  Corner last{};
  double last_r = 0.0;
  double last_r_max = 1.0;
  bool last_precise = false;
  auto finish = [&] {
    if (!out.ok) return out;
    if (!last_precise) {
      // A later round failed: this round's radius was only the coarse scan's.
      const CornerWindow window(pts, last, reach, kSearchCap * last_r_max);
      last_r = best_radius(window, last_r_max, last_r, true);
      const double dt = last_r * last.tan_half;
      out.t1 = last.x - dt * last.d1;
      out.t2 = last.x + dt * last.d2;
      out.radius = last_r;
    }
    // The arc's one parameter against the corner, on the same points: F = (SSE_0 - SSE_r) / (SSE_r / (n - 5))
    // (two lines and r: five parameters), with area weights normalised to a mean of one.
    double wsum = 0.0;
    int n = 0;
    const double sse_r = arc_cost(pts, last, reach, last_r, last_r, &wsum, &n);
    const double sse_0 = arc_cost(pts, last, reach, 0.0, last_r, nullptr, nullptr);
    out.corner_gain = kInf;
    if (n > 6 && wsum > 0 && sse_r > 0) out.corner_gain = (sse_0 - sse_r) / (sse_r / double(n - 5));
    return out;
  };
  constexpr int kRounds = 3;
  std::vector<glm::dvec3> side;  // the side lines' points
  side.reserve(pts.size());
  for (int iter = 0; iter < kRounds; ++iter) {
    const glm::dvec2 t1 = T1, t2 = T2, d2p = d2_prev;
    const bool use_dir = have_t2_dir;
    const SideLine L1 =
        fit_side_line(pts, reach, side, [&](const glm::dvec3& q) { return (q.x <= t1.x) & (q.x >= t1.x - reach); });
    const SideLine L2 = fit_side_line(pts, reach, side, [&](const glm::dvec3& q) {
      if (!use_dir) return (q.x >= t2.x) & (q.x <= t2.x + reach);
      const double a = glm::dot(glm::dvec2(q.x, q.y) - t2, d2p);
      return (a >= 0) & (a <= reach);
    });
    if (!L1.ok || !L2.ok) return finish();
    const Corner k = corner_of(L1, L2);
    if (!k.ok) return finish();
    const double r_max = std::max(2.0 * (e2 - e1) / std::max(k.turn, kMinTurnRad), 1.0);
    const CornerWindow window(pts, k, reach, kSearchCap * r_max);
    const double r = best_radius(window, r_max, iter == 0 ? -1.0 : last_r, iter == kRounds - 1);
    const double dt = r * k.tan_half;
    T1 = k.x - dt * k.d1;
    T2 = k.x + dt * k.d2;
    d2_prev = k.d2;
    have_t2_dir = true;
    out = {.ok = true, .t1 = T1, .t2 = T2, .corner = k.x, .radius = r, .turn = k.turn, .corner_gain = 0.0};
    last = k;
    last_r = r;
    last_r_max = r_max;
    last_precise = iter == kRounds - 1;
  }
  return finish();
}

}  // namespace tapeline::geometry::feature_steps
