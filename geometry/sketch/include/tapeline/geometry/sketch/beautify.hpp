// Template beautification (Song & Shimada 2009, §3.2, first template type): a stroke on the imaging plane
// becomes a ranked list of exact candidates — line, circle / circular arc, ellipse / elliptic arc, a
// composite of lines and arcs split at corners (a rounded rectangle drawn in one go), and always the
// smoothed free-form B-spline as the fallback.
//
// Supports: open and closed strokes, strokes that overshoot their start when closing (trimmed), short
// hooks at the stroke ends (dropped from composites), corners and smooth (tangent) joins between
// segments: a line–arc–line with both joins smooth becomes an exact fillet, any other smooth join with a
// line makes the arc tangent to it, an arc smoothly following an arc is made tangent to it.
// Constrained candidates (offsets, overlaps, connections: sketch.hpp makes them against the sketch's curves) join
// the list through the `extra` argument and are scored by the same rules (their complexity is given).
// Does not support (yet): multi-stroke shapes, tangency on both ends of an arc between two arcs, closing
// tangency of a closed composite (its last join is a corner or the drawn position).
//
// Ranking (lower score first), all terms dimensionless, `size` = the stroke's bounding-box diagonal:
//   score = error_weight * rms / size          (fit error relative to size)
//         + segment_penalty * segments         (simplicity: every primitive is one segment)
//         + kind penalty                       (circle, ellipse, arc-in-composite, free-form)
//         + uncovered_weight * uncovered       (fraction of the candidate's length far from the stroke:
//                                               a full circle for a half-drawn arc pays for the other half)
//         + max_deviation_weight * excess      (max deviation / size beyond corner_max_deviation_fraction)
// A fillet (an arc tangent to a line on both sides) is a rounded corner: it pays fillet_penalty instead of
// a segment's.
// so a near-circular ellipse ranks the circle first, and a wiggle no primitive explains ranks the
// free-form first. One rule on top of the scores: when the best candidate is an ellipse (elliptic arc),
// its circle (arc) follows it directly if it scores within `relative_window` — the next click offers the
// simpler reading of the same shape.
#pragma once

#include "tapeline/geometry/sketch/planar_curve.hpp"
#include "tapeline/geometry/sketch/primitive_fit.hpp"
#include "tapeline/geometry/sketch/stroke.hpp"

#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tapeline::geometry {

enum class CandidateKind { line, circle, arc, ellipse, elliptic_arc, composite, freeform, offset, overlap, connection };
std::string_view to_string(CandidateKind kind);

enum class Join {
  corner,   // the segments meet at an angle (line–line: at the lines' intersection)
  tangent,  // G1: the drawing was smooth here and the segments share a tangent
};

struct CandidateParam {
  std::string name;  // with its unit: "radius_mm", "sweep_deg", ...
  double value = 0.0;
};

// What a constrained candidate refers to: a feature curve (its id in the curves file) or an accepted curve (the
// index of the stroke it was drawn with).
struct CurveRef {
  enum class Kind { none, feature, stroke } kind = Kind::none;
  int id = -1;
  [[nodiscard]] std::string name() const;  // "feature 7", "stroke 2", "" for none
};

// Where a connection meets a curve (tangent_connection.hpp's Joint, by reference).
struct JointRef {
  CurveRef curve;
  double s_mm = 0.0;        // arc length of the joint on that curve, mm
  bool along_curve = true;  // the connection runs along the curve's own direction there
  bool at_start = true;     // the joint is at the connection's start (else at its end)
  double angle_deg = 0.0;   // measured joint angle, degrees
};

struct Candidate {
  CandidateKind kind = CandidateKind::freeform;
  std::string label;   // for people: "circle R 42.0 mm", "line 120.3 mm", ...
  double score = 0.0;  // lower is better (see the file comment), dimensionless
  FitQuality quality;  // the prepared stroke against this candidate (mm)
  bool closed = false;
  std::vector<CandidateParam> params;  // exact geometry, mm and degrees
  std::vector<Candidate> segments;     // composite only: lines and arcs in drawing order
  std::vector<Join> joins;             // composite only: joins[i] is between segments[i] and [i+1]
                                       // (closed: the last one is between the last and the first)
  std::vector<glm::dvec2> points;      // the beautified curve, sampled, mm (closed: first point repeated)
  std::optional<BSpline> spline;       // free-form only
  std::optional<PlanarCurve> exact;    // offset, overlap, connection: the exact geometry (lines and arcs), mm
  CurveRef target;                     // offset, overlap: the curve it is constrained to
  std::vector<JointRef> joints;        // connection: its joints (one or two)
  std::vector<CurveRef> alternatives;  // offset, overlap: other curves whose offset is this same curve
  [[nodiscard]] double param(std::string_view name) const;  // NaN when absent
};

// The ranked list a stroke-button click works on. `beautify` returns it with current == 0 (the first
// click shows the best candidate); each further click calls cycle_next, which wraps from the last
// candidate back to the first; cycle_prev goes the other way. Both return the newly selected candidate.
struct CandidateList {
  std::vector<Candidate> candidates;  // best first, never empty on success
  std::size_t current = 0;
  [[nodiscard]] const Candidate& selected() const { return candidates.at(current); }
};
const Candidate& cycle_next(CandidateList& list);
const Candidate& cycle_prev(CandidateList& list);

struct BeautifyOptions {
  ResampleOptions resample{};                         // preparation: even spacing (0.1 mm)
  SmoothOptions smooth{};                             // preparation: Savitzky–Golay (pinned at corners and ends)
  double smooth_window_fraction = 0.01;               // the smoothing window is at least this fraction of size
  std::size_t prepared_max_points = 4096;             // strokes longer than this many re-sampling spacings (410 mm
                                                      // at 0.1 mm) are prepared more coarsely: every fit below uses
                                                      // far fewer points, and the working set stays small
  std::size_t fit_points = 256;                       // fits use at most this many evenly spaced prepared points
  std::size_t piece_fit_points = 96;                  // each piece of a composite is fitted to at most this many
  std::size_t freeform_fit_points = 128;              // the free-form B-spline approximates this many
  std::size_t ellipse_fit_points = 64;                // the ellipse's geometric refinement uses at most this many
  int ellipse_iterations = 12;                        // and at most this many Levenberg–Marquardt steps
  std::size_t scoring_points = 96;                    // candidates are scored against this many prepared points
  double segmentation_spacing_fraction = 1.0 / 40.0;  // corner search spacing, fraction of size (ShortStraw)
  std::size_t segmentation_max_points = 120;          // corner search uses at most this many points
  std::size_t max_segments = 12;                      // composites have at most this many segments
  double split_gain = 0.016;                          // splitting must lower the RMS² by this², fraction of size
  double arc_gain = 0.005;                            // an arc must lower its piece's RMS² by this² over a line
  double arc_max_radius_fraction = 8.0;               // ... and its radius is below this many sizes
  double hook_fraction = 0.12;                        // an end segment shorter than this fraction of the stroke
  double hook_min_turn_deg = 50.0;                    //   that turns at least this much is a hook, and dropped
  bool closed_hooks = true;                           //   (closed strokes too: an end piece of their polygon)
  double closed_sweep_turns = 0.84;                   // a circle/ellipse fit sweeping this many turns is closed
  double closed_gap_fraction = 0.12;                  // end gap below this fraction of size: a closed stroke
  double smooth_join_deg = 45.0;                      // tangent directions closer than this join tangentially
  double coverage_tolerance_fraction = 0.03;          // "on the curve" distance, fraction of size
  double error_weight = 3.0;                          // score per unit of rms / size
  double segment_penalty = 0.02;                      // score per segment
  double arc_segment_penalty = 0.012;                 // extra score per arc segment in a composite
  double circle_penalty = 0.004;                      // extra score of a circle/arc over a line
  double ellipse_penalty = 0.02;                      // extra score of an ellipse over a circle's
  double shallow_arc_deg = 60.0;                      // arcs sweeping less than this read as lines drawn with a sag:
  double shallow_arc_penalty = 0.08;                  //   they pay up to this much extra,
  double shallow_arc_full_deg = 40.0;                 //   all of it up to this sweep, then linearly less (90% of
                                                      //   the tuning subjects' polygon sides bow less than 41°:
                                                      //   `stroke_metrics sides`)
  double composite_shallow_weight = 0.0;              // arcs inside composites pay this share of the shallow penalty
  double flat_ellipse_ratio = 0.3;                    // ellipses flatter than this axis ratio b/a
  double flat_ellipse_penalty = 0.03;                 //   pay this much extra
  double weak_corner_deg = 35.0;                      // a line–line corner turning less than this is not one the
                                                      //   drawer meant (every corner of the tuning subjects'
                                                      //   polygons turned >= 39° when this was set, >= 54° as
                                                      //   read now: `stroke_metrics corners`);
  double weak_corner_penalty = 0.04;                  //   it pays this, two segments' worth, so that a bent line
                                                      //   never wins on simplicity against the straight one
  double freeform_penalty = 0.1;                      // score of the free-form fallback (plus its own error)
  double uncovered_weight = 0.15;                     // score per unit fraction of candidate length not drawn
  double uncovered_tolerance_fraction = 0.08;         // "drawn" = within this fraction of size of the stroke
  double alternative_penalty = 0.016;                 // the closed reading of an open stroke, or vice versa
  bool simplified_polygon = true;                     // also offer the best lines-only split without its weak
                                                      //   corners (those turning < weak_corner_deg),
  double simplified_polygon_penalty = 0.016;          //   as a second reading: it pays this much extra
  double duplicate_tolerance_fraction = 0.03;         // composites whose pieces all end within this fraction of
                                                      //   size of each other's are one candidate (the better)
  bool polygon = true;                                // also offer the best lines-only split (closed strokes; open
                                                      //   ones where it has no more pieces than the best
                                                      //   line-and-arc split: more is a curve drawn in lines),
  double polygon_penalty = 0.016;                     //   as a second reading: it pays this much extra
  double corner_max_deviation_fraction = 0.025;       // a composite that strays further than this (fraction of
                                                      //   size) from the drawing is also offered finer
  double max_deviation_weight = 0.0;                  // score per unit of (max deviation / size) beyond that
  double fillet_penalty = 0.003;                      // score of a fillet (an arc tangent to lines on both sides):
                                                      //   a rounded corner, cheaper than a side
  double fillet_min_fraction = 0.012;                 // a corner the drawing cuts by more than this (fraction of size)
                                                      //   gets a fillet in the rounded reading of a composite
  double relative_window = 0.2;                       // a best ellipse's circle comes second if it scores within this
  double closed_freeform_penalty = 0.03;       // ... plus this when the stroke closes (a loop is rarely free-form)
  double loop_max_turns = 1.5;                 //   or turns round (signed) by closed_sweep_turns up to this
  double freeform_control_penalty = 0.0005;    // ... plus this much per B-spline control point
  double freeform_tolerance_fraction = 0.004;  // B-spline deviation tolerance, fraction of size,
  double freeform_jitter_factor = 3.0;         //   or this many times the RMS jitter smoothing removed
  std::size_t curve_samples = 128;             // samples per primitive in Candidate::points
};

// A candidate made elsewhere (constrained readings), with the simplicity penalty of its kind: it is scored against
// the drawing like the template candidates (fit error, uncovered length) and ranked among them.
struct ExtraCandidate {
  Candidate candidate;                     // kind, label, params, points (sampled, mm) and exact geometry filled
  double complexity = 0.0;                 // score added for its kind, dimensionless (cf. segment_penalty)
  std::vector<glm::dvec2> scoring_points;  // when not empty, the fit to the drawing is measured against these
                                           //   instead of the candidate's points (an overlap: against the curve
                                           //   the stroke followed, its offset at the measured distance — a stroke
                                           //   within T_o of a feature means the feature), mm
};

// Input: a stroke (check_stroke must pass, else the error says why). Output: candidates best first.
tl::expected<CandidateList, std::string> beautify(const Stroke& stroke, const BeautifyOptions& options = {},
                                                  std::span<const ExtraCandidate> extra = {});

}  // namespace tapeline::geometry
