// Crossings of pieces' carriers (see piece_geometry.hpp).
#include "piece_geometry.hpp"

#include <cmath>
#include <numbers>

namespace tapeline::geometry::sketch_steps {

namespace {
constexpr double kPi = std::numbers::pi;
}  // namespace

bool parameter_on(const CurvePiece& p, glm::dvec2 q, double& s) {
  if (!p.arc) {
    const glm::dvec2 ab = p.b - p.a;
    const double l2 = glm::dot(ab, ab);
    if (!(l2 > 0)) return false;
    const double t = glm::dot(q - p.a, ab) / l2;
    if (t < 0 || t > 1) return false;
    s = t * std::sqrt(l2);
    return true;
  }
  const glm::dvec2 d = q - p.center;
  double a = std::atan2(d.y, d.x) - p.start;
  if (p.sweep >= 0) {
    a = std::fmod(a, 2 * kPi);
    if (a < 0) a += 2 * kPi;
    if (a > p.sweep) return false;
  } else {
    a = std::fmod(a, 2 * kPi);
    if (a > 0) a -= 2 * kPi;
    if (a < p.sweep) return false;
  }
  s = p.radius * std::abs(a);
  return true;
}

UpToTwo<glm::dvec2> carrier_crossings(const CurvePiece& p, const CurvePiece& q) {
  UpToTwo<glm::dvec2> out;
  if (!p.arc && !q.arc) {
    const glm::dvec2 r = p.b - p.a, s = q.b - q.a;
    const double den = cross2(r, s);
    if (std::abs(den) <= 1e-15 * glm::length(r) * glm::length(s)) return out;  // parallel
    out.push_back(p.a + (cross2(q.a - p.a, s) / den) * r);
    return out;
  }
  if (p.arc != q.arc) {
    const CurvePiece& l = p.arc ? q : p;
    const CurvePiece& c = p.arc ? p : q;
    const glm::dvec2 r = l.b - l.a, f = l.a - c.center;
    const double A = glm::dot(r, r), B = 2 * glm::dot(f, r), C = glm::dot(f, f) - c.radius * c.radius;
    const double disc = B * B - 4 * A * C;
    if (!(A > 0) || disc < 0) return out;
    const double sq = std::sqrt(disc);
    out.push_back(l.a + ((-B - sq) / (2 * A)) * r);
    if (sq > 0) out.push_back(l.a + ((-B + sq) / (2 * A)) * r);
    return out;
  }
  const glm::dvec2 d = q.center - p.center;
  const double dist = glm::length(d);
  if (!(dist > 0) || dist > p.radius + q.radius || dist < std::abs(p.radius - q.radius)) return out;
  const double a = (p.radius * p.radius - q.radius * q.radius + dist * dist) / (2 * dist);
  const double h2 = p.radius * p.radius - a * a;
  const glm::dvec2 m = p.center + (a / dist) * d, perp = left_normal(d / dist);
  const double h = std::sqrt(std::max(h2, 0.0));
  out.push_back(m + h * perp);
  if (h > 0) out.push_back(m - h * perp);
  return out;
}

UpToTwo<PieceCrossing> piece_crossings(const CurvePiece& p, const CurvePiece& q) {
  UpToTwo<PieceCrossing> out;
  for (const glm::dvec2 x : carrier_crossings(p, q)) {
    PieceCrossing c{.point = x};
    if (parameter_on(p, x, c.s_p) && parameter_on(q, x, c.s_q)) out.push_back(c);
  }
  return out;
}

}  // namespace tapeline::geometry::sketch_steps
