// Exact planar curves on the imaging plane: chains of line segments and circular arcs (mm), and their exact
// offsets. The constrained candidates (offsets and overlaps of feature curves, issue 15) are made of them.
//
// Supports: open and closed chains; pieces of any length, a projected feature curve's ~1 mm polyline segments
// included; offsets on either side at any distance, towards the inside of tight corners and fillets too: the
// raw offset (each piece's parallel, round joins at convex corners) is split where it crosses the boundary of the
// curve's neighbourhood, every part closer than the distance to the curve is cut away and the rest is chained by
// end points, so the result has no loops, cusps or self-intersections and every point of it lies at the distance
// from the curve (to rounding).
// Does not support: elliptic or spline pieces (offset their polyline), caps at the ends of an open curve's
// offset (the offset of an open curve is its parallel, not the boundary of its neighbourhood), curves that cross
// themselves (the offset is exact, but it is not checked for simplicity there).
#pragma once

#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace tapeline::geometry {

// One exact piece: a line segment from a to b, or a circular arc (centre, radius, start angle, signed sweep;
// a and b its end points). Arc length s runs from a, in mm.
struct CurvePiece {
  bool arc = false;
  glm::dvec2 a{0.0}, b{0.0};  // end points, mm
  glm::dvec2 center{0.0};     // arc centre, mm
  double radius = 0.0;        // arc radius, mm
  double start = 0.0;         // arc: angle of a about the centre, rad
  double sweep = 0.0;         // arc: signed sweep, rad (+: counter-clockwise)

  static CurvePiece line(glm::dvec2 a, glm::dvec2 b);
  static CurvePiece arc_of(glm::dvec2 center, double radius, double start, double sweep);
  [[nodiscard]] double length() const;                        // mm
  [[nodiscard]] glm::dvec2 point(double s) const;             // s in [0, length()], mm
  [[nodiscard]] glm::dvec2 tangent(double s) const;           // unit, along the curve's direction
  [[nodiscard]] CurvePiece part(double s0, double s1) const;  // the piece between s0 <= s1, mm
  [[nodiscard]] CurvePiece reversed() const;
  // A box holding the piece (an arc: its end points and the extreme points of its circle it sweeps), mm: lo, hi.
  [[nodiscard]] std::pair<glm::dvec2, glm::dvec2> bounds() const;
  struct Closest {
    glm::dvec2 point{0.0};
    double s = 0.0;         // mm along the piece
    double distance = 0.0;  // mm
  };
  [[nodiscard]] Closest closest(glm::dvec2 p) const;
};

struct PlanarCurve {
  std::vector<CurvePiece> pieces;  // consecutive (pieces[i].b == pieces[i + 1].a; closed: last.b == first.a)
  bool closed = false;

  [[nodiscard]] double length() const;  // mm
  struct Closest {
    glm::dvec2 point{0.0};
    double s = 0.0;         // arc length from the start, mm
    double distance = 0.0;  // mm
    int side = 0;           // +1: p lies left of the curve's direction there, -1 right, 0 on it
    std::size_t piece = 0;
  };
  // Nearest point (brute force over the pieces: O(pieces)).
  [[nodiscard]] Closest closest(glm::dvec2 p) const;
  [[nodiscard]] glm::dvec2 point(double s) const;    // s clamped to [0, length()] (closed: wrapped), mm
  [[nodiscard]] glm::dvec2 tangent(double s) const;  // unit
  // Points every `spacing_mm` at most along the curve, both ends (closed: the start once) and every piece
  // end included.
  [[nodiscard]] std::vector<glm::dvec2> sample(double spacing_mm) const;
  // The curve as a polygon: every piece end, arcs subdivided so that no chord strays more than chord_tolerance_mm
  // from its arc (closed: the start once, not repeated).
  [[nodiscard]] std::vector<glm::dvec2> polygon(double chord_tolerance_mm) const;
  [[nodiscard]] PlanarCurve reversed() const;
  // The part between arc lengths s0 < s1 (closed curves: s1 may pass the end and wrap once), mm.
  [[nodiscard]] PlanarCurve trimmed(double s0, double s1) const;
};

// A polyline's exact curve: one line piece per segment (repeated points skipped; closed: the closing segment).
PlanarCurve polyline_curve(std::span<const glm::dvec2> points, bool closed);

// points (n × 2, mm) without the ones that lie within tolerance_mm of the segment between the points kept around
// them (Douglas-Peucker within each run that does not turn back): a straight run becomes two points. The result
// stays within tolerance_mm of the polyline and the polyline within tolerance_mm of it; the first and last points,
// and every point where the polyline turns back (consecutive segments at 90° or more), are kept.
std::vector<glm::dvec2> drop_collinear_points(std::span<const glm::dvec2> points, double tolerance_mm);

struct OffsetOptions {
  double coincide_mm = 1e-6;  // end points this close are one point (chaining; crossings this near a
                              //   piece end are that end), mm
  // Only the offset of the pieces meeting this box (mm) is made, still trimmed against the whole curve (exact
  // wherever it is made); an empty box (lo > hi, the default) means the whole curve.
  glm::dvec2 window_lo{1.0}, window_hi{0.0};
  double keep_tolerance_mm = 1e-7;  // a part of the raw offset is kept when it is no closer to the curve than
                                    //   the distance less this, mm (rounding of the intersections; the parts
                                    //   cut away are closer by much more)
};

// The exact offset of `curve` by `distance_mm` to its left (negative: to its right): the parallel of each
// piece (lines stay lines, arcs concentric arcs, arcs that would shrink to nothing dropped), round joins at the
// corners convex towards that side, trimmed where it crosses itself, parts closer than |distance| cut away.
// Usually one curve; several where the curve is too tight for the distance to pass (a channel narrower than
// twice the distance), in the curve's order. Empty when nothing is left (an offset inside a small circle).
// Errors: a curve with no pieces, a non-finite distance.
tl::expected<std::vector<PlanarCurve>, std::string> offset_curve(const PlanarCurve& curve, double distance_mm,
                                                                 const OffsetOptions& options = {});

}  // namespace tapeline::geometry

namespace tapeline::geometry {

// A uniform grid over boxes, dense over their extent (cells in one array: no hashing on the query path), for the
// piece searches of offsets and nearest points. The cell grows where the extent would need more than max_cells.
class BoxGrid {
 public:
  BoxGrid() = default;
  BoxGrid(std::span<const std::pair<glm::dvec2, glm::dvec2>> boxes, double cell_mm, std::size_t max_cells = 1u << 22);
  // Calls f(index) for every box listed in a cell that meets lo..hi (a box spanning several cells: once per cell).
  template <typename F>
  void visit(glm::dvec2 lo, glm::dvec2 hi, F&& f) const {
    if (m_nx == 0 || hi.x < m_lo.x || hi.y < m_lo.y || lo.x > m_hi.x || lo.y > m_hi.y) return;
    const int x0 = cx(lo.x), x1 = cx(hi.x), y0 = cy(lo.y), y1 = cy(hi.y);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const std::size_t c = std::size_t(y) * std::size_t(m_nx) + std::size_t(x);
        for (uint32_t k = m_start[c]; k < m_start[c + 1]; ++k) f(m_items[k]);
      }
  }
  [[nodiscard]] double cell() const { return m_cell; }

 private:
  // Cell column/row of a coordinate, clamped to the grid.
  [[nodiscard]] int cx(double x) const { return clamp_cell((x - m_lo.x) / m_cell, m_nx); }
  [[nodiscard]] int cy(double y) const { return clamp_cell((y - m_lo.y) / m_cell, m_ny); }
  static int clamp_cell(double t, int n) { return int(std::clamp(std::floor(t), 0.0, double(n - 1))); }
  glm::dvec2 m_lo{0.0}, m_hi{0.0};
  double m_cell = 1.0;
  int m_nx = 0, m_ny = 0;
  std::vector<uint32_t> m_start, m_items;  // CSR: the items of cell c are m_items[m_start[c] .. m_start[c + 1])
};

// Nearest points of one curve, for many queries: a uniform grid over its pieces' boxes (arcs: their circle's).
// Keeps a reference to the curve: it must outlive the index.
class PlanarCurveIndex {
 public:
  // cell_mm: the grid's cell; 0 = four times the mean piece length.
  explicit PlanarCurveIndex(const PlanarCurve& curve, double cell_mm = 0.0);
  // The nearest point of the curve within radius_mm of p, if any (side as in PlanarCurve::closest). near_piece: a
  // piece the answer is probably near (a neighbouring query's foot): it and its neighbours along the curve are
  // measured first, so the grid search starts from their distance. Any value gives the same answer; a good one
  // makes the search test few pieces.
  [[nodiscard]] std::optional<PlanarCurve::Closest> closest(glm::dvec2 p, double radius_mm,
                                                            std::size_t near_piece = kNoPiece) const;
  static constexpr std::size_t kNoPiece = std::size_t(-1);
  // The curve's unit tangent at a point closest() returned.
  [[nodiscard]] glm::dvec2 tangent(const PlanarCurve::Closest& at) const;

 private:
  const PlanarCurve& m_curve;
  std::vector<double> m_start;  // arc length at each piece's start, mm
  double m_cell = 1.0;
  std::vector<std::pair<glm::dvec2, glm::dvec2>> m_boxes;  // of the pieces
  BoxGrid m_grid;                                          // cells of m_cell
  BoxGrid m_coarse;  // cells of kCoarseCells * m_cell, for searches reaching far (fewer cells to walk)
};

}  // namespace tapeline::geometry
