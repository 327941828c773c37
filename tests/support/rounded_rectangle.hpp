// A rounded rectangle on the imaging plane as a closed polygon, for loop tests and benchmarks.
#pragma once

#include <glm/glm.hpp>

#include <cmath>
#include <numbers>
#include <vector>

namespace tapeline::test {

// The rectangle lo..hi (mm) with corners rounded to radius r, counter-clockwise from the bottom right, a point
// every `step` mm (last point not repeated).
inline std::vector<glm::dvec2> rounded_rectangle(glm::dvec2 lo, glm::dvec2 hi, double r, double step) {
  constexpr double kPi = std::numbers::pi;
  std::vector<glm::dvec2> out;
  const glm::dvec2 c[4] = {{hi.x - r, lo.y + r}, {hi.x - r, hi.y - r}, {lo.x + r, hi.y - r}, {lo.x + r, lo.y + r}};
  for (int k = 0; k < 4; ++k) {
    const double a0 = -kPi / 2 + k * kPi / 2;
    for (double a = 0; a < kPi / 2; a += step / r)
      out.push_back(c[k] + r * glm::dvec2(std::cos(a0 + a), std::sin(a0 + a)));
    const glm::dvec2 from = c[k] + r * glm::dvec2(std::cos(a0 + kPi / 2), std::sin(a0 + kPi / 2));
    const glm::dvec2 to = c[(k + 1) % 4] + r * glm::dvec2(std::cos(a0 + kPi / 2), std::sin(a0 + kPi / 2));
    const double len = glm::length(to - from);
    for (double s = 0; s < len; s += step) out.push_back(from + (s / len) * (to - from));
  }
  return out;
}

}  // namespace tapeline::test
