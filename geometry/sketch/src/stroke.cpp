// Stroke model checks and preparation: re-sampling, Savitzky–Golay smoothing, B-spline approximation.
#include "tapeline/geometry/sketch/stroke.hpp"

#include <Eigen/Dense>

#include "tapeline/geometry/core/format.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>

namespace tapeline::geometry {

namespace {

using detail::fmt;

bool finite(glm::dvec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

}  // namespace

Stroke stroke_from_points(std::span<const glm::dvec2> points) {
  Stroke stroke;
  stroke.samples.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    stroke.samples.push_back({.t_ms = 10.0 * double(i), .position = points[i]});
  return stroke;
}

tl::expected<void, std::string> check_stroke(const Stroke& stroke, const StrokeCheckOptions& options) {
  const auto& s = stroke.samples;
  if (s.size() < 2) return tl::unexpected(fmt("stroke has %zu sample(s); at least 2 are needed", s.size()));
  if (s.size() > options.max_samples)
    return tl::unexpected(fmt("stroke has %zu samples; more than the limit of %zu", s.size(), options.max_samples));
  glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!finite(s[i].position) || !std::isfinite(s[i].t_ms) || !std::isfinite(s[i].pressure))
      return tl::unexpected(fmt("stroke sample %zu is not finite (NaN or infinite position, time or pressure)", i));
    if (std::abs(s[i].position.x) > options.max_coordinate_mm || std::abs(s[i].position.y) > options.max_coordinate_mm)
      return tl::unexpected(fmt("stroke sample %zu is out of range (%g, %g mm; the limit is ±%g mm)", i,
                                s[i].position.x, s[i].position.y, options.max_coordinate_mm));
    if (i > 0 && s[i].t_ms < s[i - 1].t_ms)
      return tl::unexpected(
          fmt("stroke sample %zu goes back in time (t = %.3f ms after %.3f ms)", i, s[i].t_ms, s[i - 1].t_ms));
    lo = glm::min(lo, s[i].position);
    hi = glm::max(hi, s[i].position);
  }
  if (glm::length(hi - lo) < options.min_extent_mm)
    return tl::unexpected(fmt("all %zu stroke samples are at the same place", s.size()));
  return {};
}

Resampled resample(std::span<const glm::dvec2> points, const ResampleOptions& options) {
  assert(options.spacing_mm > 0.0 && options.max_points >= 2);
  Resampled out;
  if (points.empty()) return out;
  std::vector<double> arc(points.size(), 0.0);
  for (std::size_t i = 1; i < points.size(); ++i) arc[i] = arc[i - 1] + glm::length(points[i] - points[i - 1]);
  out.length_mm = arc.back();
  if (out.length_mm <= 0.0) {
    out.points = {points.front()};
    out.spacing_mm = options.spacing_mm;
    return out;
  }
  auto segments = std::size_t(std::ceil(out.length_mm / options.spacing_mm - 1e-9));
  segments = std::clamp<std::size_t>(segments, 1, options.max_points - 1);
  out.spacing_mm = out.length_mm / double(segments);
  out.points.reserve(segments + 1);
  out.points.push_back(points.front());
  std::size_t j = 1;
  for (std::size_t k = 1; k < segments; ++k) {
    const double target = double(k) * out.spacing_mm;
    while (j + 1 < points.size() && arc[j] < target) ++j;
    const double span = arc[j] - arc[j - 1];
    const double t = span > 0.0 ? std::clamp((target - arc[j - 1]) / span, 0.0, 1.0) : 0.0;
    out.points.push_back(glm::mix(points[j - 1], points[j], t));
  }
  out.points.push_back(points.back());
  return out;
}

namespace {

// Savitzky–Golay weights evaluating, at offset 0, the degree-d least-squares polynomial over offsets lo..hi.
std::vector<double> sg_weights(int lo, int hi, int degree) {
  const int n = hi - lo + 1;
  const int d = std::min(degree, n - 1);
  Eigen::MatrixXd v(n, d + 1);
  for (int r = 0; r < n; ++r) {
    double x = 1.0;
    const double k = double(lo + r);
    for (int c = 0; c <= d; ++c, x *= k) v(r, c) = x;
  }
  // Row 0 of the pseudo-inverse: the weights giving the constant term (the value at offset 0).
  const Eigen::MatrixXd pinv = (v.transpose() * v).ldlt().solve(v.transpose());
  std::vector<double> w(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) w[std::size_t(r)] = pinv(0, r);
  return w;
}

}  // namespace

SavitzkyGolaySmoother::SavitzkyGolaySmoother(std::span<const glm::dvec2> points, double spacing_mm,
                                             std::span<const std::size_t> pinned, const SmoothOptions& options)
    : m_points(points), m_degree(options.degree) {
  assert(options.degree >= 1 && options.degree <= 6);
  if (points.size() < 3 || !(spacing_mm > 0.0)) return;
  m_half = int(std::floor(options.window_mm / spacing_mm / 2.0));
  if (m_half < 1) return;
  // Pieces between consecutive pins (ends included); each piece is smoothed on its own.
  m_pins.assign(pinned.begin(), pinned.end());
  m_pins.push_back(0);
  m_pins.push_back(points.size() - 1);
  std::sort(m_pins.begin(), m_pins.end());
  m_pins.erase(std::unique(m_pins.begin(), m_pins.end()), m_pins.end());
  while (!m_pins.empty() && m_pins.back() >= points.size()) m_pins.pop_back();
  m_interior = sg_weights(-m_half, m_half, m_degree);
  m_edge_weights.resize(std::size_t(m_half + 1) * std::size_t(m_half + 1));
}

glm::dvec2 SavitzkyGolaySmoother::operator()(std::size_t index) const {
  assert(index < m_points.size());
  if (m_half < 1 || m_pins.size() < 2) return m_points[index];
  const auto it = std::upper_bound(m_pins.begin(), m_pins.end(), index);
  if (it == m_pins.end() || *(it - 1) == index) return m_points[index];  // a pin (or the last point)
  const auto a = std::ptrdiff_t(*(it - 1)), b = std::ptrdiff_t(*it), i = std::ptrdiff_t(index);
  const auto lo = std::max<std::ptrdiff_t>(a, i - m_half), hi = std::min<std::ptrdiff_t>(b, i + m_half);
  glm::dvec2 sum(0.0);
  if (lo == i - m_half && hi == i + m_half) {
    for (std::ptrdiff_t k = -m_half; k <= m_half; ++k)
      sum += m_interior[std::size_t(k + m_half)] * m_points[std::size_t(i + k)];
  } else {
    // One-sided windows near pins and ends: weights cached per (left, right) extent.
    const auto left = std::size_t(i - lo), right = std::size_t(hi - i);
    auto& w = m_edge_weights[left * std::size_t(m_half + 1) + right];
    if (w.empty()) w = sg_weights(int(lo - i), int(hi - i), m_degree);
    for (std::ptrdiff_t k = lo; k <= hi; ++k) sum += w[std::size_t(k - lo)] * m_points[std::size_t(k)];
  }
  return sum;
}

std::vector<glm::dvec2> savitzky_golay(std::span<const glm::dvec2> points, double spacing_mm,
                                       std::span<const std::size_t> pinned, const SmoothOptions& options) {
  const SavitzkyGolaySmoother smoother(points, spacing_mm, pinned, options);
  std::vector<glm::dvec2> out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) out[i] = smoother(i);
  return out;
}

namespace {

// Index of the knot span containing u (clamped knot vector, n control points).
std::size_t find_span(const std::vector<double>& knots, std::size_t n, int p, double u) {
  if (u >= knots[n]) return n - 1;
  if (!(u > knots[std::size_t(p)])) return std::size_t(p);  // (NaN too: never outside the knot vector)
  const auto it = std::upper_bound(knots.begin() + p, knots.begin() + std::ptrdiff_t(n) + 1, u);
  return std::size_t(it - knots.begin()) - 1;
}

// The p+1 non-zero basis functions at u in span s (Piegl & Tiller A2.2).
void basis(const std::vector<double>& knots, std::size_t s, int p, double u, double* out) {
  double left[8], right[8];
  out[0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = u - knots[s + 1 - std::size_t(j)];
    right[j] = knots[s + std::size_t(j)] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      const double denom = right[r + 1] + left[j - r];
      const double temp = denom != 0.0 ? out[r] / denom : 0.0;
      out[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    out[j] = saved;
  }
}

std::vector<double> clamped_uniform_knots(std::size_t n, int p) {
  std::vector<double> k(n + std::size_t(p) + 1, 0.0);
  const std::size_t interior = n - std::size_t(p) - 1;
  for (std::size_t i = 0; i < interior; ++i) k[std::size_t(p) + 1 + i] = double(i + 1) / double(interior + 1);
  for (std::size_t i = n; i < k.size(); ++i) k[i] = 1.0;
  return k;
}

// Solves the symmetric positive definite banded system A x = b in place (A given as its lower band).
void banded_cholesky_solve(std::vector<double>& band, std::size_t n, std::size_t bw, std::vector<glm::dvec2>& b) {
  auto at = [&](std::size_t i, std::size_t j) -> double& { return band[i * (bw + 1) + (i - j)]; };  // j <= i
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j0 = i >= bw ? i - bw : 0;
    for (std::size_t j = j0; j <= i; ++j) {
      double sum = at(i, j);
      const std::size_t k0 = std::max(j0, j >= bw ? j - bw : 0);
      for (std::size_t k = k0; k < j; ++k) sum -= at(i, k) * at(j, k);
      if (j == i) {
        at(i, i) = std::sqrt(std::max(sum, 1e-300));
      } else {
        at(i, j) = sum / at(j, j);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j0 = i >= bw ? i - bw : 0;
    for (std::size_t j = j0; j < i; ++j) b[i] -= at(i, j) * b[j];
    b[i] /= at(i, i);
  }
  for (std::size_t ii = n; ii-- > 0;) {
    for (std::size_t j = ii + 1; j < std::min(n, ii + bw + 1); ++j) b[ii] -= at(j, ii) * b[j];
    b[ii] /= at(ii, ii);
  }
}

}  // namespace

glm::dvec2 BSpline::evaluate(double u) const {
  assert(!control.empty() && knots.size() == control.size() + std::size_t(degree) + 1);
  const std::size_t s = find_span(knots, control.size(), degree, u);
  double n[8];
  basis(knots, s, degree, u, n);
  glm::dvec2 p(0.0);
  for (int j = 0; j <= degree; ++j) p += n[j] * control[s - std::size_t(degree) + std::size_t(j)];
  return p;
}

std::vector<glm::dvec2> BSpline::sample(std::size_t count) const {
  std::vector<glm::dvec2> out;
  if (count < 2 || control.empty()) return out;
  const double u0 = knots[std::size_t(degree)], u1 = knots[control.size()];
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) out.push_back(evaluate(u0 + (u1 - u0) * double(i) / double(count - 1)));
  return out;
}

BSplineFit fit_bspline(std::span<const glm::dvec2> points, const BSplineFitOptions& options) {
  assert(points.size() >= 2 && options.min_control_points >= 4);
  constexpr int p = 3;
  std::vector<double> u(points.size(), 0.0);
  for (std::size_t i = 1; i < points.size(); ++i) u[i] = u[i - 1] + glm::length(points[i] - points[i - 1]);
  const double total = u.back();
  for (auto& x : u) x = total > 0.0 ? x / total : 0.0;

  BSplineFit best;
  std::vector<std::size_t> first_of;
  std::vector<double> basis_of;
  std::size_t n = options.min_control_points;
  const std::size_t cap = std::max(options.max_control_points, options.min_control_points);
  for (;;) {
    BSpline spline{.degree = p, .knots = clamped_uniform_knots(n, p), .control = {}};
    // Unknowns: control points 1..n-2 (the end points are the stroke's end points).
    const std::size_t m = n - 2;
    const std::size_t bw = p;
    std::vector<double> band(m * (bw + 1), 0.0);
    std::vector<glm::dvec2> rhs(m, glm::dvec2(0.0));
    const glm::dvec2 c0 = points.front(), cn = points.back();
    auto add = [&](std::size_t i, std::size_t j, double v) {  // unknown indices, j <= i
      band[i * (bw + 1) + (i - j)] += v;
    };
    // Each point's span and basis functions, kept for the deviation check below.
    first_of.resize(points.size());
    basis_of.resize(points.size() * std::size_t(p + 1));
    for (std::size_t k = 0; k < points.size(); ++k) {
      const std::size_t s = find_span(spline.knots, n, p, u[k]);
      double* nb = &basis_of[k * std::size_t(p + 1)];
      basis(spline.knots, s, p, u[k], nb);
      first_of[k] = s - p;
      glm::dvec2 r = points[k];
      const std::size_t first = s - p;
      for (int a = 0; a <= p; ++a) {
        const std::size_t ca = first + std::size_t(a);
        if (ca == 0) r -= nb[a] * c0;
        if (ca == n - 1) r -= nb[a] * cn;
      }
      for (int a = 0; a <= p; ++a) {
        const std::size_t ca = first + std::size_t(a);
        if (ca == 0 || ca == n - 1) continue;
        rhs[ca - 1] += nb[a] * r;
        for (int b = 0; b <= a; ++b) {
          const std::size_t cb = first + std::size_t(b);
          if (cb == 0 || cb == n - 1) continue;
          add(ca - 1, cb - 1, nb[a] * nb[b]);
        }
      }
    }
    // Regulariser: lambda * sum |c[i-1] - 2 c[i] + c[i+1]|^2, scaled to the data count.
    const double lambda = options.smoothing * double(points.size());
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const std::size_t idx[3] = {i - 1, i, i + 1};
      const double w[3] = {1.0, -2.0, 1.0};
      for (int a = 0; a < 3; ++a) {
        const std::size_t ca = idx[a];
        if (ca == 0 || ca == n - 1) {
          // known control point: moves to the right-hand side of the other rows
          for (int b = 0; b < 3; ++b) {
            const std::size_t cb = idx[b];
            if (cb == 0 || cb == n - 1) continue;
            rhs[cb - 1] -= lambda * w[a] * w[b] * (ca == 0 ? c0 : cn);
          }
          continue;
        }
        for (int b = 0; b <= a; ++b) {
          const std::size_t cb = idx[b];
          if (cb == 0 || cb == n - 1) continue;
          add(std::max(ca, cb) - 1, std::min(ca, cb) - 1, lambda * w[a] * w[b]);
        }
      }
    }
    for (std::size_t i = 0; i < m; ++i) band[i * (bw + 1)] += 1e-12;  // keeps empty spans solvable
    banded_cholesky_solve(band, m, bw, rhs);
    spline.control.reserve(n);
    spline.control.push_back(c0);
    spline.control.insert(spline.control.end(), rhs.begin(), rhs.end());
    spline.control.push_back(cn);

    double max_dev = 0.0, sum2 = 0.0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      glm::dvec2 at(0.0);
      for (int a = 0; a <= p; ++a)
        at += basis_of[k * std::size_t(p + 1) + std::size_t(a)] * spline.control[first_of[k] + std::size_t(a)];
      const double d = glm::length(at - points[k]);
      max_dev = std::max(max_dev, d);
      sum2 += d * d;
    }
    best = {.spline = std::move(spline),
            .max_deviation_mm = max_dev,
            .rms_deviation_mm = std::sqrt(sum2 / double(points.size()))};
    if (max_dev <= options.tolerance_mm || n >= cap || n >= points.size() + 2) break;
    n = std::min(cap, 2 * n - 2);  // about doubles the knot spans each round
  }
  return best;
}

}  // namespace tapeline::geometry
