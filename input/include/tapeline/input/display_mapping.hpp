// Mapping the tablet's active area onto a monitor (pen display) or a window, and its calibration.
//
// map(): normalised tablet coordinates (0..1, y down as reported) -> target pixels. With keep_aspect the
// active area is fitted into the target without distortion (centred; the rest of the target is unreachable,
// as the Wacom driver's "force proportions"). A calibration is an affine correction found from taps on
// known targets (four corners in practice; >= 3 non-collinear needed), least squares, stored in a JSON
// config file that is written atomically.
#pragma once

#include <tl/expected.hpp>

#include <array>
#include <span>
#include <string>

namespace tapeline::input {

struct Point2 {
  double x = 0.0, y = 0.0;
};

struct TargetRect {
  double x = 0.0, y = 0.0;           // pixels: top-left of the monitor or window on the desktop
  double width = 1.0, height = 1.0;  // pixels
};

struct DisplayMapping {
  TargetRect target;
  double tablet_width_mm = 0.0, tablet_height_mm = 0.0;  // active area (0: unknown, aspect not kept)
  bool keep_aspect = true;
  std::array<double, 6> calibration{1, 0, 0, 0, 1, 0};  // pixel' = [a b c; d e f] * [x y 1]
  [[nodiscard]] Point2 map(Point2 normalised) const;
};

struct CalibrationTap {
  Point2 expected;  // pixels: where the target was drawn
  Point2 measured;  // pixels: where the uncalibrated mapping put the pen tip
};

struct CalibrationResult {
  std::array<double, 6> affine{};
  double rms_px = 0.0;  // residual of the taps after correction
  double max_px = 0.0;
};

// Error: fewer than 3 taps, or taps (nearly) collinear.
tl::expected<CalibrationResult, std::string> calibrate(std::span<const CalibrationTap> taps);

// Config file: { "target": {x, y, width, height}, "tablet_mm": [w, h], "keep_aspect": bool,
// "calibration": [a, b, c, d, e, f] }.
tl::expected<DisplayMapping, std::string> read_mapping(const std::string& path);
tl::expected<void, std::string> write_mapping(const DisplayMapping& mapping, const std::string& path);

}  // namespace tapeline::input
