// The imaging plane: the driver's-view plane on which strokes, projected feature curves and loops live.
// One small value type shared by strokes, loops, the loop file and the driver's-view camera.
#pragma once

#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <string>

namespace tapeline::geometry {

struct ImagingPlane {
  glm::dvec3 origin{0.0};              // mm, world
  glm::dvec3 right{1.0, 0.0, 0.0};     // unit
  glm::dvec3 up{0.0, 1.0, 0.0};        // unit
  glm::dvec3 forward{0.0, 0.0, -1.0};  // unit, the view direction (driver looks along it)

  // World point -> (u, v) on the plane (mm).
  [[nodiscard]] glm::dvec2 to_plane(const glm::dvec3& p) const {
    const glm::dvec3 d = p - origin;
    return {glm::dot(d, right), glm::dot(d, up)};
  }
  // World point -> depth along forward from the plane (mm); larger is farther from the viewer.
  [[nodiscard]] double depth(const glm::dvec3& p) const { return glm::dot(p - origin, forward); }
  // (u, v) -> world point on the plane.
  [[nodiscard]] glm::dvec3 from_plane(const glm::dvec2& uv) const { return origin + uv.x * right + uv.y * up; }
};

struct PlaneCheckOptions {
  double orthonormal_tolerance = 1e-6;  // |dot| and ||len|-1| allowed, dimensionless
  bool allow_left_handed = false;       // accept right × up = +forward too (loop files from other tools)
};

// Succeeds when right, up, forward are unit, mutually orthogonal and form a right-handed camera frame:
// right × up = -forward (x right, y up, looking down -z, as in OpenGL); with allow_left_handed, either hand.
tl::expected<void, std::string> check_plane(const ImagingPlane& plane, const PlaneCheckOptions& options = {});

// right × up points along +forward (a mirrored camera frame; the points origin + u·right + v·up are as well
// defined as in a right-handed one).
[[nodiscard]] bool is_left_handed(const ImagingPlane& plane);

}  // namespace tapeline::geometry
