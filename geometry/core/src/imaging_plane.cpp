#include "tapeline/geometry/core/imaging_plane.hpp"

#include <cmath>
#include <sstream>

namespace tapeline::geometry {

tl::expected<void, std::string> check_plane(const ImagingPlane& plane, const PlaneCheckOptions& options) {
  const double tol = options.orthonormal_tolerance;
  auto finite = [](const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
  if (!finite(plane.origin) || !finite(plane.right) || !finite(plane.up) || !finite(plane.forward))
    return tl::unexpected(std::string("plane has a non-finite component"));
  struct Named {
    const char* name;
    glm::dvec3 v;
  };
  for (const Named& n : {Named{"right", plane.right}, Named{"up", plane.up}, Named{"forward", plane.forward}}) {
    if (std::abs(glm::length(n.v) - 1.0) > tol) {
      std::ostringstream os;
      os << "plane." << n.name << " is not unit length (|" << n.name << "| = " << glm::length(n.v) << ")";
      return tl::unexpected(os.str());
    }
  }
  const double ru = glm::dot(plane.right, plane.up), rf = glm::dot(plane.right, plane.forward),
               uf = glm::dot(plane.up, plane.forward);
  if (std::abs(ru) > tol || std::abs(rf) > tol || std::abs(uf) > tol) {
    std::ostringstream os;
    os << "plane axes are not orthogonal (right·up = " << ru << ", right·forward = " << rf << ", up·forward = " << uf
       << ")";
    return tl::unexpected(os.str());
  }
  if (!options.allow_left_handed && is_left_handed(plane))
    return tl::unexpected(
        std::string("plane axes are mirrored: right × up must point back at the viewer (= -forward)"));
  return {};
}

bool is_left_handed(const ImagingPlane& plane) {
  return glm::dot(glm::cross(plane.right, plane.up), plane.forward) > 0.0;
}

}  // namespace tapeline::geometry
