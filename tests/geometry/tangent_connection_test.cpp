// Tests of tangent_connection.hpp: biarcs, connections between lines, arcs and polylines with a hand's noise,
// one-ended connections, trimming at the joints, refusals.
#include "tapeline/geometry/sketch/tangent_connection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace tapeline::geometry;

namespace {

constexpr double kPi = std::numbers::pi;
// The bound on the joint angle, degrees.
constexpr double kJointDeg = 0.1;
// Consecutive pieces of a G1 curve: tangents agree to rounding, degrees.
constexpr double kG1Deg = 1e-6;
// A connection follows the stroke within the stroke's own end gaps plus this, mm (the biarcs between knots
// 12 mm apart cut the smoothed stroke's bends by well under 1 mm at a designer's curvatures).
constexpr double kFollowMm = 1.5;

// Consecutive pieces share end points and tangents.
void expect_g1(const PlanarCurve& c) {
  for (std::size_t i = 0; i + 1 < c.pieces.size(); ++i) {
    const auto& p = c.pieces[i];
    const auto& q = c.pieces[i + 1];
    EXPECT_LE(glm::length(p.b - q.a), 1e-9);
    EXPECT_LE(angle_deg(p.tangent(p.length()), q.tangent(0.0)), kG1Deg) << "between pieces " << i << " and " << i + 1;
  }
}

// A hand-drawn stroke along f(t) for t in [0, 1]: slow drift and wobble across it, 1 mm steps.
template <class F>
std::vector<glm::dvec2> hand(F f, double drift_mm, std::mt19937& rng) {
  std::uniform_real_distribution<double> phase(0.0, 2 * kPi);
  const double p1 = phase(rng), p2 = phase(rng);
  std::vector<glm::dvec2> out;
  for (int i = 0; i <= 400; ++i) {
    const double t = i / 400.0;
    const glm::dvec2 a = f(std::max(0.0, t - 1e-3)), b = f(std::min(1.0, t + 1e-3));
    const glm::dvec2 n = glm::normalize(glm::dvec2(-(b - a).y, (b - a).x));
    out.push_back(f(t) + (drift_mm * std::sin(2 * kPi * t + p1) + 0.15 * std::sin(2 * kPi * 12 * t + p2)) * n);
  }
  return out;
}

}  // namespace

TEST(Biarc, JoinsPointsWithTheirTangents) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-50, 50), a(-kPi, kPi);
  int made = 0;
  for (int i = 0; i < 500; ++i) {
    const glm::dvec2 p0(u(rng), u(rng)), p1(u(rng), u(rng));
    const double a0 = a(rng), a1 = a(rng);
    const glm::dvec2 t0(std::cos(a0), std::sin(a0)), t1(std::cos(a1), std::sin(a1));
    const auto b = biarc(p0, t0, p1, t1);
    if (!b) continue;
    ++made;
    ASSERT_FALSE(b->pieces.empty());
    EXPECT_LE(glm::length(b->pieces.front().a - p0), 1e-9);
    EXPECT_LE(glm::length(b->pieces.back().b - p1), 1e-9);
    EXPECT_LE(angle_deg(b->tangent(0.0), t0), kG1Deg);
    EXPECT_LE(angle_deg(b->tangent(b->length()), t1), kG1Deg);
    expect_g1(*b);
  }
  EXPECT_GE(made, 450);  // only tangents both pointing back along the chord admit none
  EXPECT_FALSE(biarc({0, 0}, {1, 0}, {0, 0}, {1, 0}));
  // Collinear: a straight line.
  const auto line = biarc({0, 0}, {1, 0}, {10, 0}, {1, 0});
  ASSERT_TRUE(line);
  for (const auto& p : line->pieces) EXPECT_FALSE(p.arc);
  EXPECT_NEAR(line->length(), 10.0, 1e-9);
}

// Fig. 3c: a stroke between the end of a horizontal line and a vertical line 60 mm on, curving between them.
TEST(TangentConnection, MeetsBothCurvesWithTheirTangents) {
  std::mt19937 rng(11);
  const std::vector<PlanarCurve> curves{polyline_curve(std::vector<glm::dvec2>{{-100, 0}, {0, 0}}, false),
                                        polyline_curve(std::vector<glm::dvec2>{{60, 40}, {60, 140}}, false)};
  for (int trial = 0; trial < 40; ++trial) {
    const double gap = 0.5 + 0.15 * trial;  // the stroke starts and ends this far off the curves
    auto f = [&](double t) {
      const double a = t * kPi / 2;  // a quarter ellipse from (0, gap) to (60 - gap, 40)
      return glm::dvec2((60.0 - gap) * std::sin(a), gap + (40.0 - gap) * (1 - std::cos(a)));
    };
    const auto stroke = hand(f, 0.6, rng);
    const auto c = tangent_connection(stroke, curves);
    ASSERT_TRUE(c) << c.error();
    ASSERT_TRUE(c->start && c->end);
    EXPECT_EQ(c->start->curve, 0u);
    EXPECT_EQ(c->end->curve, 1u);
    EXPECT_LE(c->start_angle_deg, kJointDeg);
    EXPECT_LE(c->end_angle_deg, kJointDeg);
    EXPECT_LE(glm::length(c->curve.pieces.front().a - c->start->point), 1e-9);
    EXPECT_LE(glm::length(c->curve.pieces.back().b - c->end->point), 1e-9);
    EXPECT_LE(c->max_deviation_mm, std::max(c->start->gap_mm, c->end->gap_mm) + kFollowMm) << "trial " << trial;
    expect_g1(c->curve);
    // The joints' trims: the line keeps what arrives at (0, 0), the vertical line what leaves (60, 40) upwards.
    const PlanarCurve a = trim_at_joint(curves[0], *c->start, true), b = trim_at_joint(curves[1], *c->end, false);
    EXPECT_NEAR(a.length(), c->start->s, 1e-9);
    EXPECT_NEAR(c->start->point.x, 0.0, 0.01);
    EXPECT_LE(glm::length(a.pieces.back().b - c->start->point), 1e-9);
    EXPECT_LE(glm::length(b.pieces.front().a - c->end->point), 1e-9);
    EXPECT_NEAR(b.length(), 100.0 - c->end->s, 1e-9);
  }
}

// A connection between two polyline curves of 1 mm segments (projected features) and drawn the other way.
TEST(TangentConnection, BetweenPolylinesDrawnBackwards) {
  std::vector<glm::dvec2> arc1, arc2;
  for (int i = 0; i <= 90; ++i)
    arc1.push_back({50.0 * std::cos(kPi + i * kPi / 180), 50.0 * std::sin(kPi + i * kPi / 180)});
  for (int i = 0; i <= 100; ++i) arc2.push_back({120.0 + i, -50.0});
  const std::vector<PlanarCurve> curves{polyline_curve(arc2, false), polyline_curve(arc1, false)};
  std::mt19937 rng(5);
  // From the line's start (120, -50) back to the arc's end (0, -50): a sagging stroke between them.
  const auto stroke =
      hand([](double t) { return glm::dvec2(120.0 - 120.0 * t, -50.0 - 15.0 * std::sin(kPi * t)); }, 0.4, rng);
  const auto c = tangent_connection(stroke, curves);
  ASSERT_TRUE(c) << c.error();
  ASSERT_TRUE(c->start && c->end);
  EXPECT_EQ(c->start->curve, 0u);
  EXPECT_FALSE(c->start->along_curve);  // drawn against the line's direction
  EXPECT_EQ(c->end->curve, 1u);
  EXPECT_LE(c->start_angle_deg, kJointDeg);
  EXPECT_LE(c->end_angle_deg, kJointDeg);
  expect_g1(c->curve);
}

TEST(TangentConnection, OneEndFree) {
  const std::vector<PlanarCurve> curves{polyline_curve(std::vector<glm::dvec2>{{-100, 0}, {0, 0}}, false)};
  std::mt19937 rng(2);
  const auto stroke = hand([](double t) { return glm::dvec2(80 * t, 30 * t * t); }, 0.3, rng);
  const auto c = tangent_connection(stroke, curves);
  ASSERT_TRUE(c) << c.error();
  EXPECT_TRUE(c->start);
  EXPECT_FALSE(c->end);
  EXPECT_LE(c->start_angle_deg, kJointDeg);
  EXPECT_LE(glm::length(c->curve.pieces.back().b - stroke.back()), 1e-9);  // ends where the stroke ends
  expect_g1(c->curve);
}

TEST(TangentConnection, RefusesStrokesNearNothing) {
  const std::vector<PlanarCurve> curves{polyline_curve(std::vector<glm::dvec2>{{-100, 0}, {0, 0}}, false)};
  EXPECT_FALSE(tangent_connection(std::vector<glm::dvec2>{{50, 50}, {90, 90}}, curves));
  EXPECT_FALSE(tangent_connection(std::vector<glm::dvec2>{{0, 1}, {0, 1}}, curves));
  EXPECT_FALSE(tangent_connection(std::vector<glm::dvec2>{{0, 1}, {std::nan(""), 1}}, curves));
  EXPECT_FALSE(tangent_connection(std::vector<glm::dvec2>{{0, 1}, {40, 1}}, std::vector<PlanarCurve>{}));
}
