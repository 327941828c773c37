// A uniform 3-D grid of items with bounding boxes (faces, centroids), for nearest-item searches.
// Supports: any extent (at most ~2M cells: the cell grows to fit). Does not support: items added after build.
#pragma once

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tapeline::geometry::detail {

// Uniform 3-D grid of items with bounding boxes.
struct Grid3 {
  glm::dvec3 lo{0.0};
  double cell = 1.0;
  int nx = 1, ny = 1, nz = 1;
  std::vector<uint32_t> start, items;
  [[nodiscard]] int ix(double v, double o) const { return int(std::floor((v - o) / cell)); }
  [[nodiscard]] glm::ivec3 at(const glm::dvec3& p) const {
    return {std::clamp(ix(p.x, lo.x), 0, nx - 1), std::clamp(ix(p.y, lo.y), 0, ny - 1),
            std::clamp(ix(p.z, lo.z), 0, nz - 1)};
  }
  [[nodiscard]] std::size_t id(int x, int y, int z) const {
    return (std::size_t(z) * std::size_t(ny) + std::size_t(y)) * std::size_t(nx) + std::size_t(x);
  }
  // f(cell id) for the cells a..b (inclusive), z slowest, x fastest.
  template <typename F>
  void for_each_cell(const glm::ivec3& a, const glm::ivec3& b, F&& f) const {
    for (int z = a.z; z <= b.z; ++z)
      for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) f(id(x, y, z));
  }
  template <typename Box>
  void build(std::size_t n, const glm::dvec3& bmin, const glm::dvec3& bmax, double c, Box&& box) {
    lo = bmin;
    const glm::dvec3 ext = bmax - bmin;
    // At most ~2M cells.
    cell = std::max({c, std::cbrt(std::max(ext.x * ext.y * ext.z, 1e-9) / 2e6), 1e-9});
    nx = std::max(1, int(ext.x / cell) + 1);
    ny = std::max(1, int(ext.y / cell) + 1);
    nz = std::max(1, int(ext.z / cell) + 1);
    start.assign(std::size_t(nx) * std::size_t(ny) * std::size_t(nz) + 1, 0);
    auto each = [&](std::size_t i, auto&& f) {
      glm::dvec3 a, b;
      box(i, a, b);
      for_each_cell(at(a), at(b), f);
    };
    for (std::size_t i = 0; i < n; ++i) each(i, [&](std::size_t k) { ++start[k + 1]; });
    for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
    items.resize(start.back());
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) each(i, [&](std::size_t k) { items[fill[k]++] = uint32_t(i); });
  }
};

}  // namespace tapeline::geometry::detail
