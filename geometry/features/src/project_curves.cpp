// Feature curves on the imaging plane: each curve's points projected, with the way back to the surface.
// Supports: open and closed curves, single points. Does not support: occlusion (depth_mm is kept for the
// caller to decide what is visible).
#include "tapeline/geometry/features/feature_curves.hpp"

#include "feature_common.hpp"

#include <algorithm>
#include <cassert>

namespace tapeline::geometry {

using feature_steps::kInf;

std::vector<ProjectedCurve> project_curves(const FeatureCurveSet& set, const ImagingPlane& plane) {
  std::vector<ProjectedCurve> out;
  for (const auto& c : set.curves) {
    ProjectedCurve p{.id = c.id, .type = c.type, .closed = c.closed, .uv = {}, .points3d = c.points, .depth_mm = {}};
    for (const auto& q : c.points) {
      p.uv.push_back(plane.to_plane(q));
      p.depth_mm.push_back(plane.depth(q));
    }
    out.push_back(std::move(p));
  }
  return out;
}

glm::dvec3 ProjectedCurve::lift(double t) const {
  assert(!uv.empty() && uv.size() == points3d.size());
  if (uv.size() == 1) return points3d[0];
  std::vector<double> s(uv.size(), 0.0);
  for (std::size_t i = 1; i < uv.size(); ++i) s[i] = s[i - 1] + glm::length(uv[i] - uv[i - 1]);
  const double target = std::clamp(t, 0.0, 1.0) * s.back();
  const auto it = std::lower_bound(s.begin(), s.end(), target);
  const std::size_t j = std::max<std::size_t>(1, std::size_t(it - s.begin()));
  if (j >= s.size()) return points3d.back();
  const double span = s[j] - s[j - 1];
  const double w = span > 0 ? (target - s[j - 1]) / span : 0.0;
  return glm::mix(points3d[j - 1], points3d[j], w);
}

glm::dvec3 ProjectedCurve::lift_nearest(glm::dvec2 q) const {
  assert(!uv.empty());
  double best = kInf;
  glm::dvec3 out = points3d[0];
  const std::size_t n = uv.size();
  const std::size_t segs = closed ? n : n - 1;
  if (n == 1) return out;
  for (std::size_t i = 0; i < segs; ++i) {
    const std::size_t j = (i + 1) % n;
    const glm::dvec2 ab = uv[j] - uv[i];
    const double l2 = glm::dot(ab, ab);
    const double t = l2 > 0 ? std::clamp(glm::dot(q - uv[i], ab) / l2, 0.0, 1.0) : 0.0;
    const double d = glm::length(q - (uv[i] + t * ab));
    if (d < best) {
      best = d;
      out = glm::mix(points3d[i], points3d[j], t);
    }
  }
  return out;
}

}  // namespace tapeline::geometry
