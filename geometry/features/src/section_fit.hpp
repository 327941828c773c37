// Cross-section fit in positions, the scan path's crease and fillet locator: the section's points (s across
// the border, h along the flat side's normal, w weight) are fitted by line – circular arc – line,
// tangent-continuous (a fillet of radius r between two flat sides; r = 0 is a crease). Normals, being
// derivatives of noisy positions, place the breakpoints to about a face width; the positions place them to a
// fraction of the noise. Started from the normal profile's breakpoints e1 < e2 (the ramp). Lines are
// total-least-squares fits of the points before T1 and after T2 within `reach` of them; r minimises the
// summed squared distances over the window (coarse scan, then golden section), and the lines are refitted
// with the new tangent points (three rounds).
// Supports: weighted points in any order. Does not support: sides with fewer than 4 points or spanning less
// than a quarter of `reach` (not ok), turns under 5 degrees or over 175 (not ok).
#pragma once

#include <glm/glm.hpp>

#include <vector>

namespace tapeline::geometry::feature_steps {

struct SectionFit {
  bool ok = false;
  glm::dvec2 t1{0.0}, t2{0.0}, corner{0.0};  // tangent points and the lines' intersection, (s, h) mm
  double radius = 0.0;                       // mm
  double turn = 0.0;                         // angle between the lines, rad
  double corner_gain = 0.0;                  // F statistic of the arc over a sharp corner (r = 0): the drop
                                             //   in squared residuals per the residual variance; small when
                                             //   the arc explains the section no better than the corner
};

// pts: (s, h, weight) with s, h in mm; e1 < e2: the ramp's ends, mm; reach: each side's window, mm.
SectionFit fit_section(const std::vector<glm::dvec3>& pts, double e1, double e2, double reach);

}  // namespace tapeline::geometry::feature_steps
