// Template fits on the imaging plane: line segments, circular arcs/circles, elliptic arcs/ellipses.
//
// Supports: any number of points >= the minimum of each fit (2 line, 3 circle, 5 ellipse), in any order
// along the stroke; the arc extents follow the drawing direction (sweeps are signed, counter-clockwise
// positive, and may exceed a full turn when the stroke overlaps itself).
// Circles: Hyper fit (Al-Sharadqah & Chernov 2009; unbiased to second order, unlike Kasa on short arcs),
// then Levenberg–Marquardt on the orthogonal distances. Ellipses: direct least squares in the numerically
// stable Halíř–Flusser form on normalised data, then Levenberg–Marquardt on the orthogonal distances.
// Does not support: weighted points; hyperbola/parabola fits (a non-elliptic conic is an error).
#pragma once

#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <span>
#include <string>

namespace tapeline::geometry {

struct FitQuality {
  double rms_mm = 0.0;    // RMS orthogonal distance of the points to the fitted curve, mm
  double max_mm = 0.0;    // largest orthogonal distance, mm
  double coverage = 0.0;  // fraction of points within FitOptions::coverage_tolerance_mm of the curve, 0..1
};

struct FitOptions {
  double coverage_tolerance_mm = 1.0;  // distance counted as "on the curve" for FitQuality::coverage, mm
  int max_iterations = 30;             // Levenberg–Marquardt iterations (geometric refinement)
  double closed_sweep_turns = 0.92;    // an arc sweeping at least this many turns is a closed circle/ellipse
};

struct LineFit {
  glm::dvec2 start{0.0}, end{0.0};  // mm: the first and last point projected onto the fitted line
  glm::dvec2 direction{1.0, 0.0};   // unit direction of the line, from start towards end where they differ
  double length_mm = 0.0;
  FitQuality quality;
};

struct CircleFit {
  glm::dvec2 center{0.0};  // mm
  double radius_mm = 0.0;
  double start_rad = 0.0;  // angle of the first point about the centre, radians from +x
  double sweep_rad = 0.0;  // signed sweep following the points, radians (CCW positive)
  bool closed = false;     // |sweep| >= closed_sweep_turns full turns
  FitQuality quality;
  [[nodiscard]] glm::dvec2 point(double angle_rad) const;
};

struct EllipseFit {
  glm::dvec2 center{0.0};      // mm
  double semi_major_mm = 0.0;  // a >= b
  double semi_minor_mm = 0.0;
  double rotation_rad = 0.0;  // direction of the major axis from +x, radians in (-pi/2, pi/2]
  double start_param = 0.0;   // eccentric-anomaly parameter of the first point, radians
  double sweep_param = 0.0;   // signed parameter sweep following the points, radians
  bool closed = false;
  FitQuality quality;
  [[nodiscard]] glm::dvec2 point(double param_rad) const;
};

// Total least squares line. Error when the points have no extent.
tl::expected<LineFit, std::string> fit_line(std::span<const glm::dvec2> points, const FitOptions& options = {});
// Hyper + geometric circle. Error for < 3 points or (nearly) collinear points.
tl::expected<CircleFit, std::string> fit_circle(std::span<const glm::dvec2> points, const FitOptions& options = {});
// Halíř–Flusser + geometric ellipse. Error for < 5 points or when the best conic is not an ellipse.
tl::expected<EllipseFit, std::string> fit_ellipse(std::span<const glm::dvec2> points, const FitOptions& options = {});

// Orthogonal distance of p to the ellipse (and the foot point's parameter); exposed for tests.
struct EllipseFoot {
  double distance_mm = 0.0;  // signed: positive outside
  double param_rad = 0.0;
};
EllipseFoot ellipse_foot(const EllipseFit& e, glm::dvec2 p);

}  // namespace tapeline::geometry
