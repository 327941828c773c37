#include "tapeline/engine/renderer.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace tapeline::engine {
namespace {
glm::vec3 corner(const Bounds& b, int i) {
  return {(i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z};
}
// Vulkan clip space has y pointing down and depth 0..1 (GLM_FORCE_DEPTH_ZERO_TO_ONE is set for the engine).
glm::mat4 flip_y(glm::mat4 m) {
  m[1][1] = -m[1][1];
  return m;
}
}  // namespace

Camera imaging_plane_camera(const Bounds& bounds, glm::vec3 right, glm::vec3 up, glm::vec3 forward, float aspect,
                            float margin) {
  right = glm::normalize(right);
  up = glm::normalize(up);
  forward = glm::normalize(forward);
  const glm::vec3 center = 0.5f * (bounds.min + bounds.max);
  float umin = 1e30f, umax = -1e30f, vmin = 1e30f, vmax = -1e30f, dmin = 1e30f, dmax = -1e30f;
  for (int i = 0; i < 8; ++i) {
    glm::vec3 p = corner(bounds, i) - center;
    umin = std::min(umin, glm::dot(p, right));
    umax = std::max(umax, glm::dot(p, right));
    vmin = std::min(vmin, glm::dot(p, up));
    vmax = std::max(vmax, glm::dot(p, up));
    dmin = std::min(dmin, glm::dot(p, forward));
    dmax = std::max(dmax, glm::dot(p, forward));
  }
  float half_w = 0.5f * (umax - umin), half_h = 0.5f * (vmax - vmin);
  const float cu = 0.5f * (umax + umin), cv = 0.5f * (vmax + vmin);
  half_w = std::max(half_w, 1e-3f) * (1.0f + margin);
  half_h = std::max(half_h, 1e-3f) * (1.0f + margin);
  if (half_w / half_h < aspect)
    half_w = half_h * aspect;
  else
    half_h = half_w / aspect;
  const float depth = std::max(dmax - dmin, 1e-3f);
  const glm::vec3 target = center + cu * right + cv * up;
  const glm::vec3 eye = target + (dmin - depth) * forward;
  Camera cam;
  cam.view = glm::lookAt(eye, eye + forward, up);
  cam.proj = flip_y(glm::ortho(-half_w, half_w, -half_h, half_h, 0.5f * depth, 2.5f * depth + 1.0f));
  cam.to_viewer = -forward;
  cam.up = up;
  return cam;
}

Camera orbit_camera(const Bounds& bounds, float azimuth_deg, float elevation_deg, glm::vec3 up, glm::vec3 forward,
                    float aspect, float fov_y_deg) {
  up = glm::normalize(up);
  forward = glm::normalize(forward - glm::dot(forward, up) * up);
  const glm::vec3 center0 = 0.5f * (bounds.min + bounds.max);
  const float radius = std::max(0.5f * glm::length(bounds.max - bounds.min), 1e-3f);
  const float az = glm::radians(azimuth_deg), el = glm::radians(elevation_deg);
  const glm::vec3 right = glm::cross(forward, up);
  // Looking direction: forward turned by azimuth about up, then tilted down by elevation.
  const glm::vec3 look_flat = std::cos(az) * forward + std::sin(az) * right;
  const glm::vec3 look = glm::normalize(std::cos(el) * look_flat - std::sin(el) * up);
  const float fov = glm::radians(fov_y_deg);
  const float ty = std::tan(0.5f * fov), tx = ty * aspect;
  glm::vec3 cam_up = std::abs(glm::dot(look, up)) > 0.999f ? forward : up;
  const glm::vec3 cam_right = glm::normalize(glm::cross(look, cam_up));
  const glm::vec3 cam_up_ortho = glm::cross(cam_right, look);
  // Aim at the middle of the box's extent across the view, then fit its corners (not its bounding sphere)
  // into the frustum, with a small margin.
  float xlo = 1e30f, xhi = -1e30f, ylo = 1e30f, yhi = -1e30f;
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 p = corner(bounds, i) - center0;
    xlo = std::min(xlo, glm::dot(p, cam_right));
    xhi = std::max(xhi, glm::dot(p, cam_right));
    ylo = std::min(ylo, glm::dot(p, cam_up_ortho));
    yhi = std::max(yhi, glm::dot(p, cam_up_ortho));
  }
  const glm::vec3 center = center0 + 0.5f * (xlo + xhi) * cam_right + 0.5f * (ylo + yhi) * cam_up_ortho;
  float dist = 1e-3f;
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 p = corner(bounds, i) - center;
    const float x = std::abs(glm::dot(p, cam_right)), y = std::abs(glm::dot(p, cam_up_ortho)), z = glm::dot(p, look);
    dist = std::max({dist, x / tx - z, y / ty - z});
  }
  dist *= 1.06f;
  const glm::vec3 eye = center - look * dist;
  Camera cam;
  cam.view = glm::lookAt(eye, center, cam_up);
  cam.proj = flip_y(glm::perspective(fov, aspect, std::max(dist - 2.0f * radius, dist * 0.01f), dist + 2.0f * radius));
  cam.to_viewer = -look;
  cam.up = glm::normalize(cam_up - glm::dot(cam_up, look) * look);
  return cam;
}

}  // namespace tapeline::engine
