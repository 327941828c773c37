// Tests for tapeline/geometry/sketch/stroke.hpp: checks, re-sampling, Savitzky–Golay, B-spline approximation.
#include "tapeline/geometry/sketch/stroke.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace tapeline::geometry {
namespace {

// Double rounding over a few thousand additions: far below any drawing precision.
constexpr double kExact = 1e-9;  // mm

std::vector<glm::dvec2> polyline(std::initializer_list<glm::dvec2> p) { return p; }

TEST(CheckStroke, RefusesWhatCannotBeBeautified) {
  EXPECT_NE(check_stroke({}).error().find("0 sample"), std::string::npos);
  auto one = stroke_from_points(polyline({{1, 1}}));
  EXPECT_NE(check_stroke(one).error().find("1 sample"), std::string::npos);
  auto same = stroke_from_points(polyline({{1, 1}, {1, 1}, {1, 1}}));
  EXPECT_NE(check_stroke(same).error().find("same place"), std::string::npos);
  auto nan = stroke_from_points(polyline({{0, 0}, {std::nan(""), 1}, {2, 2}}));
  EXPECT_NE(check_stroke(nan).error().find("sample 1 is not finite"), std::string::npos);
  auto inf = stroke_from_points(polyline({{0, 0}, {1, 1}, {std::numeric_limits<double>::infinity(), 2}}));
  EXPECT_NE(check_stroke(inf).error().find("sample 2"), std::string::npos);
  // Finite but absurd (found by fuzzing: squared distances overflowed to infinity).
  auto huge = stroke_from_points(polyline({{0, 0}, {1, 1}, {50.0, -5.7e214}}));
  EXPECT_NE(check_stroke(huge).error().find("sample 2 is out of range"), std::string::npos);
  auto back = stroke_from_points(polyline({{0, 0}, {1, 1}, {2, 2}}));
  back.samples[2].t_ms = 5.0;
  EXPECT_NE(check_stroke(back).error().find("back in time"), std::string::npos);
  EXPECT_TRUE(check_stroke(stroke_from_points(polyline({{0, 0}, {1, 0}}))));
}

TEST(Resample, EvenSpacingAndExactEnds) {
  const auto pts = polyline({{0, 0}, {10, 0}, {10, 0}, {10, 5.05}});  // a repeated sample and a corner
  const auto r = resample(pts, {.spacing_mm = 0.1});
  EXPECT_NEAR(r.length_mm, 15.05, kExact);
  EXPECT_EQ(r.points.front(), pts.front());
  EXPECT_EQ(r.points.back(), pts.back());
  ASSERT_EQ(r.points.size(), 152u);       // ceil(15.05 / 0.1) segments
  EXPECT_LE(r.spacing_mm, 0.1 + kExact);  // the length divided evenly: never coarser than asked
  EXPECT_GE(r.spacing_mm, 0.1 * 150.0 / 151.0);
  // Every step is the spacing (along the polyline; the one across the corner is a chord, shorter).
  int chords = 0;
  for (std::size_t i = 1; i < r.points.size(); ++i) {
    const double d = glm::length(r.points[i] - r.points[i - 1]);
    if (std::abs(d - r.spacing_mm) > kExact) {
      ++chords;
      EXPECT_LT(d, r.spacing_mm);
    }
  }
  EXPECT_LE(chords, 1);
}

TEST(Resample, CoarsensPastTheCap) {
  const auto r = resample(polyline({{0, 0}, {1000, 0}}), {.spacing_mm = 0.1, .max_points = 1000});
  EXPECT_EQ(r.points.size(), 1000u);
  EXPECT_NEAR(r.spacing_mm, 1000.0 / 999.0, kExact);
}

TEST(SavitzkyGolay, ReproducesPolynomialsUpToItsDegree) {
  std::vector<glm::dvec2> pts;
  for (int i = 0; i <= 200; ++i) {
    const double x = 0.1 * i;
    pts.push_back({x, 0.3 * x * x * x - 2.0 * x * x + x - 4.0});
  }
  const auto s = savitzky_golay(pts, 0.1, {}, {.window_mm = 2.0, .degree = 3});
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR(glm::length(s[i] - pts[i]), 0.0, 1e-7) << i;
}

TEST(SavitzkyGolay, KeepsPinsAndEndsAndSmoothsNoise) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<glm::dvec2> pts;
  // An L: a corner at sample 100.
  for (int i = 0; i <= 100; ++i) pts.push_back({0.1 * i, noise(rng)});
  for (int i = 1; i <= 100; ++i) pts.push_back({10.0 + noise(rng), 0.1 * i});
  const std::vector<std::size_t> pins{100};
  const auto s = savitzky_golay(pts, 0.1, pins, {.window_mm = 2.0, .degree = 3});
  EXPECT_EQ(s[0], pts[0]);
  EXPECT_EQ(s[100], pts[100]);
  EXPECT_EQ(s.back(), pts.back());
  double raw = 0.0, smooth = 0.0;
  for (int i = 20; i < 80; ++i) {
    raw += pts[std::size_t(i)].y * pts[std::size_t(i)].y;
    smooth += s[std::size_t(i)].y * s[std::size_t(i)].y;
  }
  EXPECT_LT(smooth, 0.25 * raw);  // noise power drops (about 1/window for white noise)
  // The corner stays sharp: samples next to it do not drift towards the other leg.
  EXPECT_LT(std::abs(s[99].y), 0.2);
  EXPECT_LT(std::abs(s[101].x - 10.0), 0.2);
  // The on-demand smoother gives the same values.
  const SavitzkyGolaySmoother smoother(pts, 0.1, pins, {.window_mm = 2.0, .degree = 3});
  for (std::size_t i = 0; i < pts.size(); i += 7) EXPECT_EQ(smoother(i), s[i]);
}

TEST(BSpline, MeetsItsToleranceThroughTheEnds) {
  std::vector<glm::dvec2> pts;
  for (int i = 0; i <= 400; ++i) {
    const double t = double(i) / 400.0;
    pts.push_back({100.0 * t, 20.0 * std::sin(6.0 * t) + 5.0 * std::sin(17.0 * t)});
  }
  const auto fit = fit_bspline(pts, {.tolerance_mm = 0.05});
  EXPECT_LE(fit.max_deviation_mm, 0.05);
  EXPECT_LE(fit.rms_deviation_mm, fit.max_deviation_mm);
  EXPECT_EQ(fit.spline.degree, 3);
  EXPECT_EQ(fit.spline.knots.size(), fit.spline.control.size() + 4);
  EXPECT_NEAR(glm::length(fit.spline.sample(2).front() - pts.front()), 0.0, kExact);
  EXPECT_NEAR(glm::length(fit.spline.sample(2).back() - pts.back()), 0.0, kExact);
  for (std::size_t i = 1; i < fit.spline.knots.size(); ++i) EXPECT_LE(fit.spline.knots[i - 1], fit.spline.knots[i]);
  // A straight line needs no refinement.
  const auto line = fit_bspline(polyline({{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}}), {.tolerance_mm = 1e-6});
  EXPECT_EQ(line.spline.control.size(), 4u);
  EXPECT_LT(line.max_deviation_mm, 1e-6);
}

TEST(BSpline, StopsAtTheControlPointCap) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  std::vector<glm::dvec2> pts;
  for (int i = 0; i < 500; ++i) pts.push_back({double(i), u(rng)});
  const auto fit = fit_bspline(pts, {.tolerance_mm = 1e-3, .max_control_points = 40});
  EXPECT_LE(fit.spline.control.size(), 40u);
  EXPECT_GT(fit.max_deviation_mm, 1e-3);  // noise cannot be followed with 40 control points: it says so
}

}  // namespace
}  // namespace tapeline::geometry
