// Exact offsets of planar curves (see planar_curve.hpp). Steps: the raw offset (each piece's parallel, round
// joins at convex corners), split where it crosses the boundary of the curve's neighbourhood (itself, or the
// caps about piece ends), parts closer than the distance cut away, the rest chained by end points. A uniform
// grid over piece boxes keeps the crossing and distance searches near linear.
#include "tapeline/geometry/sketch/planar_curve.hpp"

#include "piece_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <unordered_map>

namespace tapeline::geometry {

namespace {

constexpr double kPi = std::numbers::pi;
// Tangents whose cross product is under this are one direction (a smooth join: no round join needed).
constexpr double kSmoothCross = 1e-12;
// The crossing search's grid cell, in mean piece lengths (at most the distance).
constexpr double kCrossingCellPieces = 4.0;

using sketch_steps::carrier_crossings;
using sketch_steps::cross2;
using sketch_steps::left_normal;
using sketch_steps::parameter_on;

// The parallel of one piece at signed distance d to its left; nothing when an arc would shrink to a point.
bool offset_piece(const CurvePiece& p, double d, CurvePiece& out) {
  if (!p.arc) {
    const glm::dvec2 n = d * left_normal(p.tangent(0.0));
    out = CurvePiece::line(p.a + n, p.b + n);
    return true;
  }
  // The left normal of a counter-clockwise arc points at its centre.
  const double r = p.radius - (p.sweep >= 0 ? d : -d);
  if (!(r > 0)) return false;
  out = CurvePiece::arc_of(p.center, r, p.start, p.sweep);
  return true;
}

// The round join about the point two pieces share, on the side of signed distance d, where the corner is convex
// towards it (the parallels leave a gap there); none where it is concave (they cross) or smooth.
std::optional<CurvePiece> join_arc(const CurvePiece& before, const CurvePiece& after, double d) {
  const glm::dvec2 t1 = before.tangent(before.length()), t2 = after.tangent(0.0);
  const double turn = cross2(t1, t2);
  if (std::abs(turn) <= kSmoothCross && glm::dot(t1, t2) > 0) return std::nullopt;  // smooth: the parallels meet
  if (turn * d > 0) return std::nullopt;                                            // concave towards d
  const glm::dvec2 n1 = left_normal(t1), n2 = left_normal(t2);
  const glm::dvec2 from = (d > 0 ? 1.0 : -1.0) * n1;
  const double sweep = std::atan2(cross2(n1, n2), glm::dot(n1, n2));
  return CurvePiece::arc_of(before.b, std::abs(d), std::atan2(from.y, from.x), sweep);
}

// 1. Raw offset: the parallels in order, a round join about the shared point where the corner is convex
// towards the offset side (the parallels leave a gap there); at concave corners they cross instead.
bool in_window(const CurvePiece& p, const OffsetOptions& o, double margin) {
  if (o.window_lo.x > o.window_hi.x || o.window_lo.y > o.window_hi.y) return true;
  const auto [lo, hi] = p.bounds();
  return hi.x >= o.window_lo.x - margin && lo.x <= o.window_hi.x + margin && hi.y >= o.window_lo.y - margin &&
         lo.y <= o.window_hi.y + margin;
}

// The raw offset's pieces, each with the curve piece it comes from (a join: the piece after the corner).
struct RawOffset {
  std::vector<CurvePiece> pieces;
  std::vector<uint32_t> source;  // index into the curve's pieces
};

RawOffset raw_offset(const PlanarCurve& c, double d, const OffsetOptions& opt) {
  RawOffset out;
  auto& raw = out.pieces;
  const std::size_t n = c.pieces.size();
  bool have_prev = false;
  auto join = [&](const CurvePiece& before, const CurvePiece& after, std::size_t at) {
    if (auto j = join_arc(before, after, d)) {
      raw.push_back(*j);
      out.source.push_back(uint32_t(at));
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    CurvePiece o;
    if (!in_window(c.pieces[i], opt, 0.0) || !offset_piece(c.pieces[i], d, o)) {
      have_prev = false;
      continue;
    }
    if (i > 0 && have_prev) join(c.pieces[i - 1], c.pieces[i], i);
    raw.push_back(o);
    out.source.push_back(uint32_t(i));
    have_prev = true;
  }
  if (c.closed && n > 1) {
    CurvePiece first, last;
    if (in_window(c.pieces.front(), opt, 0.0) && in_window(c.pieces.back(), opt, 0.0) &&
        offset_piece(c.pieces.front(), d, first) && offset_piece(c.pieces.back(), d, last))
      join(c.pieces.back(), c.pieces.front(), 0);
  }
  return out;
}

// A uniform grid over piece boxes that reports each piece once per visit.
class PieceGrid {
 public:
  PieceGrid(const std::vector<CurvePiece>& pieces, double cell) : m_pieces(pieces) {
    m_boxes.reserve(pieces.size());
    for (const auto& p : pieces) m_boxes.push_back(p.bounds());
    m_grid = BoxGrid(m_boxes, std::max(cell, 1e-9));
  }
  // Piece i's bounding box (lo, hi), mm.
  [[nodiscard]] const std::pair<glm::dvec2, glm::dvec2>& box(std::size_t i) const { return m_boxes[i]; }
  // Calls f(index) once for each piece listed in a cell meeting [lo, hi] (in no particular order).
  template <typename F>
  void visit(glm::dvec2 lo, glm::dvec2 hi, F&& f) const {
    m_stamp.resize(m_pieces.size(), 0);
    ++m_round;
    m_grid.visit(lo, hi, [&](uint32_t i) {
      if (m_stamp[i] == m_round) return;
      m_stamp[i] = m_round;
      f(i);
    });
  }

 private:
  const std::vector<CurvePiece>& m_pieces;
  std::vector<std::pair<glm::dvec2, glm::dvec2>> m_boxes;
  BoxGrid m_grid;
  mutable std::vector<uint32_t> m_stamp;
  mutable uint32_t m_round = 0;
};

// The boundary of the curve's |d|-neighbourhood, or a superset of it (the neighbourhood is the union of the
// pieces' stadiums): each piece's parallels on both sides; about every vertex, the part of its circle of radius
// |d| outside both pieces' strips — the round join on the side the corner is convex towards (a point of the
// circle elsewhere is nearer than |d| to one of the two pieces); full circles about an open curve's ends and
// about the ends of arcs tighter than |d|. Where the raw offset leaves or enters the neighbourhood it crosses one of
// these (another piece's parallel: a self-crossing; a circle: the cap of an open curve's end, a piece whose own
// parallel vanished, a short piece's end), so splitting the raw offset there leaves parts wholly inside or
// wholly on the boundary.
std::vector<CurvePiece> neighbourhood_boundary(const PlanarCurve& c, double d, const OffsetOptions& opt) {
  const double r = std::abs(d);
  std::vector<CurvePiece> out;
  const std::size_t n = c.pieces.size();
  for (std::size_t i = 0; i < n; ++i) {
    const CurvePiece& p = c.pieces[i];
    if (!in_window(p, opt, 2.0 * r)) continue;  // (its boundary cannot reach the window's offsets)
    CurvePiece o;
    if (offset_piece(p, r, o)) out.push_back(o);
    const bool inner = offset_piece(p, -r, o);
    if (inner) out.push_back(o);
    if (p.arc && p.radius <= r) {
      // An arc tighter than the distance: its stadium's inner side is bounded by its end circles.
      out.push_back(CurvePiece::arc_of(p.a, r, 0.0, 2 * kPi));
      out.push_back(CurvePiece::arc_of(p.b, r, 0.0, 2 * kPi));
    }
    // The circle about the vertex where p meets the next piece shows only in the wedge outside both pieces: the
    // join arc on the side the corner is convex towards (none where they meet smoothly).
    if (i + 1 < n || c.closed) {
      const CurvePiece& q = c.pieces[(i + 1) % n];
      for (const double side : {r, -r})
        if (auto j = join_arc(p, q, side)) out.push_back(*j);
    }
  }
  if (!c.closed) {
    out.push_back(CurvePiece::arc_of(c.pieces.front().a, r, 0.0, 2 * kPi));
    out.push_back(CurvePiece::arc_of(c.pieces.back().b, r, 0.0, 2 * kPi));
  }
  return out;
}

// 2. Every raw piece's crossings with the neighbourhood's boundary, as arc-length parameters strictly inside
// it.
std::vector<std::vector<double>> crossings(const std::vector<CurvePiece>& raw, const std::vector<CurvePiece>& boundary,
                                           double cell, double eps) {
  std::vector<std::vector<double>> cuts(raw.size());
  const PieceGrid grid(boundary, cell);
  // A crossing (or an end point taken as one) lies in both pieces' boxes, to rounding and eps: pairs whose boxes
  // are farther apart than this have none (the grid lists pieces by cell, not by box).
  const double margin = 2.0 * eps + 1e-9;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const auto box = raw[i].bounds();  // (not a structured binding: a lambda below reads it)
    const glm::dvec2 lo = box.first, hi = box.second;
    const double length = raw[i].length();
    grid.visit(lo, hi, [&](uint32_t j) {
      const auto& [blo, bhi] = grid.box(j);
      if (blo.x > hi.x + margin || bhi.x < lo.x - margin || blo.y > hi.y + margin || bhi.y < lo.y - margin) return;
      for (const glm::dvec2 x : carrier_crossings(raw[i], boundary[j])) {
        double si = 0, sj = 0;
        if (!parameter_on(raw[i], x, si) || !parameter_on(boundary[j], x, sj)) continue;
        if (si > eps && si < length - eps) cuts[i].push_back(si);
      }
      // A boundary piece's end on the raw piece cuts it too. Where a parallel meets the circle about a piece's end,
      // the two are tangent, and a raw piece on that circle (the round join about a vertex the curve passes twice,
      // its own start) meets the parallel there in a double root that rounding loses; a boundary piece on the
      // same line or circle (integer pen coordinates give exactly collinear pieces and repeated vertices) has no
      // crossing with it at all, but the neighbourhood may begin or end where that piece ends.
      for (const glm::dvec2 q : {boundary[j].a, boundary[j].b}) {
        if (q.x < lo.x - eps || q.x > hi.x + eps || q.y < lo.y - eps || q.y > hi.y + eps) continue;  // (cheap first)
        const auto on = raw[i].closest(q);
        if (on.distance <= eps && on.s > eps && on.s < length - eps) cuts[i].push_back(on.s);
      }
    });
  }
  for (auto& c : cuts) std::sort(c.begin(), c.end());
  return cuts;
}

// A part is first tested against the curve pieces this many places either side of the one it comes from: on a
// curve of many short pieces (a scan's, a noisy one) most of the raw offset lies inside the neighbourhood of a
// piece close by in the curve's order, found before the grid search (which decides everything else).
constexpr std::size_t kNeighbourPieces = 8;

// 3. The raw pieces split at their crossings, keeping the parts no closer to the curve than |d|.
std::vector<CurvePiece> valid_parts(const RawOffset& raw_parts, const std::vector<std::vector<double>>& cuts,
                                    const PlanarCurve& curve, double d, const OffsetOptions& o, double cell) {
  const auto& raw = raw_parts.pieces;
  const double dist = std::abs(d);
  // Only the pieces near the window can come within the distance of the raw offset made there.
  std::vector<CurvePiece> near;
  std::vector<int32_t> near_at(curve.pieces.size(), -1);  // a curve piece's place in `near` (-1: not there)
  for (std::size_t i = 0; i < curve.pieces.size(); ++i)
    if (in_window(curve.pieces[i], o, 2.0 * dist + o.coincide_mm)) {
      near_at[i] = int32_t(near.size());
      near.push_back(curve.pieces[i]);
    }
  const PieceGrid original(near, cell);
  const std::size_t n = curve.pieces.size();
  auto far_enough = [&](glm::dvec2 q, std::size_t source) {
    bool ok = true;
    const glm::dvec2 r(dist);
    const double limit = dist - o.keep_tolerance_mm;
    // The pieces about its source first (the same test as below: only the order differs).
    const auto reach = std::ptrdiff_t(kNeighbourPieces), count = std::ptrdiff_t(n);
    for (std::ptrdiff_t j = std::ptrdiff_t(source) - reach; j <= std::ptrdiff_t(source) + reach; ++j) {
      if (!curve.closed && (j < 0 || j >= count)) continue;
      const int32_t at = near_at[std::size_t((j % count + count) % count)];
      if (at < 0) continue;
      const auto& box = original.box(std::size_t(at));
      if (sketch_steps::box_gap2(box.first, box.second, q, q) >= sketch_steps::sq(limit)) continue;
      if (near[std::size_t(at)].closest(q).distance < limit) return false;
    }
    original.visit(q - r, q + r, [&](uint32_t k) {
      if (!ok) return;
      // A piece whose box lies at least the limit away cannot be nearer (the exact test is the cost here).
      const auto& box = original.box(k);
      if (sketch_steps::box_gap2(box.first, box.second, q, q) >= sketch_steps::sq(limit)) return;
      if (near[k].closest(q).distance < limit) ok = false;
    });
    return ok;
  };
  std::vector<CurvePiece> kept;
  std::vector<double> s;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    s.assign(1, 0.0);
    s.insert(s.end(), cuts[i].begin(), cuts[i].end());
    s.push_back(raw[i].length());
    for (std::size_t k = 0; k + 1 < s.size(); ++k) {
      if (s[k + 1] - s[k] <= o.coincide_mm) continue;
      const CurvePiece part = raw[i].part(s[k], s[k + 1]);
      if (far_enough(part.point(0.5 * part.length()), raw_parts.source[i])) kept.push_back(part);
    }
  }
  return kept;
}

// 4. Kept parts chained where one ends at another's start (by end points, not by their order: a loop of the
// offset can be made of parts far apart in the curve's order, around a narrow notch). Chains start at parts no
// other part leads into, in the curve's order; what is left are loops.
std::vector<PlanarCurve> chain(std::vector<CurvePiece> kept, double eps) {
  const double cell = std::max(eps, 1e-12) * 4.0;
  auto key = [&](glm::dvec2 p, int dx, int dy) {
    return (int64_t(std::floor(p.x / cell)) + dx) * 73856093 ^ (int64_t(std::floor(p.y / cell)) + dy) * 19349663;
  };
  std::unordered_map<int64_t, std::vector<uint32_t>> starts;
  starts.reserve(2 * kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) starts[key(kept[i].a, 0, 0)].push_back(uint32_t(i));
  std::vector<char> used(kept.size(), 0), has_pred(kept.size(), 0);
  // The unused part starting where p is (none: -1), nearest first.
  auto next_at = [&](glm::dvec2 p, bool mark_pred) -> int64_t {
    int64_t best = -1;
    double best_d = eps;
    // A start within eps of p lies in p's cell or, where p is within eps (a quarter cell) of an edge, beyond it.
    const double fx = p.x / cell - std::floor(p.x / cell), fy = p.y / cell - std::floor(p.y / cell);
    const int x0 = fx < 0.25 ? -1 : 0, x1 = fx > 0.75 ? 1 : 0, y0 = fy < 0.25 ? -1 : 0, y1 = fy > 0.75 ? 1 : 0;
    for (int dx = x0; dx <= x1; ++dx)
      for (int dy = y0; dy <= y1; ++dy) {
        const auto it = starts.find(key(p, dx, dy));
        if (it == starts.end()) continue;
        for (const uint32_t k : it->second) {
          const double d = glm::length(kept[k].a - p);
          if (d > eps) continue;
          if (mark_pred) has_pred[k] = 1;
          if (!used[k] && d <= best_d) {
            best_d = d;
            best = k;
          }
        }
      }
    return best;
  };
  for (const auto& p : kept) next_at(p.b, true);
  std::vector<PlanarCurve> out;
  auto follow = [&](std::size_t first) {
    PlanarCurve c;
    for (int64_t k = int64_t(first); k >= 0 && !used[std::size_t(k)];) {
      used[std::size_t(k)] = 1;
      CurvePiece piece = kept[std::size_t(k)];
      if (!c.pieces.empty()) piece.a = c.pieces.back().b;  // one point, bit for bit
      c.pieces.push_back(piece);
      k = next_at(piece.b, false);
    }
    if (c.pieces.size() > 1 && glm::length(c.pieces.back().b - c.pieces.front().a) <= eps) {
      c.pieces.back().b = c.pieces.front().a;
      c.closed = true;
    }
    out.push_back(std::move(c));
  };
  for (std::size_t i = 0; i < kept.size(); ++i)
    if (!used[i] && !has_pred[i]) follow(i);
  for (std::size_t i = 0; i < kept.size(); ++i)
    if (!used[i]) follow(i);
  return out;
}

}  // namespace

tl::expected<std::vector<PlanarCurve>, std::string> offset_curve(const PlanarCurve& curve, double distance_mm,
                                                                 const OffsetOptions& options) {
  if (curve.pieces.empty()) return tl::unexpected(std::string("the curve to offset has no pieces"));
  if (!std::isfinite(distance_mm)) return tl::unexpected(std::string("the offset distance is not finite"));
  if (distance_mm == 0.0) return std::vector<PlanarCurve>{curve};
  const RawOffset raw = raw_offset(curve, distance_mm, options);
  if (raw.pieces.empty()) return std::vector<PlanarCurve>{};
  // Cells about the distance (the distance search's radius) but no finer than the pieces' mean length.
  // Cells: for the distance search about the distance (its radius), for the crossings a few pieces long (the
  // boundary's pieces are as short as the curve's), both no finer than the pieces' mean length.
  const double mean_piece = curve.length() / double(curve.pieces.size());
  const double cell = std::max(std::abs(distance_mm), mean_piece);
  const double crossing_cell = std::max(std::min(std::abs(distance_mm), kCrossingCellPieces * mean_piece), mean_piece);
  const auto cuts =
      crossings(raw.pieces, neighbourhood_boundary(curve, distance_mm, options), crossing_cell, options.coincide_mm);
  return chain(valid_parts(raw, cuts, curve, distance_mm, options, cell), options.coincide_mm);
}

}  // namespace tapeline::geometry
