// The extraction's last step, shared by both paths: optional smoothing (re-projected onto the mesh), crease
// chains' segments split to merge_distance_mm,
// duplicates merged (outlines first, then longest first; stretches within merge_distance_mm of accepted
// curves go, the pieces left reaching to the covered point beside them), fragments shorter than
// min_length_mm dropped, ids assigned in that order.
// Supports: open and closed curves, curves covered in several stretches. Does not support: merging curves
// of different types into one (the first accepted wins the stretch).
#pragma once

#include "tapeline/geometry/features/feature_curves.hpp"

#include <glm/glm.hpp>

#include <vector>

namespace tapeline::geometry::feature_steps {

// A curve before clean-up: mm on (or near) the mesh.
struct RawCurve {
  std::vector<glm::dvec3> points;
  bool closed = false;
  FeatureCurveType type = FeatureCurveType::fillet_boundary;
  double radius = 0.0;
  bool exact = false;       // a chain of the mesh's own edges (creases): never smoothed, merged right after outlines
  double network_mm = 0.0;  // exact: the length of the crease network it is part of (min_length_mm applies to it), mm
};

// Appends the surviving curves to set.curves. closest: smooth and re-project (null: keep the points).
void finish_curves(std::vector<RawCurve>& curves, const FeatureOptions& o, FeatureCurveSet& set,
                   const ClosestPointIndex* closest);

}  // namespace tapeline::geometry::feature_steps
