// Tight spots of a planned seam (see plan_loop.hpp): where the seam meets a constraint — a mesh edge it crosses
// or passes through, or the loop's own other side at a corner — at under the angle bound. No triangulation can
// keep every face at or above the bound inside such a wedge, so the seam may move there: onto an end of the
// crossed edge, within snap_max_mm of the drawn loop, when that widens the smallest angle around it.
// Supports: crossings (snapped to an edge end), vertices and corners (reported: nothing to snap to that helps).
// Does not support: snapping a crossing onto a vertex the seam already passes through or onto the outline
// (reported instead); a seam running nearly along an edge stays tight at that edge's end too (reported).
#include "plan_loop.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <unordered_set>

namespace tapeline::geometry::scissor_steps {

namespace {

// Directions closer than this (degrees) run along each other (a seam along an edge, not a wedge between them).
constexpr double kAlongDeg = 1e-6;

double angle_deg(glm::dvec3 a, glm::dvec3 b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)) * 180.0 / kPi;
}

class TightSpotFinder {
 public:
  TightSpotFinder(const PanelMesh& mesh, const ImagingPlane& plane, const ScissorOptions& opt,
                  const std::vector<glm::dvec2>& loop, const std::vector<char>& exact, std::vector<Location>& seam)
      : m_mesh(mesh), m_plane(plane), m_opt(opt), m_loop(loop), m_exact(exact), m_seam(seam) {}

  // The smallest angle at seam location i between the seam's two pieces there and every constraint at it (the
  // crossed edge's halves, a vertex's edges), degrees; 180 where nothing is tight.
  [[nodiscard]] double angle_at(size_t i) const { return angle_with(m_seam[i], prev(i).p, next(i).p); }

  // Snaps what can be snapped; returns the spots left tight.
  std::vector<ScissorResult::TightSpot> settle(double& largest_snap, size_t& snapped) {
    std::vector<ScissorResult::TightSpot> tight;
    for (const auto& s : m_seam)
      if (s.kind == Location::kVertex) m_on_seam.insert(s.v.idx());
    for (size_t i = 0; i < m_seam.size(); ++i) {
      const double here = angle_at(i);
      if (here >= m_opt.min_angle_deg) continue;
      const bool may_snap = m_seam[i].kind == Location::kEdge && !m_exact[size_t(m_seam[i].loop_point)];
      if (may_snap && try_snap(i, largest_snap, snapped)) {
        if (angle_at(i) >= m_opt.min_angle_deg) continue;
      }
      tight.push_back({m_seam[i].uv, angle_at(i), m_seam[i].loop_point});
    }
    return tight;
  }

 private:
  const Location& prev(size_t i) const { return m_seam[(i + m_seam.size() - 1) % m_seam.size()]; }
  const Location& next(size_t i) const { return m_seam[(i + 1) % m_seam.size()]; }
  glm::dvec3 at(VH v) const { return pos(m_mesh, v); }

  double angle_with(const Location& l, glm::dvec3 before, glm::dvec3 after) const {
    std::vector<glm::dvec3> seam_dirs, constraints;
    for (const glm::dvec3 q : {before, after})
      if (q != l.p) seam_dirs.push_back(q - l.p);
    if (l.kind == Location::kEdge) {
      constraints = {at(l.ea) - l.p, at(l.eb) - l.p};
    } else if (l.kind == Location::kVertex) {
      for (auto w : m_mesh.vv_range(l.v)) constraints.push_back(at(w) - l.p);
    }
    double best = 180.0;
    auto consider = [&](glm::dvec3 a, glm::dvec3 b) {
      const double d = angle_deg(a, b);
      if (d > kAlongDeg) best = std::min(best, d);
    };
    for (size_t s = 0; s < seam_dirs.size(); ++s) {
      for (const auto& c : constraints) consider(seam_dirs[s], c);
      for (size_t t = s + 1; t < seam_dirs.size(); ++t) consider(seam_dirs[s], seam_dirs[t]);
    }
    return best;
  }

  // Moves crossing i onto the nearer usable end of its edge when that raises the smallest angle around it.
  bool try_snap(size_t i, double& largest_snap, size_t& snapped) {
    const Location l = m_seam[i];
    const double before = std::min({angle_at(i), angle_with(prev(i), prev(prev_index(i)).p, l.p),
                                    angle_with(next(i), l.p, next(next_index(i)).p)});
    const double spacing = std::min(glm::length(l.uv - prev(i).uv), glm::length(l.uv - next(i).uv));
    const double cap = std::min(m_opt.snap_max_mm - off_loop(l), kLoopSpacingSnapFraction * spacing);
    double best_gain = before;
    std::optional<Location> best;
    for (const VH a : {l.ea, l.eb}) {
      const glm::dvec2 a_uv = m_plane.to_plane(at(a));
      const double d = glm::length(a_uv - l.uv);
      if (d > cap || m_mesh.is_boundary(a) || m_on_seam.count(a.idx())) continue;
      Location v;
      v.kind = Location::kVertex;
      v.v = a;
      v.uv = a_uv;
      v.p = at(a);
      v.loop_point = l.loop_point;
      const double after =
          std::min({angle_with(v, prev(i).p, next(i).p), angle_with(prev(i), prev(prev_index(i)).p, v.p),
                    angle_with(next(i), v.p, next(next_index(i)).p)});
      if (after > best_gain) {
        best_gain = after;
        best = v;
      }
    }
    if (!best) return false;
    largest_snap = std::max(largest_snap, glm::length(best->uv - l.uv) + off_loop(l));
    ++snapped;
    m_seam[i] = *best;
    m_on_seam.insert(best->v.idx());
    return true;
  }
  // Distance of a seam location from the drawn loop segment it belongs to (and its neighbours).
  double off_loop(const Location& l) const {
    const size_t n = m_loop.size();
    double best = 1e300;
    for (size_t k : {size_t(l.loop_point) + n - 1, size_t(l.loop_point), size_t(l.loop_point) + 1})
      best = std::min(best, distance_to_segment(l.uv, m_loop[k % n], m_loop[(k + 1) % n]));
    return best;
  }
  size_t prev_index(size_t i) const { return (i + m_seam.size() - 1) % m_seam.size(); }
  size_t next_index(size_t i) const { return (i + 1) % m_seam.size(); }

  const PanelMesh& m_mesh;
  const ImagingPlane& m_plane;
  const ScissorOptions& m_opt;
  const std::vector<glm::dvec2>& m_loop;  // the drawn loop, prepared (plan_seam's points)
  const std::vector<char>& m_exact;       // per loop segment: nothing on it may snap
  std::vector<Location>& m_seam;
  std::unordered_set<int> m_on_seam;  // vertices the seam passes through
};

}  // namespace

std::vector<ScissorResult::TightSpot> settle_tight_spots(const PanelMesh& mesh, const ImagingPlane& plane,
                                                         const ScissorOptions& opt, const std::vector<glm::dvec2>& loop,
                                                         const std::vector<char>& exact, std::vector<Location>& seam,
                                                         double& largest_snap, size_t& snapped) {
  if (seam.size() < 3 || loop.size() < 3) return {};
  assert(exact.size() == loop.size());
  TightSpotFinder finder(mesh, plane, opt, loop, exact, seam);
  return finder.settle(largest_snap, snapped);
}

}  // namespace tapeline::geometry::scissor_steps
