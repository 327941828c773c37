// Tangent connections (Song & Shimada 2009, §3.2, Fig. 3c): a stroke drawn between two curves becomes a smooth
// curve that follows the stroke and meets each curve with the curve's own tangent (G1), and biarcs, the exact
// tangent pieces the connection and the loop closing are made of.
//
// The connection, in steps: the joints (the feet of the stroke's end points on the curves they lie near, the
// curves' tangents there, turned the way the stroke runs); the stroke smoothed and sampled every knot_spacing_mm
// with its direction there; consecutive (point, direction) pairs joined by biarcs, the first leaving the start
// joint along its tangent, the last arriving at the end joint along its tangent. The result is a chain of
// circular arcs (and lines) that is G1 everywhere and exactly tangent at the joints (to rounding), and exact
// under offset_curve like every planar curve.
// Supports: joints on both ends or on one (the other end free: it ends where the stroke ends, along it), joints
// on open and closed curves, strokes drawn either way. Does not support: joints in the middle of a stroke, a
// connection that must also be curvature-continuous (G2), strokes that double back on themselves.
#pragma once

#include "tapeline/geometry/sketch/offset_candidates.hpp"
#include "tapeline/geometry/sketch/planar_curve.hpp"

#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tapeline::geometry {

// The biarc from p0 leaving along t0 to p1 arriving along t1 (unit tangents, mm): two circular arcs (or lines
// where an arc would be straight) meeting tangentially, the equal-distance construction. Errors: coincident
// points, tangents that admit no biarc (t0 and t1 both pointing back along p1 - p0).
tl::expected<PlanarCurve, std::string> biarc(glm::dvec2 p0, glm::dvec2 t0, glm::dvec2 p1, glm::dvec2 t1);

// Where a connection meets a curve.
struct Joint {
  std::size_t curve = 0;    // index into the curves given
  double s = 0.0;           // arc length of the joint on that curve, mm
  glm::dvec2 point{0.0};    // the joint, mm
  glm::dvec2 tangent{0.0};  // the connection's unit tangent there (the curve's, or its reverse)
  bool along_curve = true;  // the connection's tangent is the curve's own direction (false: reversed)
  double gap_mm = 0.0;      // how far the stroke's end was from the joint, mm
};

struct ConnectionOptions {
  double joint_tolerance_mm = 8.0;  // a stroke end this near a curve connects to it, mm
  double knot_spacing_mm = 12.0;    // the stroke is followed through a point every this along it, mm
  std::size_t max_knots = 24;       // at most this many interior points (long strokes: wider spacing)
  double smooth_window_mm = 8.0;    // the stroke is smoothed over this window before sampling, mm
  double end_margin_mm = 6.0;       // interior points keep this far (along the stroke) from its ends, so the
                                    //   first biarc has room to turn from the curve's tangent to the stroke's, mm
};

struct Connection {
  PlanarCurve curve;                // from the stroke's start to its end, G1, mm
  std::optional<Joint> start, end;  // the joints (at least one)
  double start_angle_deg = 0.0;     // angle between the connection's and the curve's tangent at each joint
  double end_angle_deg = 0.0;       //   (measured on the result; 0 up to rounding)
  double max_deviation_mm = 0.0;    // largest distance of a stroke sample from the connection, mm
  double rms_deviation_mm = 0.0;    // mm
};

// The connection of `stroke` (mm, drawing order) to the curves its ends lie near (within joint_tolerance_mm;
// the nearest curve at each end). Errors: fewer than two distinct points, no curve near either end, joints that
// admit no biarc (the stroke leaves a curve against its own drawing direction).
tl::expected<Connection, std::string> tangent_connection(std::span<const glm::dvec2> stroke,
                                                         std::span<const PlanarCurve> curves,
                                                         const ConnectionOptions& options = {});
// The same with more curves in their nearest-point indices (built once for many strokes): joints on `curves`
// are numbered 0.., on indexed->curves() from curves.size() on.
tl::expected<Connection, std::string> tangent_connection(std::span<const glm::dvec2> stroke,
                                                         std::span<const PlanarCurve> curves,
                                                         const OffsetTargets* indexed,
                                                         const ConnectionOptions& options = {});

// The part of a connected curve that the loop keeps at a joint: the part the connection continues smoothly
// (a joint at the connection's start keeps what arrives at it, at its end what leaves it), in the curve's own
// direction. `at_start`: the joint is at the connection's start.
PlanarCurve trim_at_joint(const PlanarCurve& curve, const Joint& joint, bool at_start);

// Angle between two directions, degrees (0..180).
double angle_deg(glm::dvec2 a, glm::dvec2 b);

}  // namespace tapeline::geometry
