// Planning a cut (see plan_loop.hpp): prepare_loop and the Planner's walk.
#include "plan_loop.hpp"

#include <algorithm>
#include <cmath>

namespace tapeline::geometry::scissor_steps {

namespace {

class Planner {
 public:
  // exact: one flag per loop point / segment of the loop to plan; nothing on a flagged segment snaps.
  Planner(const PanelMesh& m, const VisibilityIndex& index, const ScissorOptions& opt, const std::vector<char>& exact)
      : m_mesh(m), m_index(index), m_plane(index.plane()), m_opt(opt), m_exact(exact) {}

  tl::expected<std::vector<Location>, ScissorError> plan(const std::vector<glm::dvec2>& pts) {
    const auto hit = m_index.first_hit(m_mesh, pts[0]);
    if (!hit) return err(0, "loop point 0 " + fmt_uv(pts[0]) + " is off the panel");
    {
      const size_t n = pts.size();
      m_cap = kLoopSpacingSnapFraction * std::min(glm::length(pts[1] - pts[0]), glm::length(pts[0] - pts[n - 1]));
      m_seg_a = pts[n - 1];
      m_seg_b = pts[0];
      m_exact_here = m_exact[n - 1] || m_exact[0];
    }
    auto start = classify(hit->face, pts[0], 0);
    if (!start) return tl::unexpected(start.error());
    m_out.push_back(*start);
    Location cur = *start;
    const size_t n = pts.size();
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec2 target = pts[(i + 1) % n];
      const double before = glm::length(pts[i] - pts[(i + n - 1) % n]), here = glm::length(target - pts[i]),
                   after = glm::length(pts[(i + 2) % n] - target);
      m_cap = kLoopSpacingSnapFraction * std::min({before, here, after});
      m_seg_a = pts[i];
      m_seg_b = target;
      m_exact_here = m_exact[i] || m_exact[(i + 1) % n];
      auto end = walk(cur, target, int(i));
      if (!end) return tl::unexpected(end.error());
      cur = *end;
    }
    if (m_midpoint_error) return tl::unexpected(*m_midpoint_error);
    // The walk of the last segment ends where it started.
    if (m_out.size() > 1 && same_location(m_mesh, m_out.front(), m_out.back())) m_out.pop_back();
    if (m_out.size() < 3) return err(0, "the loop collapses to fewer than three points on the mesh (too small?)");
    tight_spots = settle_tight_spots(m_mesh, m_plane, m_opt, pts, m_exact, m_out, largest_snap, snapped);
    // The seam must stay off the mesh boundary (the cut would leave a vertex with two boundary gaps).
    for (const auto& l : m_out) {
      const bool on_boundary = (l.kind == Location::kVertex && m_mesh.is_boundary(l.v)) ||
                               (l.kind == Location::kEdge && m_mesh.is_boundary(m_mesh.edge_handle(l.h)));
      if (on_boundary)
        return err(l.loop_point, "loop segment " + std::to_string(l.loop_point) + " touches the outline or a hole at " +
                                     fmt_uv(l.uv) + " (keep the loop inside the panel)");
    }
    return m_out;
  }

  double largest_snap = 0.0;
  size_t snapped = 0;
  std::vector<ScissorResult::TightSpot> tight_spots;

 private:
  tl::unexpected<ScissorError> err(int point, const std::string& msg) const {
    return tl::unexpected(ScissorError{msg, point});
  }
  glm::dvec2 uv(VH v) const { return m_plane.to_plane(pos(m_mesh, v)); }
  double edge_len(HH h) const { return glm::length(uv(m_mesh.to_vertex_handle(h)) - uv(m_mesh.from_vertex_handle(h))); }
  bool front_facing(FH f) const {
    const auto vs = face_vertices(m_mesh, f);
    return orient(uv(vs[0]), uv(vs[1]), uv(vs[2])) > 0.0;
  }
  Location vertex_location(VH v, int lp) const {
    Location l;
    l.kind = Location::kVertex;
    l.v = v;
    l.uv = uv(v);
    l.p = pos(m_mesh, v);
    l.loop_point = lp;
    return l;
  }
  // A point of edge h; at an end (lambda 0 or 1, or rounding to an end's position) the end vertex itself, so no
  // two seam vertices ever share a position.
  Location edge_location(HH h, double lambda, int lp) const {
    const VH a = m_mesh.from_vertex_handle(h), b = m_mesh.to_vertex_handle(h);
    const glm::dvec3 p = (1.0 - lambda) * pos(m_mesh, a) + lambda * pos(m_mesh, b);
    if (lambda <= 0.0 || p == pos(m_mesh, a)) return vertex_location(a, lp);
    if (lambda >= 1.0 || p == pos(m_mesh, b)) return vertex_location(b, lp);
    Location l;
    l.kind = Location::kEdge;
    l.h = h;
    l.lambda = lambda;
    l.ea = a;
    l.eb = b;
    l.p = p;
    l.uv = (1.0 - lambda) * uv(a) + lambda * uv(b);
    l.loop_point = lp;
    return l;
  }
  // Distance of q from the loop segment being walked (a seam point after a snapped one may be off it).
  double off_loop(glm::dvec2 q) const { return distance_to_segment(q, m_seg_a, m_seg_b); }
  void note_snap(glm::dvec2 wanted, glm::dvec2 got) {
    ++snapped;
    largest_snap = std::max({largest_snap, glm::length(wanted - got), off_loop(got)});
  }

  // Visible-layer check: nothing of the panel lies in front of this location.
  tl::expected<void, ScissorError> visible(const Location& l) const {
    const auto hit = m_index.first_hit(m_mesh, l.uv);
    const double d = m_plane.depth(l.p);
    if (hit && hit->depth < d - m_opt.occlusion_tolerance_mm)
      return err(l.loop_point, "loop segment " + std::to_string(l.loop_point) +
                                   " passes behind another part of the panel near " + fmt_uv(l.uv) + " (" +
                                   std::to_string(d - hit->depth) + " mm in front of it)");
    return {};
  }

  // Length that sets the snap tolerance around a location.
  double local_length(const Location& l) const {
    if (l.kind == Location::kEdge) return glm::length(uv(l.eb) - uv(l.ea));
    double best = 1e300;
    if (l.kind == Location::kFace) {
      for (auto h : m_mesh.fh_range(l.f)) best = std::min(best, edge_len(h));
    } else {
      for (auto h : m_mesh.voh_range(l.v)) best = std::min(best, edge_len(h));
    }
    return best;
  }

  // Appends a seam location. Three cases merge with the previous one when closer than the snap tolerance,
  // each keeping consecutive seam points on a common face: two points on the same original edge (the
  // new one is dropped), an edge point followed by a vertex of that edge (the vertex replaces it), and a
  // vertex followed by a point on one of its edges (the point is dropped). Interior points never merge:
  // the drawn loop stays exact.
  void emit(const Location& l) {
    if (!m_out.empty()) {
      Location& last = m_out.back();
      if (same_location(m_mesh, last, l)) return;
      const double gap = glm::length(l.uv - last.uv);
      auto same_edge = [](const Location& a, const Location& b) {
        return (a.ea == b.ea && a.eb == b.eb) || (a.ea == b.eb && a.eb == b.ea);
      };
      auto incident = [](const Location& e, VH v) { return e.ea == v || e.eb == v; };
      const bool a = last.kind == Location::kEdge && l.kind == Location::kEdge && same_edge(last, l);
      const bool b = last.kind == Location::kEdge && l.kind == Location::kVertex && incident(last, l.v);
      const bool c = last.kind == Location::kVertex && l.kind == Location::kEdge && incident(l, last.v);
      if ((a || b || c) && m_out.size() > 1 && gap <= snap_radius(std::min(local_length(last), local_length(l)))) {
        note_snap(l.uv, last.uv);
        if (b) last = l;
        return;
      }
      // Consecutive seam points share a face, so their midpoint is on it too: check that it is visible, so
      // a long piece of loop inside one large face cannot pass under an overhang unnoticed.
      Location mid = l;
      mid.uv = 0.5 * (l.uv + last.uv);
      mid.p = 0.5 * (l.p + last.p);
      if (auto ok = visible(mid); !ok) m_midpoint_error = ok.error();
    }
    m_out.push_back(l);
  }

  // Where point q (inside or on face f) sits, snapping to a corner or edge of f when close.
  tl::expected<Location, ScissorError> classify(FH f, glm::dvec2 q, int lp) {
    if (!front_facing(f))
      return err(lp, "loop point " + std::to_string(lp) + " " + fmt_uv(q) + " is on a face seen from behind (a fold)");
    // Corners first.
    for (auto h : m_mesh.fh_range(f)) {
      const VH v = m_mesh.to_vertex_handle(h);
      const double local = std::min(edge_len(h), edge_len(m_mesh.next_halfedge_handle(h)));
      if (glm::length(q - uv(v)) <= snap_radius(local)) {
        Location l = vertex_location(v, lp);
        if (q != l.uv) note_snap(q, l.uv);
        return l;
      }
    }
    // Then the nearest edge within its snap radius (its nearest point: an end where the foot lies beyond it).
    HH nearest;
    double nearest_dist = 1e300, nearest_lambda = 0.0;
    for (auto h : m_mesh.fh_range(f)) {
      const glm::dvec2 a = uv(m_mesh.from_vertex_handle(h)), b = uv(m_mesh.to_vertex_handle(h));
      const double len = glm::length(b - a);
      const double dist = distance_to_segment(q, a, b);
      if (dist <= snap_radius(len) && dist < nearest_dist) {
        nearest = h;
        nearest_dist = dist;
        nearest_lambda = std::clamp(glm::dot(q - a, b - a) / (len * len), 0.0, 1.0);
      }
    }
    if (nearest.is_valid()) {
      Location l = edge_location(nearest, nearest_lambda, lp);
      if (glm::length(l.uv - q) > 0) note_snap(q, l.uv);
      return l;
    }
    Location l;
    l.kind = Location::kFace;
    l.f = f;
    l.uv = q;
    const auto vs = face_vertices(m_mesh, f);
    const glm::dvec2 a = uv(vs[0]), b = uv(vs[1]), c = uv(vs[2]);
    const double area = orient(a, b, c);
    const double w0 = orient(b, c, q) / area, w1 = orient(c, a, q) / area, w2 = 1.0 - w0 - w1;
    l.p = w0 * pos(m_mesh, vs[0]) + w1 * pos(m_mesh, vs[1]) + w2 * pos(m_mesh, vs[2]);
    l.loop_point = lp;
    return l;
  }

  bool inside(FH f, glm::dvec2 q) const {
    const auto vs = face_vertices(m_mesh, f);
    const glm::dvec2 a = uv(vs[0]), b = uv(vs[1]), c = uv(vs[2]);
    const double area = orient(a, b, c);
    const double w0 = orient(b, c, q) / area, w1 = orient(c, a, q) / area, w2 = 1.0 - w0 - w1;
    return w0 >= -kInsideSlack && w1 >= -kInsideSlack && w2 >= -kInsideSlack;
  }

  // Face around vertex v that the direction towards `target` enters; or, when the direction runs along an
  // edge, that edge's outgoing halfedge.
  struct Fan {
    FH face = FH();
    HH along = HH();
    bool found = false;
  };
  Fan fan_face(VH v, glm::dvec2 target) const {
    const glm::dvec2 o = uv(v), d = target - o;
    for (auto h : m_mesh.voh_range(v)) {
      const glm::dvec2 a = uv(m_mesh.to_vertex_handle(h));
      const double scale = glm::dot(a - o, a - o) + glm::dot(d, d);
      const double cr = orient(o, a, o + d);
      if (std::abs(cr) <= kCollinearRelative * scale && glm::dot(a - o, d) > 0) return Fan{FH(), h, true};
    }
    for (auto h : m_mesh.voh_range(v)) {
      const FH f = m_mesh.face_handle(h);
      if (!f.is_valid()) continue;
      const glm::dvec2 a = uv(m_mesh.to_vertex_handle(h));
      const glm::dvec2 b = uv(m_mesh.to_vertex_handle(m_mesh.next_halfedge_handle(h)));
      if (orient(o, a, o + d) > 0 && orient(o, o + d, b) > 0) return Fan{f, HH(), true};
    }
    return Fan{};
  }

  // Where the walk crosses edge h at lambda (from h's from-vertex): on the edge, or snapped to an end — only where
  // that vertex stays within snap_max_mm of the drawn loop (snaps in a row add up).
  Location crossing(HH h, double lambda, int seg) {
    const VH a = m_mesh.from_vertex_handle(h), b = m_mesh.to_vertex_handle(h);
    const double len = edge_len(h);
    const glm::dvec2 x = (1 - lambda) * uv(a) + lambda * uv(b);
    auto near_loop = [&](VH v) { return off_loop(uv(v)) <= m_opt.snap_max_mm; };
    Location next;
    if ((lambda * len <= snap_radius(len) && near_loop(a)) || lambda <= 1e-12)
      next = vertex_location(a, seg);
    else if (((1 - lambda) * len <= snap_radius(len) && near_loop(b)) || lambda >= 1 - 1e-12)
      next = vertex_location(b, seg);
    else
      next = edge_location(h, lambda, seg);
    if (next.kind == Location::kVertex && next.uv != x) note_snap(x, next.uv);
    return next;
  }

  // Walks from `from` to `target` (the next loop point), emitting every location on the way.
  tl::expected<Location, ScissorError> walk(Location from, glm::dvec2 target, int seg) {
    const size_t max_steps = kWalkStepsPerFace * m_mesh.n_faces() + 16;
    FH face;
    HH entry;  // halfedge of `face` we came in through (invalid if none)
    glm::dvec2 A = from.uv;
    for (size_t step = 0; step < max_steps; ++step) {
      if (glm::length(target - A) == 0.0) return m_out.back();
      if (!face.is_valid()) {
        if (from.kind == Location::kVertex) {
          // Target at this vertex (snapped)?
          const Fan fan = fan_face(from.v, target);
          if (!fan.found)
            return err(seg, "loop segment " + std::to_string(seg) + " leaves the panel at " + fmt_uv(A) +
                                " (crosses the outline or a hole)");
          if (fan.along.is_valid()) {
            // Along an existing edge v -> w.
            const VH w = m_mesh.to_vertex_handle(fan.along);
            const glm::dvec2 W = uv(w);
            const double len = glm::length(W - A), t = glm::length(target - A);
            if (len - t > snap_radius(len)) {
              Location l = edge_location(fan.along, t / len, seg);
              if (auto ok = visible(l); !ok) return tl::unexpected(ok.error());
              emit(l);
              return l;
            }
            Location l = vertex_location(w, seg);
            if (std::abs(t - len) <= snap_radius(len) && t != len) note_snap(target, W);
            if (auto ok = visible(l); !ok) return tl::unexpected(ok.error());
            emit(l);
            if (std::abs(t - len) <= snap_radius(len)) return l;
            from = l;
            A = l.uv;
            continue;
          }
          face = fan.face;
          entry = HH();
        } else if (from.kind == Location::kEdge) {
          const HH h = from.h;
          const glm::dvec2 a = uv(m_mesh.from_vertex_handle(h)), b = uv(m_mesh.to_vertex_handle(h));
          const double side = orient(a, b, target);
          const double scale = glm::dot(b - a, b - a) + glm::dot(target - A, target - A);
          if (std::abs(side) <= kCollinearRelative * scale) {
            // Along the edge towards one end.
            const bool forward = glm::dot(target - A, b - a) > 0;
            const VH w = forward ? m_mesh.to_vertex_handle(h) : m_mesh.from_vertex_handle(h);
            const double len = glm::length(uv(w) - A), t = glm::length(target - A);
            if (len - t > snap_radius(len) ||
                (len > 0 && t < len && glm::length(uv(w) - target) > snap_radius(edge_len(h)))) {
              const double lam = glm::dot(target - a, b - a) / glm::dot(b - a, b - a);
              Location l = edge_location(h, std::clamp(lam, 0.0, 1.0), seg);
              emit(l);
              return l;
            }
            Location l = vertex_location(w, seg);
            if (auto ok = visible(l); !ok) return tl::unexpected(ok.error());
            emit(l);
            if (std::abs(t - len) <= snap_radius(len)) {
              if (t != len) note_snap(target, l.uv);
              return l;
            }
            from = l;
            A = l.uv;
            continue;
          }
          const HH into = side > 0 ? h : m_mesh.opposite_halfedge_handle(h);
          face = m_mesh.face_handle(into);
          if (!face.is_valid())
            return err(seg, "loop segment " + std::to_string(seg) + " leaves the panel at " + fmt_uv(A) +
                                " (crosses the outline or a hole)");
          entry = into;
        } else {
          face = from.f;
          entry = HH();
        }
        if (!front_facing(face))
          return err(seg, "loop segment " + std::to_string(seg) + " crosses a fold near " + fmt_uv(A) +
                              " (the surface turns away from the view)");
      }
      // In `face`: does the target lie inside?
      if (inside(face, target)) {
        auto l = classify(face, target, seg);
        if (!l) return l;
        if (auto ok = visible(*l); !ok) return tl::unexpected(ok.error());
        emit(*l);
        return *l;
      }
      // Exit: the edge crossed last along A -> target (excluding the entry edge and edges at a vertex start).
      double best_t = -1, best_lambda = 0;
      HH best_h;
      for (auto h : m_mesh.fh_range(face)) {
        if (entry.is_valid() && h == entry) continue;
        const VH va = m_mesh.from_vertex_handle(h), vb = m_mesh.to_vertex_handle(h);
        if (from.kind == Location::kVertex && (va == from.v || vb == from.v)) continue;
        const glm::dvec2 a = uv(va), b = uv(vb), d = target - A, e = b - a;
        const double den = d.x * e.y - d.y * e.x;
        if (den == 0.0) continue;
        const double t = ((a.x - A.x) * e.y - (a.y - A.y) * e.x) / den;
        const double lam = ((a.x - A.x) * d.y - (a.y - A.y) * d.x) / den;
        if (lam < -1e-9 || lam > 1 + 1e-9) continue;
        if (t > best_t) {
          best_t = t;
          best_lambda = std::clamp(lam, 0.0, 1.0);
          best_h = h;
        }
      }
      if (!best_h.is_valid())
        return err(seg,
                   "loop segment " + std::to_string(seg) + ": lost its way near " + fmt_uv(A) + " (degenerate faces?)");
      const Location next = crossing(best_h, best_lambda, seg);
      if (auto ok = visible(next); !ok) return tl::unexpected(ok.error());
      emit(next);
      A = next.uv;
      if (next.kind == Location::kVertex) {
        from = next;
        face = FH();
        continue;
      }
      // Cross into the neighbour.
      const HH opp = m_mesh.opposite_halfedge_handle(best_h);
      const FH nb = m_mesh.face_handle(opp);
      if (!nb.is_valid())
        return err(seg, "loop segment " + std::to_string(seg) + " leaves the panel at " + fmt_uv(next.uv) +
                            " (crosses the outline or a hole)");
      if (!front_facing(nb))
        return err(seg, "loop segment " + std::to_string(seg) + " crosses a fold near " + fmt_uv(next.uv) +
                            " (the surface turns away from the view)");
      from = next;
      face = nb;
      entry = opp;
    }
    return err(seg, "loop segment " + std::to_string(seg) + ": walk did not finish (degenerate mesh?)");
  }

  const PanelMesh& m_mesh;
  const VisibilityIndex& m_index;
  const ImagingPlane& m_plane;
  const ScissorOptions& m_opt;
  const std::vector<char>& m_exact;
  bool m_exact_here = false;  // the segment being walked is flagged exact: rounding only
  std::vector<Location> m_out;
  double m_cap = 1e300;                   // snap radius cap from the loop's own spacing around the current segment
  glm::dvec2 m_seg_a{0.0}, m_seg_b{0.0};  // the loop segment being walked
  std::optional<ScissorError> m_midpoint_error;  // first hidden seam midpoint, reported after the walk
  // Points this close to a vertex or an edge are on it, to rounding.
  // Closer than this to a vertex or an edge a point snaps: snap_fraction of the local edge length, never beyond
  // snap_max_mm (nor a quarter of the loop's spacing); within rounding (kRoundingSnapRelative) it is on it anyway.
  double snap_radius(double local) const {
    if (m_exact_here) return kRoundingSnapRelative * local;
    return std::min(std::max(kRoundingSnapRelative * local, std::min(m_opt.snap_fraction * local, m_opt.snap_max_mm)),
                    m_cap);
  }
};

}  // namespace

tl::expected<std::vector<glm::dvec2>, ScissorError> prepare_loop(const Loop& loop) {
  std::vector<glm::dvec2> pts;
  for (size_t i = 0; i < loop.points.size(); ++i) {
    const auto& p = loop.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      return tl::unexpected(ScissorError{"loop point " + std::to_string(i) + " is not finite", int(i)});
    if (!pts.empty() && pts.back() == p) continue;
    pts.push_back(p);
  }
  while (pts.size() > 1 && pts.front() == pts.back()) pts.pop_back();
  if (pts.size() < 3) return tl::unexpected(ScissorError{"a loop needs at least three distinct points", -1});
  // Simple polygon.
  const size_t n = pts.size();
  size_t first_bad = n;
  for_each_crossing(pts, [&](size_t i, size_t) {
    first_bad = std::min(first_bad, i);
    return true;
  });
  if (first_bad < n)
    return tl::unexpected(ScissorError{"the loop intersects itself (first at segment " + std::to_string(first_bad) +
                                           ", from " + fmt_uv(pts[first_bad]) + ")",
                                       int(first_bad)});
  double area2 = 0;
  for (size_t i = 0; i < pts.size(); ++i) area2 += orient({0, 0}, pts[i], pts[(i + 1) % pts.size()]);
  if (area2 == 0.0) return tl::unexpected(ScissorError{"the loop encloses no area", 0});
  if (area2 < 0) std::reverse(pts.begin(), pts.end());
  return pts;
}

namespace {

// Re-plans with more segments made exact before every segment is (each round costs one walk of the loop).
constexpr int kMaxReplans = 4;
// Enough segments collected from one seam's crossings to re-plan (a pathological seam stops the sweep there).
constexpr size_t kMaxCrossingSegments = 4096;

// Loop segments whose seam pieces cross or touch another piece of the seam (in projection, where the visible
// layer is one sheet), each with its neighbours; empty when the seam is a simple polygon. `where`: a point of the
// first crossing found.
std::vector<size_t> crossing_segments(const std::vector<Location>& seam, size_t loop_size, glm::dvec2& where) {
  std::vector<glm::dvec2> uvs;
  uvs.reserve(seam.size());
  for (const auto& l : seam) uvs.push_back(l.uv);
  std::vector<size_t> out;
  for_each_crossing(uvs, [&](size_t i, size_t j) {
    if (out.empty()) where = uvs[i];
    for (size_t piece : {i, j})
      for (size_t end : {piece, (piece + 1) % seam.size()})
        for (size_t k : {loop_size - 1, size_t(0), size_t(1)})
          out.push_back((size_t(seam[end].loop_point) + k) % loop_size);
    return out.size() < kMaxCrossingSegments;
  });
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

tl::expected<SeamPlan, ScissorError> plan_seam(const PanelMesh& mesh, const VisibilityIndex& index,
                                               const ScissorOptions& opt, const std::vector<glm::dvec2>& pts) {
  // Snapping can fold the seam over itself where the loop's two sides come closer than a snap (a thin band, an
  // acute corner next to a crossing): the segments there are planned again without snapping, until the seam is
  // simple, or nothing more can be made exact.
  std::vector<char> exact(pts.size(), 0);
  for (int round = 0;; ++round) {
    if (round == kMaxReplans) std::fill(exact.begin(), exact.end(), 1);
    Planner planner(mesh, index, opt, exact);
    auto plan = planner.plan(pts);
    if (!plan) return tl::unexpected(plan.error());
    glm::dvec2 where{0.0};
    const std::vector<size_t> crossing = crossing_segments(*plan, pts.size(), where);
    bool changed = false;
    for (size_t s : crossing) {
      changed = changed || !exact[s];
      exact[s] = 1;
    }
    if (crossing.empty())
      return SeamPlan{std::move(*plan), planner.largest_snap, planner.snapped, std::move(planner.tight_spots)};
    if (!changed || round == kMaxReplans)
      return tl::unexpected(ScissorError{"the seam would cross itself near " + fmt_uv(where) +
                                             " even unsnapped (the loop is too thin there for this mesh)",
                                         int(crossing.front())});
  }
}

}  // namespace tapeline::geometry::scissor_steps
