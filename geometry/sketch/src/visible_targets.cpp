// The sketch's target curves: feature curves projected onto the imaging plane, split into their visible runs
// (see sketch.hpp). Supports: open and closed curves, curves hidden in several places, no mesh (all visible).
// Does not support: partial visibility within one segment of a curve (a run starts and ends at curve points; the
// curves' ~1 mm spacing bounds the error).
#include "tapeline/geometry/sketch/sketch.hpp"

#include <algorithm>
#include <cmath>

namespace tapeline::geometry {

namespace {

// A curve on a silhouette (the foot of a wall seen edge-on, as a step of a CAD part seen from above) is met by its
// own view ray at the wall's top edge; from its open side it shows. Rays this far either side of it across the
// curve's direction on the plane look there too: where one of them first meets a surface at the point's own depth
// (within the tolerance: a surface beside the curve sloping at up to atan(tolerance / this), 84 degrees), that
// surface is the curve's own and the point shows. A probe that meets nothing says nothing: beyond the part's outline
// the bottom edge of a wall seen edge-on stays hidden behind its top edge, which its own ray meets, mm.
constexpr double kSilhouetteProbeMm = 0.05;

// visible[i]: no surface in front of point i along its own view ray, or its own surface met by a probe beside it.
// uv: the curve's points on the plane.
std::vector<bool> point_visibility(const FeatureCurve& c, const std::vector<glm::dvec2>& uv, const ImagingPlane& plane,
                                   const PanelMesh* mesh, const VisibilityIndex* index, double tolerance) {
  const std::size_t n = c.points.size();
  std::vector<bool> visible(n, true);
  if (!mesh || !index) return visible;
  auto seen_at = [&](glm::dvec2 at, double depth) {
    const auto hit = index->first_hit(*mesh, at);
    return !hit || hit->depth >= depth - tolerance;
  };
  auto own_surface_beside = [&](glm::dvec2 at, double depth) {
    const auto hit = index->first_hit(*mesh, at);
    return hit && std::abs(hit->depth - depth) <= tolerance;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double depth = plane.depth(c.points[i]);
    if (seen_at(uv[i], depth)) continue;
    const std::size_t before = i > 0 ? i - 1 : (c.closed ? n - 1 : i), after = i + 1 < n ? i + 1 : (c.closed ? 0 : i);
    const glm::dvec2 t = uv[after] - uv[before];
    const double tl = glm::length(t);
    if (!(tl > 0)) {
      visible[i] = false;
      continue;
    }
    const glm::dvec2 across = kSilhouetteProbeMm * glm::dvec2(-t.y, t.x) / tl;
    visible[i] = own_surface_beside(uv[i] + across, depth) || own_surface_beside(uv[i] - across, depth);
  }
  return visible;
}

void add_run(const FeatureCurve& c, const std::vector<glm::dvec2>& uv, bool closed, std::size_t& runs,
             const VisibleTargetOptions& o, std::vector<TargetCurve>& out) {
  if (uv.size() < 2) return;
  PlanarCurve curve = polyline_curve(drop_collinear_points(uv, o.collinear_tolerance_mm), closed);
  if (curve.pieces.empty() || curve.length() < o.min_run_mm) return;
  out.push_back({.feature_id = c.id, .type = c.type, .run = runs++, .curve = std::move(curve)});
}

}  // namespace

std::vector<TargetCurve> visible_targets(const FeatureCurveSet& set, const ImagingPlane& plane, const PanelMesh* mesh,
                                         const VisibilityIndex* index, const VisibleTargetOptions& o) {
  std::vector<TargetCurve> out;
  for (const auto& c : set.curves) {
    const std::size_t n = c.points.size();
    if (n < 2) continue;
    std::vector<glm::dvec2> uv(n);
    for (std::size_t i = 0; i < n; ++i) uv[i] = plane.to_plane(c.points[i]);
    const auto visible = point_visibility(c, uv, plane, mesh, index, o.occlusion_tolerance_mm);
    std::size_t runs = 0;
    const auto hidden = std::find(visible.begin(), visible.end(), false);
    if (hidden == visible.end()) {  // all of it shows
      add_run(c, uv, c.closed, runs, o, out);
      continue;
    }
    // Walk from a hidden point (closed curves: once round), cutting at every hidden point.
    const std::size_t first = c.closed ? std::size_t(hidden - visible.begin()) : 0;
    const std::size_t steps = c.closed ? n + 1 : n;
    std::vector<glm::dvec2> run;
    for (std::size_t k = 0; k < steps; ++k) {
      const std::size_t i = (first + k) % n;
      if (visible[i]) {
        run.push_back(uv[i]);
        continue;
      }
      add_run(c, run, false, runs, o, out);
      run.clear();
    }
    add_run(c, run, false, runs, o, out);
  }
  return out;
}

}  // namespace tapeline::geometry
