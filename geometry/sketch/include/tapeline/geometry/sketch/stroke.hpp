// Strokes on the imaging plane and their preparation (Song & Shimada 2009, §3.1): even re-sampling,
// corner-preserving Savitzky–Golay smoothing and least-squares cubic B-spline approximation.
//
// Supports: open and closed strokes of any length; 10^6 samples (re-sampling coarsens its spacing past
// `max_points` and says so); strokes with repeated samples (dropped), pauses, and corners.
// Does not support: strokes with several pen-ups (one Stroke is one pen-down..pen-up), timestamps that
// go backwards (check_stroke refuses them: the sample order is the drawing order).
// Each step is a free function with an options struct and can be used alone.
#pragma once

#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tapeline::geometry {

struct StrokeSample {
  double t_ms = 0.0;              // ms since an arbitrary origin, non-decreasing within a stroke
  glm::dvec2 position{0.0};       // mm on the imaging plane
  double pressure = 1.0;          // 0..1 (1 when the device reports none)
  double tilt_x_deg = 0.0;        // degrees, 0 when not reported
  double tilt_y_deg = 0.0;        // degrees, 0 when not reported
  std::uint32_t buttons = 0;      // bit 0 tip, bit 1 barrel 1, bit 2 barrel 2, bit 3 eraser
  std::optional<glm::dvec2> raw;  // the device's own units, when the stroke came from a pen device
};

struct Stroke {
  std::vector<StrokeSample> samples;  // drawing order
};

// Builds a stroke from bare positions (mm), 10 ms apart, pressure 1; for tests and tools.
Stroke stroke_from_points(std::span<const glm::dvec2> points);

struct StrokeCheckOptions {
  std::size_t max_samples = 10'000'000;  // refuse larger strokes (memory guard), samples
  double min_extent_mm = 1e-6;           // bounding-box diagonal below this is "all samples identical", mm
  double max_coordinate_mm = 1e9;        // |x|, |y| beyond this (1,000 km) is no drawing: squared
                                         //   distances would overflow, mm
};

// Succeeds when the stroke has >= 2 samples, all finite and within max_coordinate_mm, timestamps
// non-decreasing, and some extent.
// The message names the first offending sample.
tl::expected<void, std::string> check_stroke(const Stroke& stroke, const StrokeCheckOptions& options = {});

struct ResampleOptions {
  double spacing_mm = 0.1;           // target spacing (the minimal feature size of panel design), mm
  std::size_t max_points = 200'000;  // beyond this the spacing grows so the output has at most this many
};

struct Resampled {
  std::vector<glm::dvec2> points;  // first and last input points kept exactly; evenly spaced by arc length
  double spacing_mm = 0.0;         // actual spacing: the length divided evenly, <= the requested one unless
                                   // max_points forced it coarser, mm
  double length_mm = 0.0;          // polyline length of the input, mm
};

// Even re-sampling by arc length. Input: >= 1 point (consecutive duplicates are ignored).
Resampled resample(std::span<const glm::dvec2> points, const ResampleOptions& options = {});

struct SmoothOptions {
  double window_mm = 2.0;  // Savitzky–Golay window length (full width), mm; converted to samples by the spacing
  int degree = 3;          // local polynomial degree (2..5)
};

// Savitzky–Golay smoothing of an evenly spaced polyline (`spacing_mm` apart). Samples listed in `pinned`
// (indices, e.g. corners) and both end points keep their positions exactly; windows never reach across a
// pinned sample, so corners stay sharp. Near pins and ends the window becomes one-sided.
std::vector<glm::dvec2> savitzky_golay(std::span<const glm::dvec2> points, double spacing_mm,
                                       std::span<const std::size_t> pinned = {}, const SmoothOptions& options = {});

// The same smoothing evaluated on demand, one sample at a time: smoother(i) == savitzky_golay(...)[i].
// For pipelines that only need a subset of the samples (fits use a few hundred of a long stroke's
// thousands). Keeps a view of `points`: they must outlive the smoother. Not thread-safe (weight cache).
class SavitzkyGolaySmoother {
 public:
  SavitzkyGolaySmoother(std::span<const glm::dvec2> points, double spacing_mm, std::span<const std::size_t> pinned = {},
                        const SmoothOptions& options = {});
  [[nodiscard]] glm::dvec2 operator()(std::size_t index) const;

 private:
  std::span<const glm::dvec2> m_points;
  int m_degree = 3;
  int m_half = 0;                                           // half window, samples (0: no smoothing)
  std::vector<std::size_t> m_pins;                          // sorted, ends included
  std::vector<double> m_interior;                           // weights of the symmetric window
  mutable std::vector<std::vector<double>> m_edge_weights;  // one-sided windows, filled on first use
};

struct BSpline {
  int degree = 3;
  std::vector<double> knots;                          // clamped, non-decreasing, size = control.size() + degree + 1
  std::vector<glm::dvec2> control;                    // mm
  [[nodiscard]] glm::dvec2 evaluate(double u) const;  // u in [knots[degree], knots[control.size()]]
  [[nodiscard]] std::vector<glm::dvec2> sample(std::size_t count) const;  // evenly in u, ends included
};

struct BSplineFitOptions {
  double tolerance_mm = 0.25;           // stop adding knots when the max deviation is below this, mm
  std::size_t min_control_points = 4;   // start here (a single cubic Bézier)
  std::size_t max_control_points = 96;  // give up refining beyond this many
  double smoothing = 1e-6;              // second-difference regulariser on the control polygon, dimensionless
};

struct BSplineFit {
  BSpline spline;
  double max_deviation_mm = 0.0;  // max distance from a data point to the curve at its parameter, mm
  double rms_deviation_mm = 0.0;  // mm
};

// Least-squares clamped cubic B-spline through the end points, chord-length parameterised, uniform knots;
// the knot spans double each round until the deviation tolerance holds or the cap is reached.
// Input: >= 2 points.
BSplineFit fit_bspline(std::span<const glm::dvec2> points, const BSplineFitOptions& options = {});

}  // namespace tapeline::geometry
