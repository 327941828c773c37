// Tests for tapeline/geometry/sketch/primitive_fit.hpp: exact recovery, noise behaviour, degenerate input.
#include "tapeline/geometry/sketch/primitive_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace tapeline::geometry {
namespace {

constexpr double kPi = std::numbers::pi;
// Exact data: the fits converge to double rounding of the coordinates (about 1e-13 relative).
constexpr double kExactMm = 1e-7;

std::vector<glm::dvec2> arc_points(glm::dvec2 c, double r, double start, double sweep, int n, double sigma = 0.0,
                                   unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma > 0 ? sigma : 1.0);
  std::vector<glm::dvec2> out;
  for (int i = 0; i < n; ++i) {
    const double t = start + sweep * double(i) / double(n - 1);
    glm::dvec2 p = c + r * glm::dvec2(std::cos(t), std::sin(t));
    if (sigma > 0) p += glm::dvec2(noise(rng), noise(rng));
    out.push_back(p);
  }
  return out;
}

TEST(FitLine, ExactAndExtents) {
  std::vector<glm::dvec2> pts;
  for (int i = 0; i <= 10; ++i) pts.push_back({3.0 + 2.0 * i, -1.0 + 1.0 * i});
  const auto f = fit_line(pts);
  ASSERT_TRUE(f);
  EXPECT_NEAR(glm::length(f->start - pts.front()), 0.0, kExactMm);
  EXPECT_NEAR(glm::length(f->end - pts.back()), 0.0, kExactMm);
  EXPECT_NEAR(f->length_mm, std::sqrt(500.0), kExactMm);
  EXPECT_NEAR(f->quality.rms_mm, 0.0, kExactMm);
  EXPECT_EQ(f->quality.coverage, 1.0);
  // The direction is the drawing's, unit length, whichever way the points run.
  EXPECT_NEAR(glm::length(f->direction - glm::normalize(glm::dvec2(2.0, 1.0))), 0.0, kExactMm);
  std::vector<glm::dvec2> back(pts.rbegin(), pts.rend());
  const auto r = fit_line(back);
  ASSERT_TRUE(r);
  EXPECT_NEAR(glm::length(r->direction + f->direction), 0.0, kExactMm);
  EXPECT_FALSE(fit_line(std::vector<glm::dvec2>{{1, 1}, {1, 1}}));
}

TEST(FitCircle, ExactFullAndPartial) {
  for (double sweep : {kPi / 3, kPi / 2, kPi, 2 * kPi}) {
    const auto pts = arc_points({10, -4}, 25.0, 0.3, sweep, 50);
    const auto f = fit_circle(pts);
    ASSERT_TRUE(f);
    EXPECT_NEAR(f->radius_mm, 25.0, kExactMm);
    EXPECT_NEAR(f->center.x, 10.0, kExactMm);
    EXPECT_NEAR(f->center.y, -4.0, kExactMm);
    EXPECT_NEAR(f->sweep_rad, sweep, 1e-9);
    EXPECT_NEAR(f->start_rad, 0.3, 1e-9);
    EXPECT_EQ(f->closed, sweep > 6.0);
  }
  // Clockwise drawing: negative sweep.
  const auto cw = fit_circle(arc_points({0, 0}, 5.0, 1.0, -2.0, 30));
  ASSERT_TRUE(cw);
  EXPECT_NEAR(cw->sweep_rad, -2.0, 1e-9);
}

// Hyper + geometric refinement is unbiased where Kasa is not: a short noisy arc keeps its radius.
// Over 40 noisy draws (sigma 2% R per coordinate, 400 points) the mean radius error stays within 0.3%
// (Kasa loses several % on a 90° arc at this noise); single draws scatter as the statistics allow.
TEST(FitCircle, ShortNoisyArcsKeepTheirRadius) {
  for (double span_deg : {90.0, 120.0, 180.0, 360.0}) {
    double worst = 0.0, mean = 0.0;
    constexpr int kDraws = 40;
    for (unsigned seed = 1; seed <= kDraws; ++seed) {
      const auto pts = arc_points({0, 0}, 50.0, 0.2, span_deg * kPi / 180.0, 400, 0.02 * 50.0, seed);
      const auto f = fit_circle(pts);
      ASSERT_TRUE(f);
      const double e = (f->radius_mm - 50.0) / 50.0;
      worst = std::max(worst, std::abs(e));
      mean += e / kDraws;
    }
    EXPECT_LT(std::abs(mean), 0.003) << span_deg << "°";  // unbiased
    EXPECT_LT(worst, span_deg >= 180.0 ? 0.01 : 0.025) << span_deg << "°";
  }
}

TEST(FitCircle, RefusesCollinearPoints) {
  std::vector<glm::dvec2> pts;
  for (int i = 0; i < 20; ++i) pts.push_back({double(i), 2.0 * i});
  EXPECT_FALSE(fit_circle(pts));
  EXPECT_FALSE(fit_circle(std::vector<glm::dvec2>{{0, 0}, {1, 1}}));
}

TEST(FitEllipse, ExactRecovery) {
  EllipseFit truth{.center = {5, 7}, .semi_major_mm = 40, .semi_minor_mm = 15, .rotation_rad = 0.6};
  for (double sweep : {kPi, 2 * kPi}) {
    std::vector<glm::dvec2> pts;
    for (int i = 0; i < 80; ++i) pts.push_back(truth.point(0.4 + sweep * i / 79.0));
    const auto f = fit_ellipse(pts);
    ASSERT_TRUE(f) << f.error();
    EXPECT_NEAR(f->semi_major_mm, 40.0, kExactMm);
    EXPECT_NEAR(f->semi_minor_mm, 15.0, kExactMm);
    EXPECT_NEAR(f->center.x, 5.0, kExactMm);
    EXPECT_NEAR(f->center.y, 7.0, kExactMm);
    EXPECT_NEAR(f->rotation_rad, 0.6, 1e-9);
    EXPECT_NEAR(std::abs(f->sweep_param), sweep, 1e-6);
    EXPECT_LT(f->quality.max_mm, kExactMm);
  }
}

TEST(FitEllipse, FootPointsAreOrthogonal) {
  const EllipseFit e{.center = {0, 0}, .semi_major_mm = 30, .semi_minor_mm = 10, .rotation_rad = -0.3};
  for (glm::dvec2 p : {glm::dvec2{40, 5}, glm::dvec2{3, 2}, glm::dvec2{-12, 25}, glm::dvec2{0.5, -0.2}}) {
    const auto foot = ellipse_foot(e, p);
    const glm::dvec2 q = e.point(foot.param_rad);
    EXPECT_NEAR(std::abs(foot.distance_mm), glm::length(p - q), 1e-9);
    // The residual is orthogonal to the tangent there.
    const glm::dvec2 tangent = e.point(foot.param_rad + 1e-6) - e.point(foot.param_rad - 1e-6);
    EXPECT_NEAR(glm::dot(glm::normalize(tangent), p - q), 0.0, 1e-5);
  }
}

TEST(FitEllipse, NoisyAndDegenerate) {
  EllipseFit truth{.center = {0, 0}, .semi_major_mm = 50, .semi_minor_mm = 30, .rotation_rad = 0.2};
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::vector<glm::dvec2> pts;
  for (int i = 0; i < 200; ++i) pts.push_back(truth.point(2 * kPi * i / 200.0) + glm::dvec2(noise(rng), noise(rng)));
  const auto f = fit_ellipse(pts);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->semi_major_mm, 50.0, 0.5);
  EXPECT_NEAR(f->semi_minor_mm, 30.0, 0.5);
  EXPECT_NEAR(f->quality.rms_mm, 0.5, 0.1);  // the orthogonal part of isotropic 2-D noise: sigma
  std::vector<glm::dvec2> line;
  for (int i = 0; i < 20; ++i) line.push_back({double(i), 0.0});
  EXPECT_FALSE(fit_ellipse(line));
  EXPECT_FALSE(fit_ellipse(std::vector<glm::dvec2>{{0, 0}, {1, 0}, {0, 1}}));
}

}  // namespace
}  // namespace tapeline::geometry
