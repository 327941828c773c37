// Exact planar curves (see planar_curve.hpp): pieces, chains, closest points, sampling, trimming.
#include "tapeline/geometry/sketch/planar_curve.hpp"

#include "piece_geometry.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

namespace tapeline::geometry {

using sketch_steps::cross2;

namespace {

constexpr double kPi = std::numbers::pi;
// An arc's box grows by this fraction of its scale (its end points are rounded trigonometry).
constexpr double kBoundsSlack = 1e-12;
// The nearest-point index's coarse grid, in fine cells per side: searches reaching farther than this many fine
// cells walk it instead (a square of side 2r then spans at most ~2r / (this * cell) + 1 coarse cells).
constexpr double kCoarseCells = 4.0;
// A seeded nearest-point search measures this many pieces either side of the seed first.
constexpr std::size_t kSeedPieces = 3;

glm::dvec2 polar(double angle) { return {std::cos(angle), std::sin(angle)}; }

// Angle of q about c, unwrapped into the arc's sweep direction from `start`: in [0, 2π) times the sweep's
// sign, so that a value within [0, sweep] (or [sweep, 0]) is on the arc.
double swept_angle(const CurvePiece& p, glm::dvec2 q) {
  const glm::dvec2 d = q - p.center;
  double a = std::atan2(d.y, d.x) - p.start;
  if (p.sweep >= 0) {
    while (a < 0) a += 2 * kPi;
    while (a >= 2 * kPi) a -= 2 * kPi;
  } else {
    while (a > 0) a -= 2 * kPi;
    while (a <= -2 * kPi) a += 2 * kPi;
  }
  return a;
}

}  // namespace

CurvePiece CurvePiece::line(glm::dvec2 a, glm::dvec2 b) { return {.arc = false, .a = a, .b = b}; }

CurvePiece CurvePiece::arc_of(glm::dvec2 center, double radius, double start, double sweep) {
  return {.arc = true,
          .a = center + radius * polar(start),
          .b = center + radius * polar(start + sweep),
          .center = center,
          .radius = radius,
          .start = start,
          .sweep = sweep};
}

double CurvePiece::length() const { return arc ? radius * std::abs(sweep) : glm::length(b - a); }

glm::dvec2 CurvePiece::point(double s) const {
  const double l = length();
  if (!(l > 0)) return a;
  const double t = std::clamp(s / l, 0.0, 1.0);
  if (!arc) return t == 1.0 ? b : a + t * (b - a);
  if (t == 0.0) return a;
  if (t == 1.0) return b;
  return center + radius * polar(start + t * sweep);
}

glm::dvec2 CurvePiece::tangent(double s) const {
  if (!arc) {
    const double l = length();
    return l > 0 ? (b - a) / l : glm::dvec2(1.0, 0.0);
  }
  const double l = length();
  const double t = l > 0 ? std::clamp(s / l, 0.0, 1.0) : 0.0;
  const glm::dvec2 u = polar(start + t * sweep);
  return (sweep >= 0 ? 1.0 : -1.0) * glm::dvec2(-u.y, u.x);
}

CurvePiece CurvePiece::part(double s0, double s1) const {
  const double l = length();
  if (!(l > 0)) return *this;
  s0 = std::clamp(s0, 0.0, l);
  s1 = std::clamp(s1, s0, l);
  if (!arc) return line(point(s0), point(s1));
  CurvePiece p = arc_of(center, radius, start + sweep * (s0 / l), sweep * ((s1 - s0) / l));
  p.a = point(s0);  // the same end points the neighbours see, bit for bit
  p.b = point(s1);
  return p;
}

CurvePiece CurvePiece::reversed() const {
  if (!arc) return line(b, a);
  CurvePiece p = *this;
  p.start = start + sweep;
  p.sweep = -sweep;
  std::swap(p.a, p.b);
  return p;
}

std::pair<glm::dvec2, glm::dvec2> CurvePiece::bounds() const {
  glm::dvec2 lo = glm::min(a, b), hi = glm::max(a, b);
  if (!arc) return {lo, hi};
  if (std::abs(sweep) >= 2 * kPi) return {center - glm::dvec2(radius), center + glm::dvec2(radius)};
  // The end points, and the circle's extreme points (0, 90, 180, 270 degrees) the sweep passes; a hair of slack
  // for the rounding of the end points.
  for (int k = 0; k < 4; ++k) {
    const glm::dvec2 q = center + radius * polar(k * kPi / 2);
    if (std::abs(swept_angle(*this, q)) <= std::abs(sweep)) {
      lo = glm::min(lo, q);
      hi = glm::max(hi, q);
    }
  }
  const glm::dvec2 slack(kBoundsSlack * (radius + glm::length(center)));
  return {lo - slack, hi + slack};
}

CurvePiece::Closest CurvePiece::closest(glm::dvec2 p) const {
  const double l = length();
  if (!arc) {
    const glm::dvec2 ab = b - a;
    const double l2 = glm::dot(ab, ab);
    const double t = l2 > 0 ? std::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
    const glm::dvec2 q = a + t * ab;
    return {q, t * l, glm::length(p - q)};
  }
  const double ang = swept_angle(*this, p);
  if (std::abs(ang) <= std::abs(sweep)) {
    const glm::dvec2 d = p - center;
    const double dl = glm::length(d);
    const glm::dvec2 q = dl > 0 ? center + radius * (d / dl) : a;
    return {q, radius * std::abs(ang), glm::length(p - q)};
  }
  const double da = glm::length(p - a), db = glm::length(p - b);
  return da <= db ? Closest{a, 0.0, da} : Closest{b, l, db};
}

double PlanarCurve::length() const {
  double l = 0.0;
  for (const auto& p : pieces) l += p.length();
  return l;
}

PlanarCurve::Closest PlanarCurve::closest(glm::dvec2 p) const {
  Closest best{.distance = std::numeric_limits<double>::infinity()};
  double s0 = 0.0, best_start = 0.0;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const auto c = pieces[i].closest(p);
    if (c.distance < best.distance) {
      best = {c.point, s0 + c.s, c.distance, 0, i};
      best_start = s0;
    }
    s0 += pieces[i].length();
  }
  if (pieces.empty()) return best;
  const double side = cross2(pieces[best.piece].tangent(best.s - best_start), p - best.point);
  best.side = side > 0 ? 1 : (side < 0 ? -1 : 0);
  return best;
}

namespace {

// The piece holding arc length s (clamped to the curve; closed curves: wrapped) and s within that piece.
std::pair<const CurvePiece*, double> locate(const PlanarCurve& c, double s) {
  assert(!c.pieces.empty());
  const double l = c.length();
  if (c.closed && l > 0) s = s - l * std::floor(s / l);
  s = std::clamp(s, 0.0, l);
  for (const auto& p : c.pieces) {
    const double pl = p.length();
    if (s <= pl) return {&p, s};
    s -= pl;
  }
  return {&c.pieces.back(), c.pieces.back().length()};
}

}  // namespace

glm::dvec2 PlanarCurve::point(double s) const {
  const auto [piece, at] = locate(*this, s);
  return piece->point(at);
}

glm::dvec2 PlanarCurve::tangent(double s) const {
  const auto [piece, at] = locate(*this, s);
  return piece->tangent(at);
}

std::vector<glm::dvec2> PlanarCurve::sample(double spacing_mm) const {
  std::vector<glm::dvec2> out;
  if (pieces.empty()) return out;
  const double step = std::max(spacing_mm, 1e-6);
  for (const auto& p : pieces) {
    const double l = p.length();
    const auto n = std::max<std::size_t>(1, std::size_t(std::ceil(l / step)));
    if (out.empty()) out.push_back(p.a);
    for (std::size_t k = 1; k <= n; ++k) out.push_back(k == n ? p.b : p.point(l * double(k) / double(n)));
  }
  if (closed && out.size() > 1) out.pop_back();  // the start once
  return out;
}

std::vector<glm::dvec2> PlanarCurve::polygon(double tol) const {
  std::vector<glm::dvec2> out;
  if (pieces.empty()) return out;
  out.push_back(pieces.front().a);
  for (const auto& p : pieces) {
    if (p.arc && p.radius > tol) {
      const double step = 2.0 * std::acos(1.0 - tol / p.radius);
      const auto n = std::size_t(std::ceil(std::abs(p.sweep) / step));
      for (std::size_t k = 1; k < n; ++k) out.push_back(p.point(p.length() * double(k) / double(n)));
    }
    out.push_back(p.b);
  }
  if (closed && out.size() > 1) out.pop_back();
  return out;
}

PlanarCurve PlanarCurve::reversed() const {
  PlanarCurve r{.pieces = {}, .closed = closed};
  for (auto it = pieces.rbegin(); it != pieces.rend(); ++it) r.pieces.push_back(it->reversed());
  return r;
}

PlanarCurve PlanarCurve::trimmed(double s0, double s1) const {
  PlanarCurve out;
  const double l = length();
  if (pieces.empty() || !(s1 > s0)) return out;
  if (closed && l > 0) {
    s0 = s0 - l * std::floor(s0 / l);
    s1 = s0 + std::min(s1 - s0, l);
  } else {
    s0 = std::clamp(s0, 0.0, l);
    s1 = std::clamp(s1, s0, l);
  }
  // Walk the pieces (twice round a closed curve at most).
  double at = 0.0;
  for (int lap = 0; lap < (closed ? 2 : 1); ++lap)
    for (const auto& p : pieces) {
      const double pl = p.length(), lo = std::max(s0, at), hi = std::min(s1, at + pl);
      if (hi > lo) out.pieces.push_back(p.part(lo - at, hi - at));
      at += pl;
    }
  return out;
}

std::vector<glm::dvec2> drop_collinear_points(std::span<const glm::dvec2> points, double tolerance_mm) {
  const std::size_t n = points.size();
  if (n < 3) return {points.begin(), points.end()};
  std::vector<char> keep(n, 0);
  keep.front() = keep.back() = 1;
  for (std::size_t k = 1; k + 1 < n; ++k)
    if (glm::dot(points[k] - points[k - 1], points[k + 1] - points[k]) <= 0.0) keep[k] = 1;  // turns back
  // Distance from q to the segment [a, b], mm.
  auto to_segment = [](glm::dvec2 q, glm::dvec2 a, glm::dvec2 b) {
    const glm::dvec2 ab = b - a;
    const double l2 = glm::dot(ab, ab);
    const double t = l2 > 0 ? std::clamp(glm::dot(q - a, ab) / l2, 0.0, 1.0) : 0.0;
    return glm::length(q - (a + t * ab));
  };
  std::vector<std::pair<std::size_t, std::size_t>> spans;
  for (std::size_t i = 0, j = 1; j < n; ++j)
    if (keep[j]) {
      spans.emplace_back(i, j);
      i = j;
    }
  while (!spans.empty()) {
    const auto [i, j] = spans.back();
    spans.pop_back();
    std::size_t worst = i;
    double worst_d = tolerance_mm;
    for (std::size_t k = i + 1; k < j; ++k)
      if (const double d = to_segment(points[k], points[i], points[j]); d > worst_d) {
        worst_d = d;
        worst = k;
      }
    if (worst == i) continue;  // every point between lies within the tolerance: dropped
    keep[worst] = 1;
    spans.emplace_back(i, worst);
    spans.emplace_back(worst, j);
  }
  std::vector<glm::dvec2> out;
  for (std::size_t k = 0; k < n; ++k)
    if (keep[k]) out.push_back(points[k]);
  return out;
}

PlanarCurve polyline_curve(std::span<const glm::dvec2> points, bool closed) {
  PlanarCurve c{.pieces = {}, .closed = closed};
  std::vector<glm::dvec2> p;
  for (const auto& q : points)
    if (p.empty() || q != p.back()) p.push_back(q);
  if (closed && p.size() > 1 && p.front() == p.back()) p.pop_back();
  for (std::size_t i = 0; i + 1 < p.size(); ++i) c.pieces.push_back(CurvePiece::line(p[i], p[i + 1]));
  if (closed && p.size() > 2) c.pieces.push_back(CurvePiece::line(p.back(), p.front()));
  c.closed = closed && p.size() > 2;
  return c;
}

}  // namespace tapeline::geometry

namespace tapeline::geometry {

BoxGrid::BoxGrid(std::span<const std::pair<glm::dvec2, glm::dvec2>> boxes, double cell_mm, std::size_t max_cells) {
  if (boxes.empty()) return;
  m_lo = glm::dvec2(std::numeric_limits<double>::infinity());
  m_hi = -m_lo;
  for (const auto& [lo, hi] : boxes) {
    m_lo = glm::min(m_lo, lo);
    m_hi = glm::max(m_hi, hi);
  }
  const glm::dvec2 ext = glm::max(m_hi - m_lo, glm::dvec2(1e-9));
  m_cell = std::max({cell_mm, 1e-9, std::sqrt(ext.x * ext.y / double(std::max<std::size_t>(max_cells, 1)))});
  m_nx = int(std::min(ext.x / m_cell + 1.0, 1e6));
  m_ny = int(std::min(ext.y / m_cell + 1.0, 1e6));
  m_start.assign(std::size_t(m_nx) * std::size_t(m_ny) + 1, 0);
  auto cells = [&](const std::pair<glm::dvec2, glm::dvec2>& b, auto&& f) {
    for (int y = cy(b.first.y); y <= cy(b.second.y); ++y)
      for (int x = cx(b.first.x); x <= cx(b.second.x); ++x) f(std::size_t(y) * std::size_t(m_nx) + std::size_t(x));
  };
  for (const auto& b : boxes) cells(b, [&](std::size_t c) { ++m_start[c + 1]; });
  for (std::size_t c = 1; c < m_start.size(); ++c) m_start[c] += m_start[c - 1];
  m_items.resize(m_start.back());
  std::vector<uint32_t> fill(m_start.begin(), m_start.end() - 1);
  for (std::size_t i = 0; i < boxes.size(); ++i)
    cells(boxes[i], [&](std::size_t c) { m_items[fill[c]++] = uint32_t(i); });
}

PlanarCurveIndex::PlanarCurveIndex(const PlanarCurve& curve, double cell_mm) : m_curve(curve) {
  double total = 0.0;
  for (const auto& p : curve.pieces) {
    m_start.push_back(total);
    total += p.length();
    m_boxes.push_back(p.bounds());
  }
  m_cell = cell_mm > 0 ? cell_mm : 4.0 * total / double(std::max<std::size_t>(1, curve.pieces.size()));
  m_cell = std::max(m_cell, 1e-6);
  m_grid = BoxGrid(m_boxes, m_cell);
  m_cell = m_grid.cell();
  m_coarse = BoxGrid(m_boxes, kCoarseCells * m_cell);
}

std::optional<PlanarCurve::Closest> PlanarCurveIndex::closest(glm::dvec2 p, double radius_mm,
                                                              std::size_t near_piece) const {
  std::optional<PlanarCurve::Closest> best;
  auto measure = [&](uint32_t i) {
    const double limit = best ? best->distance : radius_mm;
    if (sketch_steps::box_gap2(m_boxes[i].first, m_boxes[i].second, p, p) > sketch_steps::sq(limit))
      return;  // farther than the best
    const auto c = m_curve.pieces[i].closest(p);
    if (c.distance <= radius_mm && (!best || c.distance < best->distance))
      best = PlanarCurve::Closest{c.point, m_start[i] + c.s, c.distance, 0, i};
  };
  // The seed's neighbourhood along the curve first.
  const std::size_t n = m_curve.pieces.size();
  if (near_piece < n)
    for (std::size_t k = 0; k <= 2 * kSeedPieces; ++k) {
      const auto j = std::ptrdiff_t(near_piece) + std::ptrdiff_t(k) - std::ptrdiff_t(kSeedPieces);
      if (m_curve.closed)
        measure(uint32_t((j % std::ptrdiff_t(n) + std::ptrdiff_t(n)) % std::ptrdiff_t(n)));
      else if (j >= 0 && j < std::ptrdiff_t(n))
        measure(uint32_t(j));
    }
  // Square searches growing from the best so far (or one cell): a piece outside the square p ± r is farther than
  // r, so the best found within r is the nearest.
  const double first = best ? std::max(best->distance, 1e-9) : m_cell;
  for (double r = std::min(first, radius_mm);; r = std::min(2.0 * r, radius_mm)) {
    const BoxGrid& grid = r > kCoarseCells * m_cell ? m_coarse : m_grid;
    grid.visit(p - glm::dvec2(r), p + glm::dvec2(r), measure);
    if ((best && best->distance <= r) || r >= radius_mm) break;
  }
  if (best) {
    const double side = cross2(m_curve.pieces[best->piece].tangent(best->s - m_start[best->piece]), p - best->point);
    best->side = side > 0 ? 1 : (side < 0 ? -1 : 0);
  }
  return best;
}

glm::dvec2 PlanarCurveIndex::tangent(const PlanarCurve::Closest& at) const {
  return m_curve.pieces[at.piece].tangent(at.s - m_start[at.piece]);
}

}  // namespace tapeline::geometry
