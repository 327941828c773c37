// Exact planar curves (see planar_curve.hpp): pieces, chains, closest points, sampling, trimming.
#include "tapeline/geometry/sketch/planar_curve.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

namespace tapeline::geometry {

namespace {

constexpr double kPi = std::numbers::pi;

glm::dvec2 polar(double angle) { return {std::cos(angle), std::sin(angle)}; }
double cross2(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }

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
  if (arc) return {center - glm::dvec2(radius), center + glm::dvec2(radius)};
  return {glm::min(a, b), glm::max(a, b)};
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

namespace {
int64_t cell_key(int64_t x, int64_t y) { return x * 73856093 ^ y * 19349663; }
}  // namespace

PlanarCurveIndex::PlanarCurveIndex(const PlanarCurve& curve, double cell_mm) : m_curve(curve) {
  double total = 0.0;
  for (const auto& p : curve.pieces) {
    m_start.push_back(total);
    total += p.length();
  }
  m_cell = cell_mm > 0 ? cell_mm : 4.0 * total / double(std::max<std::size_t>(1, curve.pieces.size()));
  m_cell = std::max(m_cell, 1e-6);
  for (std::size_t i = 0; i < curve.pieces.size(); ++i) {
    const auto [lo, hi] = curve.pieces[i].bounds();
    for (auto x = int64_t(std::floor(lo.x / m_cell)); x <= int64_t(std::floor(hi.x / m_cell)); ++x)
      for (auto y = int64_t(std::floor(lo.y / m_cell)); y <= int64_t(std::floor(hi.y / m_cell)); ++y)
        m_cells[cell_key(x, y)].push_back(uint32_t(i));
  }
}

std::optional<PlanarCurve::Closest> PlanarCurveIndex::closest(glm::dvec2 p, double radius_mm) const {
  // Square searches growing from one cell: a piece outside the square p ± r is farther than r, so the best found
  // within r is the nearest.
  std::optional<PlanarCurve::Closest> best;
  for (double r = std::min(m_cell, radius_mm);; r = std::min(2.0 * r, radius_mm)) {
    const auto x0 = int64_t(std::floor((p.x - r) / m_cell)), x1 = int64_t(std::floor((p.x + r) / m_cell));
    const auto y0 = int64_t(std::floor((p.y - r) / m_cell)), y1 = int64_t(std::floor((p.y + r) / m_cell));
    for (int64_t x = x0; x <= x1; ++x)
      for (int64_t y = y0; y <= y1; ++y) {
        const auto it = m_cells.find(cell_key(x, y));
        if (it == m_cells.end()) continue;
        for (const uint32_t i : it->second) {
          const auto c = m_curve.pieces[i].closest(p);
          if (c.distance <= radius_mm && (!best || c.distance < best->distance))
            best = PlanarCurve::Closest{c.point, m_start[i] + c.s, c.distance, 0, i};
        }
      }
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
