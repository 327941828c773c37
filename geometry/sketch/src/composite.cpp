// Exact primitives and composites with corner / tangent joins (see beautify_steps.hpp).
#include "beautify_steps.hpp"

namespace tapeline::geometry::beautify_steps {

using detail::fmt;

namespace {

struct Piece {
  bool arc = false;
  LineFit line;
  CircleFit circle;
  glm::dvec2 p0{0.0}, p1{0.0};  // fitted end points
  glm::dvec2 t0{0.0}, t1{0.0};  // unit tangents at the ends, drawing direction
};

glm::dvec2 arc_tangent(double angle, double sign) { return sign * glm::dvec2(-std::sin(angle), std::cos(angle)); }

double sweep_towards(glm::dvec2 c, glm::dvec2 p, glm::dvec2 q, double sign) {
  double d = wrap(std::atan2(q.y - c.y, q.x - c.x) - std::atan2(p.y - c.y, p.x - c.x));
  if (sign > 0 && d < 0) d += 2.0 * kPi;
  if (sign < 0 && d > 0) d -= 2.0 * kPi;
  return d;
}

// Arc from p with unit tangent t there, through q. Nullopt when q is (nearly) on the tangent line.
std::optional<ExactArc> arc_tangent_through(glm::dvec2 p, glm::dvec2 t, glm::dvec2 q) {
  const glm::dvec2 n = perp(t), w = q - p;
  const double denom = 2.0 * glm::dot(w, n);
  if (std::abs(denom) < 1e-9 * glm::dot(w, w) + 1e-300) return std::nullopt;
  const double r = glm::dot(w, w) / denom;
  ExactArc a;
  a.center = p + r * n;
  a.radius = std::abs(r);
  a.start = std::atan2(p.y - a.center.y, p.x - a.center.x);
  a.sweep = sweep_towards(a.center, p, q, r > 0 ? 1.0 : -1.0);
  return a;
}

ExactArc arc_through_with_radius(glm::dvec2 p, glm::dvec2 q, double radius, glm::dvec2 fitted_center, double sign) {
  const double d = glm::length(q - p);
  const double r = std::max(radius, 0.5 * d * (1.0 + 1e-9));
  const double h = std::sqrt(std::max(0.0, r * r - 0.25 * d * d));
  const glm::dvec2 m = 0.5 * (p + q), n = perp(unit(q - p));
  const glm::dvec2 c1 = m + h * n, c2 = m - h * n;
  ExactArc a;
  a.center = glm::length(c1 - fitted_center) <= glm::length(c2 - fitted_center) ? c1 : c2;
  a.radius = r;
  a.start = std::atan2(p.y - a.center.y, p.x - a.center.x);
  a.sweep = sweep_towards(a.center, p, q, sign);
  return a;
}

std::vector<glm::dvec2> sample_arc(const ExactArc& a, std::size_t count) {
  std::vector<glm::dvec2> out;
  for (std::size_t i = 0; i < count; ++i) {
    const double t = a.start + a.sweep * double(i) / double(count - 1);
    out.push_back(a.center + a.radius * glm::dvec2(std::cos(t), std::sin(t)));
  }
  return out;
}

std::vector<glm::dvec2> sample_line(glm::dvec2 a, glm::dvec2 b, std::size_t count) {
  std::vector<glm::dvec2> out;
  for (std::size_t i = 0; i < count; ++i) out.push_back(glm::mix(a, b, double(i) / double(count - 1)));
  return out;
}

}  // namespace

Candidate line_candidate(glm::dvec2 a, glm::dvec2 b, std::size_t samples) {
  Candidate c;
  c.kind = CandidateKind::line;
  const double len = glm::length(b - a);
  c.label = fmt("line %.1f mm", len);
  c.params = {{"x0_mm", a.x}, {"y0_mm", a.y},     {"x1_mm", b.x},
              {"y1_mm", b.y}, {"length_mm", len}, {"angle_deg", deg(std::atan2(b.y - a.y, b.x - a.x))}};
  c.points = sample_line(a, b, std::max<std::size_t>(2, samples));
  return c;
}

Candidate arc_candidate(const ExactArc& a, bool closed, std::size_t samples) {
  Candidate c;
  c.closed = closed;
  c.kind = closed ? CandidateKind::circle : CandidateKind::arc;
  c.label = closed ? fmt("circle R %.1f mm", a.radius) : fmt("arc R %.1f mm, %.0f°", a.radius, std::abs(deg(a.sweep)));
  c.params = {{"cx_mm", a.center.x}, {"cy_mm", a.center.y}, {"radius_mm", a.radius}};
  if (!closed) {
    c.params.push_back({"start_deg", deg(a.start)});
    c.params.push_back({"sweep_deg", deg(a.sweep)});
  }
  ExactArc s = a;
  if (closed) s.sweep = a.sweep >= 0 ? 2.0 * kPi : -2.0 * kPi;
  c.points = sample_arc(s, std::max<std::size_t>(3, samples));
  return c;
}

Candidate ellipse_candidate(const EllipseFit& e, bool closed, std::size_t samples) {
  Candidate c;
  c.closed = closed;
  c.kind = closed ? CandidateKind::ellipse : CandidateKind::elliptic_arc;
  c.label = closed ? fmt("ellipse %.1f × %.1f mm", e.semi_major_mm, e.semi_minor_mm)
                   : fmt("elliptic arc %.1f × %.1f mm, %.0f°", e.semi_major_mm, e.semi_minor_mm,
                         std::abs(deg(e.sweep_param)));
  c.params = {{"cx_mm", e.center.x},
              {"cy_mm", e.center.y},
              {"semi_major_mm", e.semi_major_mm},
              {"semi_minor_mm", e.semi_minor_mm},
              {"rotation_deg", deg(e.rotation_rad)}};
  double sweep = e.sweep_param;
  if (closed) {
    sweep = sweep >= 0 ? 2.0 * kPi : -2.0 * kPi;
  } else {
    c.params.push_back({"start_param_deg", deg(e.start_param)});
    c.params.push_back({"sweep_param_deg", deg(e.sweep_param)});
  }
  for (std::size_t i = 0; i < samples; ++i)
    c.points.push_back(e.point(e.start_param + sweep * double(i) / double(samples - 1)));
  return c;
}

// Builds the exact composite for one segmentation of the work sequence (in drawing order; closed: first ==
// last). `breaks` index into it; piece_points(from, to) gives prepared points of that span.
namespace {

// Each piece's fit: a circle where `arc` says so and it is not too large, else a line (none: no composite).
std::optional<std::vector<Piece>> fit_pieces(const PiecePoints& piece_points, const std::vector<std::size_t>& breaks,
                                             const std::vector<bool>& arc, const Context& cx) {
  const std::size_t k = breaks.size() - 1;
  std::vector<Piece> pieces(k);
  for (std::size_t i = 0; i < k; ++i) {
    const auto sub = piece_points(breaks[i], breaks[i + 1]);
    Piece& pc = pieces[i];
    if (arc[i]) {
      auto c = fit_circle(sub, cx.fit);
      if (c && c->radius_mm < cx.o.arc_max_radius_fraction * cx.size) {
        pc.arc = true;
        pc.circle = *c;
        const double sign = c->sweep_rad >= 0 ? 1.0 : -1.0;
        pc.p0 = c->point(c->start_rad);
        pc.p1 = c->point(c->start_rad + c->sweep_rad);
        pc.t0 = arc_tangent(c->start_rad, sign);
        pc.t1 = arc_tangent(c->start_rad + c->sweep_rad, sign);
      }
    }
    if (!pc.arc) {
      auto l = fit_line(sub, cx.fit);
      if (!l) return std::nullopt;
      pc.line = *l;
      pc.p0 = l->start;
      pc.p1 = l->end;
      pc.t0 = pc.t1 = unit(l->end - l->start);
    }
  }
  return pieces;
}

// How consecutive pieces join, and where: junction j is between piece j and piece j+1 (closed: k junctions).
struct Junctions {
  std::size_t k = 0;
  bool closed = false;
  std::vector<Join> joins;
  std::vector<glm::dvec2> junction;

  [[nodiscard]] glm::dvec2 start_of(const std::vector<Piece>& pieces, std::size_t i) const {
    return i == 0 ? (closed ? junction[k - 1] : pieces[0].p0) : junction[i - 1];
  }
  [[nodiscard]] glm::dvec2 end_of(const std::vector<Piece>& pieces, std::size_t i) const {
    return (i == k - 1 && !closed) ? pieces[k - 1].p1 : junction[i];
  }
  [[nodiscard]] std::optional<Join> join_before(std::size_t i) const {
    if (i == 0) return closed ? std::optional(joins[k - 1]) : std::nullopt;
    return joins[i - 1];
  }
  [[nodiscard]] std::optional<Join> join_after(std::size_t i) const {
    if (i == k - 1) return closed ? std::optional(joins[k - 1]) : std::nullopt;
    return joins[i];
  }
  [[nodiscard]] std::size_t prev_index(std::size_t i) const { return i == 0 ? k - 1 : i - 1; }
  [[nodiscard]] std::size_t next_index(std::size_t i) const { return i == k - 1 ? 0 : i + 1; }
};

// Joins: tangent where the drawing was smooth and an arc takes part, else a corner (two lines meet at their
// intersection when it is near the drawn junction).
Junctions join_pieces(const std::vector<Piece>& pieces, bool closed, const Context& cx) {
  const std::size_t k = pieces.size();
  // Joins and junction points. Junction j is between piece j and piece j+1 (closed: k junctions).
  const std::size_t njoins = closed ? k : k - 1;
  std::vector<Join> joins(njoins);
  std::vector<glm::dvec2> junction(njoins);
  const double smooth_cos = std::cos(cx.o.smooth_join_deg * kPi / 180.0);
  for (std::size_t j = 0; j < njoins; ++j) {
    const Piece& a = pieces[j];
    const Piece& b = pieces[(j + 1) % k];
    const bool smooth = glm::dot(a.t1, b.t0) >= smooth_cos;
    joins[j] = (smooth && (a.arc || b.arc)) ? Join::tangent : Join::corner;
    junction[j] = 0.5 * (a.p1 + b.p0);
    if (!a.arc && !b.arc) {
      const double s = cross(a.t1, b.t0);
      if (std::abs(s) > kParallelSin) {
        // Intersection of the two lines.
        const double u = cross(b.p0 - a.p1, b.t0) / s;
        const glm::dvec2 x = a.p1 + u * a.t1;
        const double reach = 0.5 * std::min(a.line.length_mm, b.line.length_mm);
        if (glm::length(x - junction[j]) <= reach) junction[j] = x;
      }
    }
  }
  return {k, closed, std::move(joins), std::move(junction)};
}

// Fillets: an arc between two lines with smooth joins on both sides is the exact fillet of the lines (its
// tangent points become the junctions).
std::vector<std::optional<ExactArc>> exact_fillets(const std::vector<Piece>& pieces, Junctions& jn) {
  const std::size_t k = jn.k;
  const bool closed = jn.closed;
  auto& junction = jn.junction;
  std::vector<std::optional<ExactArc>> exact(k);
  for (std::size_t i = 0; i < k; ++i) {
    if (!pieces[i].arc || jn.join_before(i) != Join::tangent || jn.join_after(i) != Join::tangent) continue;
    const Piece& l1 = pieces[jn.prev_index(i)];
    const Piece& l2 = pieces[jn.next_index(i)];
    if (l1.arc || l2.arc || (!closed && (i == 0 || i == k - 1))) continue;
    const glm::dvec2 u1 = l1.t1, u2 = l2.t0;
    const double s = cross(u1, u2);
    if (std::abs(s) < kParallelSin) continue;
    const double sign = s > 0 ? 1.0 : -1.0;
    const glm::dvec2 n1 = sign * perp(u1), n2 = sign * perp(u2);
    const double r = pieces[i].circle.radius_mm;
    // (c - a1) . n1 = r and (c - a2) . n2 = r, with a1, a2 points on the lines.
    const double b1 = r + glm::dot(l1.p1, n1), b2 = r + glm::dot(l2.p0, n2);
    const double det = n1.x * n2.y - n1.y * n2.x;
    if (std::abs(det) < 1e-12) continue;
    const glm::dvec2 c((b1 * n2.y - b2 * n1.y) / det, (n1.x * b2 - n2.x * b1) / det);
    const glm::dvec2 t1 = c - r * n1, t2 = c - r * n2;
    // The tangent points must stay within the lines' drawn extents.
    if (glm::dot(t1 - l1.p0, u1) <= 0.0 || glm::dot(l2.p1 - t2, u2) <= 0.0) continue;
    const std::size_t jb = i == 0 ? k - 1 : i - 1;
    junction[jb] = t1;
    junction[i] = t2;
    ExactArc a{.center = c, .radius = r, .start = std::atan2(t1.y - c.y, t1.x - c.x), .sweep = 0.0};
    a.sweep = sweep_towards(c, t1, t2, sign);
    exact[i] = a;
  }
  return exact;
}

}  // namespace

std::optional<Candidate> build_composite(const PiecePoints& piece_points, const std::vector<std::size_t>& breaks,
                                         const std::vector<bool>& arc, bool closed, const Context& cx) {
  const std::size_t k = breaks.size() - 1;
  assert(k >= 2 && arc.size() == k);
  const auto fitted = fit_pieces(piece_points, breaks, arc, cx);
  if (!fitted) return std::nullopt;
  const std::vector<Piece>& pieces = *fitted;
  Junctions jn = join_pieces(pieces, closed, cx);
  const std::vector<std::optional<ExactArc>> exact = exact_fillets(pieces, jn);
  const auto& joins = jn.joins;
  const std::size_t njoins = joins.size();
  auto start_of = [&](std::size_t i) { return jn.start_of(pieces, i); };
  auto end_of = [&](std::size_t i) { return jn.end_of(pieces, i); };
  // Lines between their end points; then arcs, tangent to a neighbouring line or the previous arc.
  Candidate comp;
  comp.kind = CandidateKind::composite;
  comp.closed = closed;
  comp.joins = joins;
  std::vector<Candidate> seg(k);
  std::vector<glm::dvec2> end_tangent(k), start_tangent(k);
  for (std::size_t i = 0; i < k; ++i) {
    if (pieces[i].arc) continue;
    seg[i] = line_candidate(start_of(i), end_of(i), 2);
    start_tangent[i] = end_tangent[i] = unit(end_of(i) - start_of(i));
  }
  std::vector<bool> built(k, false);
  for (std::size_t i = 0; i < k; ++i) built[i] = !pieces[i].arc;
  for (std::size_t i = 0; i < k; ++i) {
    if (!pieces[i].arc) continue;
    const Piece& pc = pieces[i];
    const glm::dvec2 p = start_of(i), q = end_of(i);
    const double sign = pc.circle.sweep_rad >= 0 ? 1.0 : -1.0;
    std::optional<ExactArc> a = exact[i];
    if (!a && jn.join_before(i) == Join::tangent && built[jn.prev_index(i)] && (i > 0 || closed))
      a = arc_tangent_through(p, end_tangent[jn.prev_index(i)], q);
    if (!a && jn.join_after(i) == Join::tangent && !pieces[jn.next_index(i)].arc && (i + 1 < k || closed)) {
      if (auto r = arc_tangent_through(q, -start_tangent[jn.next_index(i)], p)) {
        // Reverse it: from p to q.
        a = ExactArc{.center = r->center, .radius = r->radius, .start = r->start + r->sweep, .sweep = -r->sweep};
      }
    }
    if (!a) a = arc_through_with_radius(p, q, pc.circle.radius_mm, pc.circle.center, sign);
    seg[i] = arc_candidate(*a, false, 2);
    const double s = a->sweep >= 0 ? 1.0 : -1.0;
    start_tangent[i] = arc_tangent(a->start, s);
    end_tangent[i] = arc_tangent(a->start + a->sweep, s);
    built[i] = true;
    // Sample the arc densely enough to look round.
    seg[i].points = sample_arc(*a, std::max<std::size_t>(8, std::size_t(std::abs(a->sweep) / (2.0 * kPi) * 96.0)));
  }
  std::size_t lines = 0, arcs = 0;
  for (std::size_t i = 0; i < k; ++i) {
    (pieces[i].arc ? arcs : lines) += 1;
    const auto& pts_i = seg[i].points;
    comp.points.insert(comp.points.end(), comp.points.empty() ? pts_i.begin() : pts_i.begin() + 1, pts_i.end());
  }
  std::size_t tangents = 0, weak = 0, fillets = 0;
  for (const auto& e : exact) fillets += e ? 1u : 0u;
  for (auto j : joins) tangents += j == Join::tangent ? 1 : 0;
  for (std::size_t j = 0; j < njoins; ++j) {
    const Piece& a = pieces[j];
    const Piece& b = pieces[(j + 1) % k];
    if (!a.arc && !b.arc && deg(std::acos(std::clamp(glm::dot(a.t1, b.t0), -1.0, 1.0))) < cx.o.weak_corner_deg) ++weak;
  }
  std::string what;
  if (lines) what += fmt("%zu line%s", lines, lines > 1 ? "s" : "");
  if (arcs) what += fmt("%s%zu arc%s", lines ? " + " : "", arcs, arcs > 1 ? "s" : "");
  comp.label = fmt("%s%s%s", what.c_str(), closed ? ", closed" : "",
                   tangents ? fmt(", %zu tangent join%s", tangents, tangents > 1 ? "s" : "").c_str() : "");
  comp.params = {{"segment_count", double(k)},   {"line_count", double(lines)},
                 {"arc_count", double(arcs)},    {"tangent_joins", double(tangents)},
                 {"weak_corners", double(weak)}, {"fillet_count", double(fillets)}};
  comp.segments = std::move(seg);
  return comp;
}

// The rounded reading of a lines-only composite: every corner the drawing cuts by more than
// `fillet_min_fraction` of the size gets the fillet tangent to both lines whose middle passes where the
// drawing does (radius from the corner's distance to the stroke and the corner angle). Lines are trimmed
// to the tangent points, so every fillet joins tangentially (G1) by construction.
std::optional<Candidate> filleted(const Candidate& lines, const Context& cx) {
  const std::size_t k = lines.segments.size();
  if (k < 2) return std::nullopt;
  for (const auto& sgm : lines.segments)
    if (sgm.kind != CandidateKind::line) return std::nullopt;
  const bool closed = lines.closed;
  std::vector<glm::dvec2> a(k), b(k);
  for (std::size_t i = 0; i < k; ++i) {
    a[i] = lines.segments[i].points.front();
    b[i] = lines.segments[i].points.back();
  }
  // Refit each side to the drawing away from the corners (a rounded corner pulls a fitted side inwards),
  // then re-intersect neighbouring sides.
  {
    std::vector<std::vector<glm::dvec2>> side(k);
    const double keep_out = 0.25;  // fraction of each side's length at both ends left out
    for (const auto& q : cx.fit_points) {
      std::size_t best = 0;
      double bd = kInf, bt = 0.0;
      for (std::size_t i = 0; i < k; ++i) {
        const auto hit = closest_on_segment(q, a[i], b[i]);
        if (hit.distance < bd) {
          bd = hit.distance;
          best = i;
          bt = hit.t;
        }
      }
      if (bt > keep_out && bt < 1.0 - keep_out) side[best].push_back(q);
    }
    std::vector<glm::dvec2> dir(k), mid(k);
    for (std::size_t i = 0; i < k; ++i) {
      dir[i] = unit(b[i] - a[i]);
      mid[i] = 0.5 * (a[i] + b[i]);
      if (side[i].size() >= 4)
        if (auto f = fit_line(side[i], cx.fit)) {
          glm::dvec2 d = unit(f->end - f->start);
          if (glm::dot(d, dir[i]) < 0) d = -d;
          dir[i] = d;
          mid[i] = 0.5 * (f->start + f->end);
        }
    }
    auto meet = [&](std::size_t i, std::size_t j, glm::dvec2 fallback) {
      const double den = cross(dir[i], dir[j]);
      if (std::abs(den) < kParallelSin) return fallback;
      const double u = cross(mid[j] - mid[i], dir[j]) / den;
      return mid[i] + u * dir[i];
    };
    std::vector<glm::dvec2> na = a, nb = b;
    for (std::size_t j = 0; j + 1 < k || (closed && j < k); ++j) {
      const std::size_t i2 = (j + 1) % k;
      const glm::dvec2 x = meet(j, i2, b[j]);
      nb[j] = x;
      na[i2] = x;
    }
    if (!closed) {  // open ends: project the original ends onto the refitted sides
      na[0] = mid[0] + glm::dot(a[0] - mid[0], dir[0]) * dir[0];
      nb[k - 1] = mid[k - 1] + glm::dot(b[k - 1] - mid[k - 1], dir[k - 1]) * dir[k - 1];
    }
    a = na;
    b = nb;
  }
  struct Corner {
    bool used = false;
    ExactArc arc;
    glm::dvec2 t1{0.0}, t2{0.0};
  };
  std::vector<Corner> corners(k);
  std::size_t count = 0;
  double rmin = kInf, rmax = 0.0;
  const std::size_t njoin = closed ? k : k - 1;
  std::vector<double> trim_start(k, 0.0), trim_end(k, 0.0);
  for (std::size_t j = 0; j < njoin; ++j) {
    const std::size_t i2 = (j + 1) % k;
    const glm::dvec2 p = b[j];
    const glm::dvec2 u1 = unit(b[j] - a[j]), u2 = unit(b[i2] - a[i2]);
    const double phi = std::acos(std::clamp(glm::dot(-u1, u2), -1.0, 1.0));  // interior angle
    if (phi < 10.0 * kPi / 180.0 || phi > 170.0 * kPi / 180.0) continue;
    const double d = cx.stroke_grid.nearest(p);
    if (d < cx.o.fillet_min_fraction * cx.size) continue;
    double r = d / (1.0 / std::sin(phi / 2.0) - 1.0);
    double tlen = r / std::tan(phi / 2.0);
    const double room = 0.45 * std::min(glm::length(b[j] - a[j]), glm::length(b[i2] - a[i2]));
    if (tlen > room) {
      tlen = room;
      r = tlen * std::tan(phi / 2.0);
    }
    Corner c;
    c.used = true;
    c.t1 = p - u1 * tlen;
    c.t2 = p + u2 * tlen;
    const glm::dvec2 bis = unit(u2 - u1);
    const glm::dvec2 centre = p + bis * (r / std::sin(phi / 2.0));
    const double sign = cross(u1, u2) > 0 ? 1.0 : -1.0;
    c.arc = {.center = centre, .radius = r, .start = std::atan2(c.t1.y - centre.y, c.t1.x - centre.x), .sweep = 0.0};
    c.arc.sweep = sweep_towards(centre, c.t1, c.t2, sign);
    corners[j] = c;
    ++count;
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
  }
  if (count == 0) return std::nullopt;
  Candidate out;
  out.kind = CandidateKind::composite;
  out.closed = closed;
  for (std::size_t i = 0; i < k; ++i) {
    const std::size_t before = i == 0 ? (closed ? k - 1 : k) : i - 1;  // corner index ending at this line's start
    const glm::dvec2 s0 = before < k && corners[before].used ? corners[before].t2 : a[i];
    const glm::dvec2 s1 = corners[i].used ? corners[i].t1 : b[i];
    out.segments.push_back(line_candidate(s0, s1, 2));
    if (i + 1 < k || closed) out.joins.push_back(corners[i].used ? Join::tangent : Join::corner);
    if (corners[i].used) {
      Candidate arc = arc_candidate(corners[i].arc, false, 2);
      arc.points = sample_arc(corners[i].arc,
                              std::max<std::size_t>(6, std::size_t(std::abs(corners[i].arc.sweep) / (2 * kPi) * 96)));
      out.segments.push_back(std::move(arc));
      if (i + 1 < k || closed) out.joins.push_back(Join::tangent);
    }
  }
  for (const auto& sgm : out.segments) {
    const auto& pts = sgm.points;
    out.points.insert(out.points.end(), out.points.empty() ? pts.begin() : pts.begin() + 1, pts.end());
  }
  out.label = rmax - rmin < 0.05 * rmax
                  ? fmt("%zu lines, %zu fillets R %.1f mm%s", k, count, 0.5 * (rmin + rmax), closed ? ", closed" : "")
                  : fmt("%zu lines, %zu fillets R %.1f–%.1f mm%s", k, count, rmin, rmax, closed ? ", closed" : "");
  out.params = {
      {"segment_count", double(out.segments.size())}, {"line_count", double(k)}, {"arc_count", double(count)},
      {"tangent_joins", double(2 * count)},           {"weak_corners", 0.0},     {"fillet_count", double(count)}};
  return out;
}

}  // namespace tapeline::geometry::beautify_steps
