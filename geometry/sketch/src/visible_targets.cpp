// The sketch's target curves: feature curves projected onto the imaging plane, split into their visible runs
// (see sketch.hpp). Supports: open and closed curves, curves hidden in several places, no mesh (all visible).
// Does not support: partial visibility within one segment of a curve (a run starts and ends at curve points; the
// curves' ~1 mm spacing bounds the error).
#include "tapeline/geometry/sketch/sketch.hpp"

#include <algorithm>

namespace tapeline::geometry {

namespace {

// visible[i]: no surface in front of point i.
std::vector<bool> point_visibility(const FeatureCurve& c, const ImagingPlane& plane, const PanelMesh* mesh,
                                   const VisibilityIndex* index, double tolerance) {
  std::vector<bool> visible(c.points.size(), true);
  if (!mesh || !index) return visible;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const auto hit = index->first_hit(*mesh, plane.to_plane(c.points[i]));
    visible[i] = !hit || hit->depth >= plane.depth(c.points[i]) - tolerance;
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
    const auto visible = point_visibility(c, plane, mesh, index, o.occlusion_tolerance_mm);
    std::size_t runs = 0;
    const auto hidden = std::find(visible.begin(), visible.end(), false);
    if (hidden == visible.end()) {  // all of it shows
      std::vector<glm::dvec2> uv;
      for (const auto& p : c.points) uv.push_back(plane.to_plane(p));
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
        run.push_back(plane.to_plane(c.points[i]));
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
