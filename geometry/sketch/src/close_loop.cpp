// Loop closing (see close_loop.hpp). Steps: plan a junction for every ordered pair of oriented curve ends, find
// the cycle of least total gap, trim the crossing ends, join the gaps (extend, bridge or move), assemble, check.
#include "tapeline/geometry/sketch/close_loop.hpp"

#include "tapeline/geometry/core/format.hpp"
#include "tapeline/geometry/sketch/tangent_connection.hpp"

#include "piece_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

namespace tapeline::geometry {

namespace {

using sketch_steps::carrier_crossings;
using sketch_steps::cross2;
using sketch_steps::piece_crossings;
constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Among cycles with the same gaps, the one trimming less wins: trimmed length counts this much per mm.
constexpr double kTrimCostPerMm = 1e-3;
// A crossing that trims less than this is where the curves already met (a connection's joint), mm.
constexpr double kTouchTrimMm = 1e-9;
// A bridge longer than this many times its gap (plus 1 mm) loops round: a straight segment is used instead.
constexpr double kBridgeLengthFactor = 3.0;

std::string fmt(double v) { return detail::fmt("%.1f", v); }

// How the tail of oriented curve X meets the head of oriented curve Y.
struct JunctionPlan {
  bool crossing = false;              // the ends are trimmed: where they cross, or where one runs on beside the other
  double s_tail = 0.0, s_head = 0.0;  // X is kept up to s_tail, Y from s_head (trims), mm
  double gap = kInf;                  // distance left between the (trimmed) ends; the cycle search's cost, mm
  double left = 0.0;                  // a run-on's gap to bridge after the trim (0 for a crossing), mm
  double extension = 0.0;             // a short end's extension along itself onto the other (joined then), mm
  glm::dvec2 point{0.0};
  [[nodiscard]] double cost() const { return gap; }  // what the cycle search minimises, mm
};

// Arc length at the start of every piece.
std::vector<double> piece_starts(const PlanarCurve& c) {
  std::vector<double> s{0.0};
  for (const auto& p : c.pieces) s.push_back(s.back() + p.length());
  return s;
}

// The nearest point to p among pieces [i0, i1) of c (starts: arc length at each piece's start).
PlanarCurve::Closest closest_in(const PlanarCurve& c, const std::vector<double>& starts, std::size_t i0, std::size_t i1,
                                glm::dvec2 p) {
  PlanarCurve::Closest best{.point = p, .s = 0.0, .distance = kInf};
  for (std::size_t i = i0; i < i1; ++i)
    if (const auto q = c.pieces[i].closest(p); q.distance < best.distance)
      best = {.point = q.point, .s = starts[i] + q.s, .distance = q.distance, .side = 0, .piece = i};
  return best;
}

// A curve in one direction, with what the junction plans read of it many times.
struct Oriented {
  PlanarCurve curve;
  std::vector<double> starts;                            // arc length at each piece's start (and the end)
  std::vector<std::pair<glm::dvec2, glm::dvec2>> boxes;  // of each piece
  explicit Oriented(PlanarCurve c) : curve(std::move(c)), starts(piece_starts(curve)) {
    for (const auto& p : curve.pieces) boxes.push_back(p.bounds());
  }
  [[nodiscard]] std::pair<glm::dvec2, glm::dvec2> box_of(std::size_t i0, std::size_t i1) const {
    glm::dvec2 lo(kInf), hi(-kInf);
    for (std::size_t i = i0; i < i1; ++i) {
      lo = glm::min(lo, boxes[i].first);
      hi = glm::max(hi, boxes[i].second);
    }
    return {lo, hi};
  }
};

bool boxes_meet(const std::pair<glm::dvec2, glm::dvec2>& a, const std::pair<glm::dvec2, glm::dvec2>& b) {
  return a.first.x <= b.second.x && b.first.x <= a.second.x && a.first.y <= b.second.y && b.first.y <= a.second.y;
}

// The piece of p's carrier (line or circle) running `length` mm on from p's end (forward) or up to p's start
// (backward), in p's direction.
CurvePiece carrier_beyond(const CurvePiece& p, double length, bool forward) {
  if (!p.arc) {
    const glm::dvec2 t = p.tangent(forward ? p.length() : 0.0);
    return forward ? CurvePiece::line(p.b, p.b + length * t) : CurvePiece::line(p.a - length * t, p.a);
  }
  const double turn = (p.sweep >= 0 ? 1.0 : -1.0) * length / p.radius;
  return forward ? CurvePiece::arc_of(p.center, p.radius, p.start + p.sweep, turn)
                 : CurvePiece::arc_of(p.center, p.radius, p.start - turn, turn);
}

// One end stopped just short of the other curve, which runs on past it at an angle (a T: the stroke ended before
// the curve it meets): the short end's piece extended along itself, within the gap tolerance, to where it crosses
// the other's end region (pieces [i0, end) of X, [0, j1) of Y), the other trimmed there. The cheapest, if any.
std::optional<JunctionPlan> plan_extension(const Oriented& ox, const Oriented& oy, std::size_t i0, std::size_t j1,
                                           double from_x, double to_y, const LoopClosingOptions& o) {
  const PlanarCurve &x = ox.curve, &y = oy.curve;
  const double lx = ox.starts.back(), reach = o.gap_tolerance_mm;
  std::optional<JunctionPlan> best;
  auto consider = [&](double extension, double s_tail, double s_head, glm::dvec2 point) {
    const double cost = extension + kTrimCostPerMm * ((lx - s_tail) + s_head);
    if (best && cost >= best->gap) return;
    best = JunctionPlan{
        .crossing = true, .s_tail = s_tail, .s_head = s_head, .gap = cost, .extension = extension, .point = point};
  };
  // Y's head extended backward onto X's tail region.
  const CurvePiece back = carrier_beyond(y.pieces.front(), reach, false);
  for (std::size_t i = i0; i < x.pieces.size(); ++i)
    for (const auto& c : piece_crossings(back, x.pieces[i]))
      if (ox.starts[i] + c.s_q >= from_x) consider(reach - c.s_p, ox.starts[i] + c.s_q, 0.0, c.point);
  // X's tail extended forward onto Y's head region.
  const CurvePiece ahead = carrier_beyond(x.pieces.back(), reach, true);
  for (std::size_t j = 0; j < j1; ++j)
    for (const auto& c : piece_crossings(ahead, y.pieces[j]))
      if (oy.starts[j] + c.s_q <= to_y) consider(c.s_p, lx, oy.starts[j] + c.s_q, c.point);
  return best;
}

// 1. The junction of X's tail with Y's head: the crossing within the trim limits that cuts least (or where one
// end runs on along or beside the other, or stops just short of it), else the gap between the ends.
JunctionPlan plan_junction(const Oriented& ox, const Oriented& oy, const LoopClosingOptions& o) {
  const PlanarCurve &x = ox.curve, &y = oy.curve;
  const auto &sx = ox.starts, &sy = oy.starts;
  const double lx = sx.back(), ly = sy.back();
  const double from_x = lx - o.max_trim_fraction * lx, to_y = o.max_trim_fraction * ly;
  const glm::dvec2 x_end = x.pieces.back().b, y_start = y.pieces.front().a;
  const JunctionPlan gap{.crossing = false,
                         .s_tail = lx,
                         .s_head = 0.0,
                         .gap = glm::length(y_start - x_end),
                         .left = 0.0,
                         .point = 0.5 * (x_end + y_start)};
  // The end regions: X's pieces reaching past from_x, Y's starting before to_y. Farther apart than the gap
  // tolerance, they can neither cross nor run on beside each other.
  std::size_t i0 = x.pieces.size(), j1 = 0;
  while (i0 > 0 && sx[i0] >= from_x) --i0;
  while (j1 < y.pieces.size() && sy[j1] <= to_y) ++j1;
  const auto [xlo, xhi] = ox.box_of(i0, x.pieces.size());
  const auto [ylo, yhi] = oy.box_of(0, j1);
  if (sketch_steps::box_gap2(xlo, xhi, ylo, yhi) > sketch_steps::sq(o.gap_tolerance_mm)) return gap;
  JunctionPlan best;
  double least = kInf;
  for (std::size_t i = i0; i < x.pieces.size(); ++i)
    for (std::size_t j = 0; j < j1; ++j) {
      if (!boxes_meet(ox.boxes[i], oy.boxes[j])) continue;
      for (const auto& c : piece_crossings(x.pieces[i], y.pieces[j])) {
        const double s_tail = sx[i] + c.s_p, s_head = sy[j] + c.s_q;
        if (s_tail < from_x || s_head > to_y) continue;
        const double cut = (lx - s_tail) + s_head;
        if (cut < least) {
          least = cut;
          best = {.crossing = true, .s_tail = s_tail, .s_head = s_head, .gap = 0.0, .point = c.point};
        }
      }
    }
  // Ends that run on along the other curve (two offsets of one feature overlapping at a corner): the head of Y
  // lying on X's tail, or X's end on Y's head, is where one gives way to the other.
  const auto on_x = closest_in(x, sx, i0, x.pieces.size(), y_start);
  const auto on_y = closest_in(y, sy, 0, j1, x_end);
  if (on_x.distance <= o.touch_mm && on_x.s >= from_x && lx - on_x.s < least) {
    least = lx - on_x.s;
    best = {.crossing = true, .s_tail = on_x.s, .s_head = 0.0, .gap = 0.0, .point = y_start};
  }
  if (on_y.distance <= o.touch_mm && on_y.s <= to_y && on_y.s < least) {
    least = on_y.s;
    best = {.crossing = true, .s_tail = lx, .s_head = on_y.s, .gap = 0.0, .point = x_end};
  }
  if (best.crossing) {
    best.gap = kTrimCostPerMm * least;
    return best;
  }
  // Y's head running on beside X's tail (or X's end beside Y's head), in the same direction and within the gap
  // tolerance: two offsets of one feature at slightly different distances overlapping round a corner. X gives
  // way where Y begins (or Y where X ends); the small gap across is bridged.
  const double run_on_cos = std::cos(o.run_on_max_deg * kPi / 180.0);
  if (on_x.s >= from_x && on_x.s < lx && on_x.distance <= o.gap_tolerance_mm &&
      glm::dot(x.tangent(on_x.s), y.tangent(0.0)) >= run_on_cos)
    best = {.crossing = true,
            .s_tail = on_x.s,
            .s_head = 0.0,
            .gap = on_x.distance,
            .left = on_x.distance,
            .point = y_start};
  if (on_y.s > 0.0 && on_y.s <= to_y && on_y.distance <= o.gap_tolerance_mm && on_y.distance < best.gap &&
      glm::dot(y.tangent(on_y.s), x.tangent(lx)) >= run_on_cos)
    best = {
        .crossing = true, .s_tail = lx, .s_head = on_y.s, .gap = on_y.distance, .left = on_y.distance, .point = x_end};
  if (best.crossing && best.gap < gap.gap) return best;  // else the ends themselves are as near: a plain gap
  if (const auto t = plan_extension(ox, oy, i0, j1, from_x, to_y, o); t && t->gap < gap.gap) return *t;
  return gap;
}

// The oriented curves (0: as given, 1: reversed) and the plans between them.
struct Plans {
  std::size_t n = 0;
  std::vector<Oriented> oriented;   // oriented[2i + o]
  std::vector<JunctionPlan> plans;  // plans[(2i + oi) * 2n + 2j + oj]
  [[nodiscard]] const JunctionPlan& at(std::size_t i, int oi, std::size_t j, int oj) const {
    return plans[(2 * i + std::size_t(oi)) * 2 * n + 2 * j + std::size_t(oj)];
  }
};

Plans make_plans(std::span<const LoopCurve> curves, const LoopClosingOptions& o) {
  Plans p;
  p.n = curves.size();
  for (const auto& c : curves) {
    p.oriented.emplace_back(c.curve);
    p.oriented.emplace_back(c.curve.reversed());
  }
  p.plans.resize(4 * p.n * p.n);
  for (std::size_t i = 0; i < 2 * p.n; ++i)
    for (std::size_t j = 0; j < 2 * p.n; ++j)
      if (i / 2 != j / 2 || p.n == 1) p.plans[i * 2 * p.n + j] = plan_junction(p.oriented[i], p.oriented[j], o);
  return p;
}

// 2. The cycle of least total gap: curve 0 first, as given; every order and direction of the others (depth
// first, pruned by the best so far) up to exhaustive_max curves, the nearest next end beyond.
struct Cycle {
  std::vector<std::size_t> order;
  std::vector<int> orient;
  double cost = kInf;
};

void search(const Plans& p, Cycle& current, std::vector<bool>& used, double cost, Cycle& best) {
  if (cost >= best.cost) return;
  const std::size_t last = current.order.back();
  const int lo = current.orient.back();
  if (current.order.size() == p.n) {
    const double total = cost + p.at(last, lo, current.order[0], current.orient[0]).cost();
    if (total < best.cost) best = {current.order, current.orient, total};
    return;
  }
  for (std::size_t j = 1; j < p.n; ++j) {
    if (used[j]) continue;
    for (int oj = 0; oj < 2; ++oj) {
      used[j] = true;
      current.order.push_back(j);
      current.orient.push_back(oj);
      search(p, current, used, cost + p.at(last, lo, j, oj).cost(), best);
      current.order.pop_back();
      current.orient.pop_back();
      used[j] = false;
    }
  }
}

Cycle best_cycle(const Plans& p, const LoopClosingOptions& o) {
  Cycle current{{0}, {0}, 0.0}, best;
  std::vector<bool> used(p.n, false);
  used[0] = true;
  if (p.n <= o.exhaustive_max) {
    search(p, current, used, 0.0, best);
    return best;
  }
  double cost = 0.0;
  while (current.order.size() < p.n) {
    std::size_t bj = 0;
    int bo = 0;
    double bc = kInf;
    for (std::size_t j = 1; j < p.n; ++j)
      for (int oj = 0; oj < 2 && !used[j]; ++oj)
        if (const double c = p.at(current.order.back(), current.orient.back(), j, oj).cost(); c < bc) {
          bc = c;
          bj = j;
          bo = oj;
        }
    used[bj] = true;
    current.order.push_back(bj);
    current.orient.push_back(bo);
    cost += bc;
  }
  current.cost = cost + p.at(current.order.back(), current.orient.back(), 0, 0).cost();
  return current;
}

// "curve 2's end" / "curve 2's start": the oriented tail or head named by the curve's own direction.
std::string tail_name(const LoopCurve& c, int orient) { return c.name + (orient == 0 ? "'s end" : "'s start"); }
std::string head_name(const LoopCurve& c, int orient) { return c.name + (orient == 0 ? "'s start" : "'s end"); }

// A curve none of whose ends has a partner within the tolerance.
std::optional<std::string> dangling(std::span<const LoopCurve> curves, const Plans& p, const LoopClosingOptions& o) {
  if (p.n < 2) return std::nullopt;
  for (std::size_t i = 0; i < p.n; ++i) {
    double nearest = kInf;
    for (int oi = 0; oi < 2; ++oi)
      for (std::size_t j = 0; j < p.n; ++j)
        for (int oj = 0; oj < 2 && j != i; ++oj)
          nearest = std::min({nearest, p.at(i, oi, j, oj).cost(), p.at(j, oj, i, oi).cost()});
    if (nearest > o.gap_tolerance_mm)
      return curves[i].name + " dangles: no other curve's end within " + fmt(o.gap_tolerance_mm) +
             " mm of either of its ends (the nearest is " + fmt(nearest) + " mm away)";
  }
  return std::nullopt;
}

// 3-4. The curves of the cycle, oriented, trimmed at their crossings; then every gap joined.
struct Member {
  PlanarCurve curve;
  bool exact = true;
  // Free-form curves: where their head and tail must go (rotation and scale about each other).
  std::optional<glm::dvec2> head_to, tail_to;
  std::vector<CurvePiece> bridge_after;  // pieces between this curve's tail and the next curve's head
};

// Extends X's last piece forward and Y's first piece backward along their carriers to a common point within
// max_extension_mm (or shortens one that overshot it, by less than the piece and max_trim_fraction of its curve);
// false where they do not meet so.
bool extend_to_meet(PlanarCurve& x, PlanarCurve& y, const LoopClosingOptions& o, double& added) {
  CurvePiece& a = x.pieces.back();
  CurvePiece& b = y.pieces.front();
  double best = kInf;
  glm::dvec2 meet{0.0};
  double ea_best = 0, eb_best = 0;
  // Signed length along a piece's carrier from its end forward (or from its start backward) to q: negative
  // where q lies on the piece itself (it overshot); NaN beyond the limits.
  auto along = [&](const CurvePiece& p, double curve_length, glm::dvec2 q, bool forward) {
    double e = 0.0;
    if (!p.arc) {
      const glm::dvec2 t = p.tangent(forward ? p.length() : 0.0);
      e = forward ? glm::dot(q - p.b, t) : glm::dot(p.a - q, t);
    } else {
      const glm::dvec2 from = (forward ? p.b : p.a) - p.center, to = q - p.center;
      double ang = std::atan2(cross2(from, to), glm::dot(from, to));  // counter-clockwise from `from`
      if ((p.sweep >= 0) != forward) ang = -ang;
      e = p.radius * ang;
    }
    const double shortest = -std::min(p.length(), o.max_trim_fraction * curve_length) + o.touch_mm;
    return e > o.max_extension_mm || e < shortest ? std::nan("") : e;
  };
  for (const glm::dvec2 q : carrier_crossings(a, b)) {
    const double ea = along(a, x.length(), q, true), eb = along(b, y.length(), q, false);
    if (std::isnan(ea) || std::isnan(eb) || std::abs(ea) + std::abs(eb) >= best) continue;
    best = std::abs(ea) + std::abs(eb);
    meet = q;
    ea_best = ea;
    eb_best = eb;
  }
  if (!(best < kInf)) return false;
  if (a.arc) {
    a.sweep += (a.sweep >= 0 ? 1.0 : -1.0) * ea_best / a.radius;
  }
  a.b = meet;
  if (b.arc) {
    const double d = (b.sweep >= 0 ? 1.0 : -1.0) * eb_best / b.radius;
    b.start -= d;
    b.sweep += d;
  }
  b.a = meet;
  added = ea_best + eb_best;
  return true;
}

// The similarity (rotation, scale, translation) taking the curve's head to h and tail to t (Eqn. 3.4).
void move_ends(PlanarCurve& c, glm::dvec2 h, glm::dvec2 t) {
  using C = std::complex<double>;
  const glm::dvec2 h0 = c.pieces.front().a, t0 = c.pieces.back().b;
  const C k = (C(t.x, t.y) - C(h.x, h.y)) / (C(t0.x, t0.y) - C(h0.x, h0.y));
  auto map = [&](glm::dvec2 p) {
    const C z = C(h.x, h.y) + (C(p.x, p.y) - C(h0.x, h0.y)) * k;
    return glm::dvec2(z.real(), z.imag());
  };
  for (auto& p : c.pieces) {
    p.a = map(p.a);
    p.b = map(p.b);
    if (p.arc) {
      p.center = map(p.center);
      p.radius *= std::abs(k);
      p.start += std::arg(k);
    }
  }
}

std::vector<Member> trimmed_members(std::span<const LoopCurve> curves, const Plans& p, const Cycle& cycle,
                                    std::vector<Junction>& junctions) {
  const std::size_t n = cycle.order.size();
  std::vector<double> head(n, 0.0), tail(n, 0.0);
  for (std::size_t k = 0; k < n; ++k)
    tail[k] = p.oriented[2 * cycle.order[k] + std::size_t(cycle.orient[k])].starts.back();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t m = (k + 1) % n;
    const auto& plan = p.at(cycle.order[k], cycle.orient[k], cycle.order[m], cycle.orient[m]);
    Junction j{.from = cycle.order[k],
               .to = cycle.order[m],
               .gap_mm = plan.crossing ? plan.left : plan.gap,
               .point = plan.point};
    if (plan.crossing) {
      j.trimmed_mm = (tail[k] - plan.s_tail) + plan.s_head;
      j.kind = j.trimmed_mm <= kTouchTrimMm ? JunctionKind::touching : JunctionKind::trimmed;
      tail[k] = plan.s_tail;
      head[m] = plan.s_head;
    }
    // A short end: the other is trimmed where the short one's carrier crosses it; join_gaps extends it there.
    if (plan.extension > 0) j.kind = JunctionKind::extended;
    junctions.push_back(j);
  }
  std::vector<Member> out;
  for (std::size_t k = 0; k < n; ++k) {
    const PlanarCurve& c = p.oriented[2 * cycle.order[k] + std::size_t(cycle.orient[k])].curve;
    const bool whole = head[k] == 0.0 && tail[k] == c.length();
    out.push_back({.curve = whole ? c : c.trimmed(head[k], tail[k]), .exact = curves[cycle.order[k]].exact});
  }
  return out;
}

void join_gaps(std::vector<Member>& members, std::vector<Junction>& junctions, const LoopClosingOptions& o) {
  const std::size_t n = members.size();
  for (std::size_t k = 0; k < n; ++k) {
    Junction& j = junctions[k];
    Member& x = members[k];
    Member& y = members[(k + 1) % n];
    const glm::dvec2 a = x.curve.pieces.back().b, b = y.curve.pieces.front().a;
    if (glm::length(b - a) <= o.touch_mm) {
      if (j.kind != JunctionKind::trimmed && j.kind != JunctionKind::extended) j.kind = JunctionKind::touching;
      continue;
    }
    const bool run_on = j.kind == JunctionKind::trimmed;  // trimmed beside the other: a small gap left
    if (!x.exact || !y.exact) {
      if (!run_on) j.kind = JunctionKind::moved;
      const glm::dvec2 meet = !x.exact && !y.exact ? 0.5 * (a + b) : (x.exact ? a : b);
      if (!x.exact) x.tail_to = meet;
      if (!y.exact) y.head_to = meet;
      j.point = meet;
      continue;
    }
    double added = 0.0;
    if (!run_on && &x != &y && extend_to_meet(x.curve, y.curve, o, added)) {
      j.kind = JunctionKind::extended;
      j.added_mm = added;
      j.point = x.curve.pieces.back().b;
      continue;
    }
    if (!run_on) j.kind = JunctionKind::bridged;
    const glm::dvec2 ta = x.curve.tangent(x.curve.length()), tb = y.curve.tangent(0.0);
    const auto arc = biarc(a, ta, b, tb);
    const double gap = glm::length(b - a);
    if (arc && arc->length() <= kBridgeLengthFactor * gap + 1.0)
      x.bridge_after = arc->pieces;
    else
      x.bridge_after = {CurvePiece::line(a, b)};
    j.added_mm = 0.0;
    for (const auto& q : x.bridge_after) j.added_mm += q.length();
    j.point = 0.5 * (a + b);
  }
  for (auto& m : members)
    if (m.head_to || m.tail_to)
      move_ends(m.curve, m.head_to.value_or(m.curve.pieces.front().a), m.tail_to.value_or(m.curve.pieces.back().b));
}

// 5. One closed chain, consecutive bit for bit.
PlanarCurve assemble(const std::vector<Member>& members) {
  PlanarCurve out{.pieces = {}, .closed = true};
  auto push = [&](CurvePiece q) {
    if (!(q.length() > 0)) return;
    if (!out.pieces.empty()) q.a = out.pieces.back().b;
    out.pieces.push_back(q);
  };
  for (const auto& m : members) {
    for (const auto& q : m.curve.pieces) push(q);
    for (const auto& q : m.bridge_after) push(q);
  }
  if (!out.pieces.empty()) out.pieces.back().b = out.pieces.front().a;
  return out;
}

}  // namespace

double signed_area(const PlanarCurve& c) {
  double a = 0.0;
  for (const auto& p : c.pieces) {
    a += 0.5 * cross2(p.a, p.b);
    if (p.arc) a += 0.5 * p.radius * p.radius * (p.sweep - std::sin(p.sweep));  // the circular segment
  }
  return a;
}

std::optional<glm::dvec2> self_crossing(const PlanarCurve& c, double touch_mm) {
  const std::size_t n = c.pieces.size();
  std::vector<std::size_t> by_x(n);
  std::vector<std::pair<glm::dvec2, glm::dvec2>> box(n);
  for (std::size_t i = 0; i < n; ++i) {
    by_x[i] = i;
    box[i] = c.pieces[i].bounds();
  }
  std::sort(by_x.begin(), by_x.end(), [&](auto a, auto b) { return box[a].first.x < box[b].first.x; });
  for (std::size_t u = 0; u < n; ++u) {
    const std::size_t i = by_x[u];
    for (std::size_t w = u + 1; w < n && box[by_x[w]].first.x <= box[i].second.x; ++w) {
      const std::size_t j = by_x[w];
      if (box[j].first.y > box[i].second.y || box[i].first.y > box[j].second.y) continue;
      const bool next = (i + 1) % n == j, prev = (j + 1) % n == i;
      for (const auto& x : piece_crossings(c.pieces[i], c.pieces[j])) {
        const bool shared = (next && glm::length(x.point - c.pieces[i].b) <= touch_mm) ||
                            (prev && glm::length(x.point - c.pieces[i].a) <= touch_mm);
        if (!shared) return x.point;
      }
    }
  }
  return std::nullopt;
}

tl::expected<ClosedLoop, std::string> close_loop(std::span<const LoopCurve> curves, const LoopClosingOptions& o) {
  if (curves.empty()) return tl::unexpected(std::string("no curves to close into a loop"));
  for (const auto& c : curves) {
    if (c.curve.pieces.empty() || !(c.curve.length() > 0)) return tl::unexpected(c.name + " is empty");
    if (c.curve.closed && curves.size() > 1)
      return tl::unexpected(c.name + " is closed by itself: a loop of several curves needs open ones");
  }
  ClosedLoop out;
  if (curves.size() == 1 && curves[0].curve.closed) {
    out.curve = curves[0].curve;
    out.order = {0};
    out.reversed = {false};
    out.junctions = {Junction{.point = out.curve.pieces.front().a}};
  } else {
    const Plans plans = make_plans(curves, o);
    if (auto d = dangling(curves, plans, o)) return tl::unexpected(*d);
    const Cycle cycle = best_cycle(plans, o);
    for (std::size_t k = 0; k < cycle.order.size(); ++k) {
      const std::size_t m = (k + 1) % cycle.order.size();
      const auto& plan = plans.at(cycle.order[k], cycle.orient[k], cycle.order[m], cycle.orient[m]);
      if (!plan.crossing && plan.gap > o.gap_tolerance_mm)
        return tl::unexpected("the curves do not close: gap of " + fmt(plan.gap) + " mm between " +
                              tail_name(curves[cycle.order[k]], cycle.orient[k]) + " and " +
                              head_name(curves[cycle.order[m]], cycle.orient[m]) + " (tolerance " +
                              fmt(o.gap_tolerance_mm) + " mm)");
    }
    auto members = trimmed_members(curves, plans, cycle, out.junctions);
    for (std::size_t k = 0; k < members.size(); ++k)
      if (members[k].curve.pieces.empty())
        return tl::unexpected(curves[cycle.order[k]].name + " is trimmed away by the crossings at its ends");
    join_gaps(members, out.junctions, o);
    out.curve = assemble(members);
    out.order = cycle.order;
    for (const int oi : cycle.orient) out.reversed.push_back(oi == 1);
  }
  if (const auto x = self_crossing(out.curve, o.touch_mm))
    return tl::unexpected("the loop crosses itself at (" + fmt(x->x) + ", " + fmt(x->y) + ") mm");
  out.area_mm2 = std::abs(signed_area(out.curve));
  if (!(out.area_mm2 > 0)) return tl::unexpected(std::string("the loop encloses no area"));
  return out;
}

std::string_view to_string(JunctionKind kind) {
  switch (kind) {
    case JunctionKind::touching: return "touching";
    case JunctionKind::trimmed: return "trimmed";
    case JunctionKind::extended: return "extended";
    case JunctionKind::bridged: return "bridged";
    case JunctionKind::moved: return "moved";
  }
  return "?";
}

}  // namespace tapeline::geometry
