// Loop closing (Song & Shimada 2009, §3.3, Fig. 6, Eqn. 3.4): the accepted curves, given in any order and
// direction, joined into one simple closed curve on the imaging plane — the loop the scissor cuts along.
//
// Steps: every ordered pair of curve ends gets a junction (where the two ends cross: the crossing nearest the
// ends; else the gap between them); the cycle through all curves with the least total gap is found (all orders
// and directions for up to eight curves, nearest ends greedily beyond); each junction is made: crossing ends are
// trimmed at the crossing (an end running on along the other curve, as two offsets of one feature overlapping at
// a corner, where the other begins), ends that touch are kept, ends within the gap tolerance are joined — exact curves
// (offsets, overlaps, lines, arcs, connections) stay exact: their last and first pieces are extended along
// themselves (a line along its line, an arc along its circle) to where they meet, or, where they do not meet
// nearby, bridged by a tangent biarc; free-form curves (splines, ellipses) are rotated by α about their other
// end and scaled (Eqn. 3.4; with both ends to move, the similarity that takes both ends to theirs). The result
// is checked for self-intersections.
// Supports: one closed curve (the loop as it is), one open curve whose ends meet, two or more curves, strokes
// drawn either way, crossings anywhere within max_trim_fraction of an end.
// Does not support: loops made of only some of the curves (a curve left over is an error: it dangles), curves
// that cross each other away from their ends (the loop would not be simple: refused, naming the point).
#pragma once

#include "tapeline/geometry/sketch/planar_curve.hpp"

#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tapeline::geometry {

struct LoopCurve {
  PlanarCurve curve;  // mm on the imaging plane
  bool exact = true;  // exact geometry (offset, overlap, primitive, connection) or free-form (may be rotated and
                      //   scaled to close a gap)
  std::string name;   // how messages name it: "curve 2 (stroke 3, offset 10.0 mm of feature 7)"
};

struct LoopClosingOptions {
  double gap_tolerance_mm = 10.0;  // ends farther apart than this do not join (the error names the gap), mm
  double max_trim_fraction = 0.4;  // a crossing trims at most this fraction of a curve's length from an end
  double max_extension_mm = 25.0;  // exact curves are extended along themselves by at most this to meet, mm
  double touch_mm = 1e-6;          // ends this close are one point (no join needed), mm
  double run_on_max_deg = 10.0;    // an end running on beside the other curve within this angle (and the gap
                                   //   tolerance) gives way where the other begins, degrees
  std::size_t exhaustive_max = 8;  // up to this many curves every order and direction is tried
};

enum class JunctionKind {
  touching,  // the ends met already
  trimmed,   // the ends crossed (or one ran on beside the other): trimmed where they meet (a run-on's small gap
             //   across is then bridged or moved, and counted in added_mm)
  extended,  // exact ends extended along themselves to where they meet
  bridged,   // exact ends joined by a tangent biarc (or a line segment where no biarc fits)
  moved,     // a free-form end moved onto the other (rotation and scale, Eqn. 3.4)
};
std::string_view to_string(JunctionKind kind);

struct Junction {
  std::size_t from = 0, to = 0;  // curve indices: from's tail meets to's head (in the loop's direction)
  JunctionKind kind = JunctionKind::touching;
  double gap_mm = 0.0;      // distance between the ends before joining (0 for a crossing), mm
  double trimmed_mm = 0.0;  // length cut from both ends together (crossings), mm
  double added_mm = 0.0;    // length added (extensions, bridges), mm
  glm::dvec2 point{0.0};    // where the loop passes from one curve to the next, mm
};

struct ClosedLoop {
  PlanarCurve curve;                // closed, simple, mm
  std::vector<std::size_t> order;   // the curves in loop order
  std::vector<bool> reversed;       // reversed[k]: order[k] runs against its own direction
  std::vector<Junction> junctions;  // junctions[k] between order[k] and order[k + 1] (the last closes the loop)
  double area_mm2 = 0.0;            // enclosed area
};

// Errors name the curves and say why: "gap of 12.3 mm between curve 2's end and curve 3's start (tolerance
// 10 mm)", "curve 4 dangles: ...", "the loop crosses itself at (u, v) (curve 1 and curve 3)", no curves.
tl::expected<ClosedLoop, std::string> close_loop(std::span<const LoopCurve> curves,
                                                 const LoopClosingOptions& options = {});

// Signed area of a closed curve (counter-clockwise positive), mm² — arcs exactly (their segments).
double signed_area(const PlanarCurve& closed);

// The first crossing of two non-adjacent pieces of a closed curve, if any (pieces sharing an end point do not
// count there).
std::optional<glm::dvec2> self_crossing(const PlanarCurve& closed, double touch_mm = 1e-6);

}  // namespace tapeline::geometry
