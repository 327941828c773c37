// Tests of project_loop.hpp on the bundled panel: a loop round the centre stack lands on the mesh between its
// points, with every edge crossing; loops off the panel and behind the hood (an oblique view) are reported.
#include "tapeline/geometry/sketch/project_loop.hpp"

#include "tapeline/geometry/mesh/mesh_io.hpp"

#include "rounded_rectangle.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

using namespace tapeline::geometry;
namespace fs = std::filesystem;
using tapeline::test::rounded_rectangle;

namespace {

constexpr double kPi = std::numbers::pi;
// The bound: the projected loop lies on the surface between its points, mm.
constexpr double kOnSurfaceMm = 0.01;

const PanelMesh& bundled_panel() {
  static const PanelMesh mesh = [] {
    auto loaded = load_mesh((fs::path(tapeline::test::kSourceDir) / "assets/panel/panel.ply").string());
    EXPECT_TRUE(loaded) << loaded.error();
    return std::move(loaded->mesh);
  }();
  return mesh;
}

// Worst distance between the projected polyline and the surface under it: 8 points on every piece.
double worst_off_surface(const PanelMesh& mesh, const VisibilityIndex& index, const ProjectedLoop& p) {
  double worst = 0.0;
  for (std::size_t k = 0; k < p.points.size(); ++k) {
    const std::size_t m = (k + 1) % p.points.size();
    for (int i = 0; i <= 8; ++i) {
      const double t = i / 8.0;
      const auto s = surface_point(mesh, index, glm::mix(p.uv[k], p.uv[m], t));
      if (!s) return std::numeric_limits<double>::infinity();
      worst = std::max(worst, glm::length(*s - glm::mix(p.points[k], p.points[m], t)));
    }
  }
  return worst;
}

}  // namespace

TEST(ProjectLoop, LoopAroundTheCentreStackLiesOnTheMesh) {
  const PanelMesh& mesh = bundled_panel();
  const VisibilityIndex index(mesh, ImagingPlane{});
  // Fig. 10: a rounded rectangle 15 mm outside the centre stack's outer fillet, over its wall and plateau edge.
  for (const double step : {0.5, 2.0, 10.0}) {
    const auto loop = rounded_rectangle({-105, 105}, {145, 325}, 60, step);
    const auto p = project_loop(mesh, index, loop);
    ASSERT_TRUE(p) << p.error();
    EXPECT_TRUE(p->misses.empty()) << p->misses.front().reason;
    EXPECT_GT(p->edge_crossings, 100u);
    EXPECT_EQ(p->points.size(), loop.size() + p->edge_crossings);
    const double worst = worst_off_surface(mesh, index, *p);
    std::printf("step %.1f: %zu points, %zu crossings, worst %.2e mm\n", step, p->points.size(), p->edge_crossings,
                worst);
    EXPECT_LE(worst, kOnSurfaceMm) << "step " << step;
  }
  // Half on the stack: a loop up its wall and fillets onto its plateau and back.
  const auto over = rounded_rectangle({-150, 180}, {0, 250}, 20, 3.0);
  const auto q = project_loop(mesh, index, over);
  ASSERT_TRUE(q);
  EXPECT_TRUE(q->misses.empty());
  EXPECT_LE(worst_off_surface(mesh, index, *q), kOnSurfaceMm);
}

TEST(ProjectLoop, ReportsLoopsOffThePanel) {
  const PanelMesh& mesh = bundled_panel();
  const VisibilityIndex index(mesh, ImagingPlane{});
  // The panel spans y 0..420: a loop reaching 40 mm above its top edge.
  const auto loop = rounded_rectangle({500, 300}, {650, 460}, 20, 2.0);
  const auto p = project_loop(mesh, index, loop);
  ASSERT_TRUE(p);
  ASSERT_FALSE(p->misses.empty());
  for (const auto& m : p->misses) EXPECT_GT(m.uv.y, 419.0) << m.reason;
}

// Seen from below at 50 degrees, the hood's top wall hides what lies behind it: a loop there is reported.
TEST(ProjectLoop, ReportsDepthJumpsBehindTheHood) {
  const PanelMesh& mesh = bundled_panel();
  const double a = 50.0 * kPi / 180.0;
  ImagingPlane plane;
  plane.up = {0.0, std::cos(a), std::sin(a)};
  plane.forward = {0.0, std::sin(a), -std::cos(a)};
  plane.origin = {0.0, 0.0, 500.0};
  ASSERT_TRUE(check_plane(plane));
  const VisibilityIndex index(mesh, plane);
  // A vertical line on the panel across the hood's top edge at x = -370, as a thin loop.
  std::vector<glm::dvec2> loop;
  for (double y = 200; y <= 330; y += 1.0) loop.push_back(plane.to_plane({-370.0, y, 0.0}) + glm::dvec2(0, 0));
  for (double y = 330; y >= 200; y -= 1.0) loop.push_back(plane.to_plane({-368.0, y, 0.0}));
  const auto p = project_loop(mesh, index, loop);
  ASSERT_TRUE(p);
  bool jump = false;
  for (const auto& m : p->misses) jump |= m.reason.find("passes behind") != std::string::npos;
  EXPECT_TRUE(jump);
}

TEST(ProjectLoop, RefusesBadLoops) {
  const PanelMesh& mesh = bundled_panel();
  const VisibilityIndex index(mesh, ImagingPlane{});
  EXPECT_FALSE(project_loop(mesh, index, std::vector<glm::dvec2>{{0, 200}, {10, 200}}));
  EXPECT_FALSE(project_loop(mesh, index, std::vector<glm::dvec2>{{0, 200}, {10, 200}, {std::nan(""), 1}}));
}

// The real Stanford bunny (a closed scan, 2 units across as Debian ships it, scaled here to a 150 mm part) seen
// from the front: a loop over its body lands on the first surface the rays hit, between its points; where the
// loop's rays pass the silhouette, the miss is reported, not dropped.
TEST(ProjectLoop, OnTheRealBunny) {
  auto loaded = load_mesh(tapeline::test::kBunny);
  ASSERT_TRUE(loaded) << loaded.error();
  PanelMesh& mesh = loaded->mesh;
  for (auto v : mesh.vertices()) mesh.set_point(v, mesh.point(v) * 75.0);
  const ImagingPlane plane{.origin = {0, 0, 500}};
  const VisibilityIndex index(mesh, plane);
  std::vector<glm::dvec2> inside, across;
  for (int i = 0; i < 400; ++i) {
    const double a = 2 * kPi * i / 400;
    inside.push_back(glm::dvec2(-5, -10) + 25.0 * glm::dvec2(std::cos(a), std::sin(a)));
    across.push_back(glm::dvec2(0, 0) + 90.0 * glm::dvec2(std::cos(a), 0.8 * std::sin(a)));
  }
  const auto p = project_loop(mesh, index, inside);
  ASSERT_TRUE(p);
  EXPECT_TRUE(p->misses.empty()) << p->misses.front().reason;
  EXPECT_GT(p->edge_crossings, 100u);
  EXPECT_LE(worst_off_surface(mesh, index, *p), kOnSurfaceMm);
  const auto q = project_loop(mesh, index, across);
  ASSERT_TRUE(q);
  EXPECT_FALSE(q->misses.empty());  // the ellipse runs off the bunny's outline
  std::printf("bunny: %zu crossings on the inner loop; %zu misses reported on the one across the outline\n",
              p->edge_crossings, q->misses.size());
}
