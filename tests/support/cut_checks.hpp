// Checks of a cut shared by the scissor tests: snapshots of a mesh, and every invariant the scissor issues ask of a
// cut (area to 1e-9, one boundary loop, Euler characteristic, original vertices bit-identical, seam on the loop).
#pragma once

#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/geometry/scissor/scissor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_set>
#include <vector>

namespace tapeline::geometry::cut_checks {

constexpr double kPi = std::numbers::pi;
// Area bookkeeping: panel + sub-panel equals the mesh before, in double precision (issue acceptance).
constexpr double kAreaRelative = 1e-9;
// No face under this angle may be created along the seam (issue acceptance).
constexpr double kMinNewAngleDeg = 1.0;
// Unsnapped seam vertices lie on the drawn polygon within this fraction of the loop's size.
constexpr double kOnLoopRelative = 1e-9;
// The snapping rule before issue 18: within 5 % of the local edge, however far that is from the loop.
inline const ScissorOptions kFormerRule{.snap_fraction = 0.05, .snap_max_mm = std::numeric_limits<double>::infinity()};

// Flat square [0, size]² at z = 0 with n×n cells, alternating diagonals, facing +z (the driver).
inline PanelMesh flat_grid(double size, int n, double z = 0.0) {
  TriangleSoup s;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) s.points.push_back({size * i / n, size * j / n, z});
  auto id = [&](int i, int j) { return uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if ((i + j) % 2 == 0) {
        s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        s.triangles.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        s.triangles.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  auto m = build_mesh(std::move(s));
  EXPECT_TRUE(m.has_value());
  return std::move(m->mesh);
}

// Smallest corner angle of the triangle p, degrees.
inline double smallest_angle_deg(const std::array<glm::dvec3, 3>& p) {
  double best = 180.0;
  for (size_t i = 0; i < 3; ++i) {
    const glm::dvec3 u = p[(i + 1) % 3] - p[i], w = p[(i + 2) % 3] - p[i];
    best = std::min(best, std::atan2(glm::length(glm::cross(u, w)), glm::dot(u, w)) * 180.0 / kPi);
  }
  return best;
}

inline Loop circle(glm::dvec2 c, double r, int n, double phase = 0.1) {
  Loop l;
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2 * kPi * k / n;
    l.points.push_back(c + r * glm::dvec2(std::cos(a), std::sin(a)));
  }
  return l;
}

inline double polygon_area(const std::vector<glm::dvec2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += p[i].x * p[(i + 1) % p.size()].y - p[(i + 1) % p.size()].x * p[i].y;
  return 0.5 * std::abs(a);
}

inline double distance_to_polygon(glm::dvec2 q, const std::vector<glm::dvec2>& p) {
  double best = 1e300;
  for (size_t i = 0; i < p.size(); ++i) {
    const glm::dvec2 a = p[i], b = p[(i + 1) % p.size()], ab = b - a;
    const double t = std::clamp(glm::dot(q - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
    best = std::min(best, glm::length(q - (a + t * ab)));
  }
  return best;
}

struct Snapshot {
  size_t nv, nf, ne;
  std::vector<OpenMesh::Vec3d> points;
  std::vector<std::array<int, 3>> faces;
  std::vector<int> regions;
  double sharp_length = 0;  // total length of the edges flagged kEdgeSharp, mm
};
inline double sharp_length(const PanelMesh& m) {
  double len = 0;
  for (auto e : m.edges())
    if (!m.status(e).deleted() && (m.feature(e) & kEdgeSharp)) len += m.calc_edge_length(e);
  return len;
}
inline Snapshot snapshot(const PanelMesh& m) {
  Snapshot s{m.n_vertices(), m.n_faces(), m.n_edges(), {}, {}, {}, sharp_length(m)};
  for (auto v : m.vertices()) s.points.push_back(m.point(v));
  for (auto f : m.faces()) {
    std::array<int, 3> t{-1, -1, -1};
    int k = 0;
    if (!m.status(f).deleted())
      for (auto v : m.fv_range(f)) t[size_t(k++)] = v.idx();
    s.faces.push_back(t);
    s.regions.push_back(m.region(f));
  }
  return s;
}
inline void expect_identical(const Snapshot& a, const Snapshot& b) {
  ASSERT_EQ(a.nv, b.nv);
  ASSERT_EQ(a.nf, b.nf);
  ASSERT_EQ(a.ne, b.ne);
  for (size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << "vertex " << i;
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.regions, b.regions);
}

inline size_t boundary_loops(const PanelMesh& m) {
  std::unordered_set<int> seen;
  size_t loops = 0;
  for (auto h : m.halfedges()) {
    if (m.status(m.edge_handle(h)).deleted() || !m.is_boundary(h) || seen.count(h.idx())) continue;
    ++loops;
    auto c = h;
    do {
      seen.insert(c.idx());
      c = m.next_halfedge_handle(c);
    } while (c != h);
  }
  return loops;
}

inline int64_t euler(const PanelMesh& m) {
  return int64_t(m.n_vertices()) - int64_t(m.n_edges()) + int64_t(m.n_faces());
}

// Every invariant the issue asks of a cut, on a loop fully covered by the panel.
inline void check_cut(const Snapshot& before, double area_before, size_t loops_before, int64_t euler_before,
                      const PanelMesh& mesh, const ScissorResult& r, const Loop& loop) {
  // Original vertices survive at their exact positions.
  for (size_t i = 0; i < before.nv; ++i) {
    const PanelMesh::VertexHandle v{static_cast<int>(i)};
    ASSERT_FALSE(mesh.status(v).deleted());
    ASSERT_EQ(mesh.point(v), before.points[i]) << "original vertex " << i << " moved";
  }
  const PanelMesh panel = extract_region(mesh, r.subpanel_region, true);
  const PanelMesh sub = extract_region(mesh, r.subpanel_region);
  const double ap = surface_area(panel), as = surface_area(sub);
  EXPECT_NEAR(ap + as, area_before, kAreaRelative * area_before);
  EXPECT_NEAR(r.area_panel + r.area_subpanel, area_before, kAreaRelative * area_before);
  // Topology: one boundary loop on the sub-panel, one more on the panel; glued back, the Euler
  // characteristic is unchanged (seam vertices and edges are shared once).
  EXPECT_EQ(boundary_loops(sub), 1u);
  EXPECT_EQ(r.subpanel_boundary_loops, 1u);
  EXPECT_EQ(boundary_loops(panel), loops_before + 1);
  const int64_t seam = int64_t(r.seam.size());
  EXPECT_EQ(euler(panel) + euler(sub) - (seam - seam), euler_before);
  // The seam copies share positions bit for bit with the panel's seam.
  std::unordered_set<int> seam_ids;
  for (auto v : r.seam) seam_ids.insert(v.idx());
  size_t matched = 0;
  for (auto v : mesh.vertices()) {
    if (seam_ids.count(v.idx())) continue;
    bool on_sub_boundary = false;
    for (auto f : mesh.vf_range(v)) on_sub_boundary |= mesh.region(f) == r.subpanel_region;
    if (!on_sub_boundary || !mesh.is_boundary(v)) continue;
    for (auto s : r.seam)
      if (mesh.point(s) == mesh.point(v)) {
        ++matched;
        break;
      }
  }
  EXPECT_EQ(matched, r.seam.size());
  // Seam flags only on the seam: after the cut every seam edge is a boundary edge (of the hole or the sub-panel).
  size_t stray_seam_flags = 0;
  for (auto e : mesh.edges())
    stray_seam_flags += !mesh.status(e).deleted() && (mesh.feature(e) & kEdgeSeam) && !mesh.is_boundary(e);
  EXPECT_EQ(stray_seam_flags, 0u) << "inner edges flagged as seam";
  // Sharp lines keep their length: split sharp edges pass the flag to their halves, never to new inner edges (the
  // seam's copies of a sharp edge along it add its length once more).
  double sharp_on_seam = 0;
  for (size_t k = 0; k < r.seam.size(); ++k) {
    const auto h = mesh.find_halfedge(r.seam[k], r.seam[(k + 1) % r.seam.size()]);
    if (h.is_valid() && (mesh.feature(mesh.edge_handle(h)) & kEdgeSharp)) sharp_on_seam += mesh.calc_edge_length(h);
  }
  EXPECT_NEAR(sharp_length(mesh), before.sharp_length + sharp_on_seam, 1e-9 * (1 + before.sharp_length))
      << "sharp flags spread to new edges";
  // The seam lies on the drawn polygon: within rounding, or within the reported snap distance.
  const auto& plane = loop.plane;
  double size = 0;
  for (const auto& p : loop.points) size = std::max(size, glm::length(p - loop.points[0]));
  double worst = 0;
  for (auto v : r.seam)
    worst = std::max(worst, distance_to_polygon(plane.to_plane(to_glm(mesh.point(v))), loop.points));
  EXPECT_LE(worst, std::max(kOnLoopRelative * size, r.largest_snap_mm * (1 + 1e-9)));
  // Projected area of the sub-panel equals the polygon's, up to the snapping along the perimeter.
  double proj = 0, perimeter = 0;
  for (auto f : sub.faces()) {
    auto it = sub.cfv_iter(f);
    const glm::dvec2 a = plane.to_plane(to_glm(sub.point(*it))), b = plane.to_plane(to_glm(sub.point(*++it))),
                     c = plane.to_plane(to_glm(sub.point(*++it)));
    proj += 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
  }
  for (size_t i = 0; i < loop.points.size(); ++i)
    perimeter += glm::length(loop.points[(i + 1) % loop.points.size()] - loop.points[i]);
  const double poly = polygon_area(loop.points);
  EXPECT_NEAR(proj, poly, perimeter * r.largest_snap_mm + 1e-9 * poly);
  if (r.largest_snap_mm == 0.0) {
    EXPECT_NEAR(proj, poly, 1e-9 * poly);
  }
  if (r.faces_under_bound == 0) {
    EXPECT_GE(r.smallest_new_angle_deg, kMinNewAngleDeg);
  }
  EXPECT_NEAR(glm::length(r.average_normal), 1.0, 1e-9);
}

struct CutCase {
  PanelMesh mesh;
  Snapshot before;
  double area = 0;
  size_t loops = 0;
  int64_t chi = 0;
  explicit CutCase(PanelMesh m) : mesh(std::move(m)) {
    before = snapshot(mesh);
    area = surface_area(mesh);
    loops = boundary_loops(mesh);
    chi = euler(mesh);
  }
  ScissorResult cut(const Loop& loop, const ScissorOptions& opt = {}) {
    VisibilityIndex index(mesh, loop.plane);
    auto r = scissor(mesh, index, loop, opt);
    EXPECT_TRUE(r.has_value()) << (r ? "" : r.error().message);
    if (!r) return {};
    check_cut(before, area, loops, chi, mesh, *r, loop);
    return *r;
  }
};

}  // namespace tapeline::geometry::cut_checks
