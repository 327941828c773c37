#include "tapeline/geometry/mesh/panel_generator.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

namespace fs = std::filesystem;
using namespace tapeline::geometry;

namespace {

// Ground-truth polylines must lie on the CAD-like mesh within this distance (issue acceptance).
constexpr double kTruthOnMesh = 0.01;  // mm
// Vertices of the in-memory CAD-like mesh are evaluated on the analytic surface: only rounding remains.
constexpr double kVertexOnSurface = 1e-9;  // mm
// Face count within this fraction of the target.
constexpr double kFaceCountSlack = 0.05;

double point_triangle_distance(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  // Ericson, Real-Time Collision Detection 5.1.5.
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return glm::length(p - a);
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return glm::length(p - b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return glm::length(p - (a + ab * (d1 / (d1 - d3))));
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return glm::length(p - c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return glm::length(p - (a + ac * (d2 / (d2 - d6))));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return glm::length(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
  const double denom = 1.0 / (va + vb + vc);
  return glm::length(p - (a + ab * (vb * denom) + ac * (vc * denom)));
}

// Distance from p to the mesh, through a uniform grid over (x, y) (the panel is a depth field).
class XyGrid {
 public:
  XyGrid(const PanelMesh& m, double cell) : m_mesh(m), m_cell(cell) {
    const auto b = bounding_box(m);
    m_min = {b.min.x, b.min.y};
    m_nx = int((b.max.x - b.min.x) / cell) + 1;
    m_ny = int((b.max.y - b.min.y) / cell) + 1;
    m_cells.resize(size_t(m_nx * m_ny));
    for (auto f : m.faces()) {
      glm::dvec2 lo(1e300), hi(-1e300);
      for (auto v : m.fv_range(f)) {
        auto p = m.point(v);
        lo = glm::min(lo, glm::dvec2(p[0], p[1]));
        hi = glm::max(hi, glm::dvec2(p[0], p[1]));
      }
      for (int j = idx(lo.y, m_min.y, m_ny); j <= idx(hi.y, m_min.y, m_ny); ++j)
        for (int i = idx(lo.x, m_min.x, m_nx); i <= idx(hi.x, m_min.x, m_nx); ++i)
          m_cells[size_t(j * m_nx + i)].push_back(f.idx());
    }
  }
  double distance(const glm::dvec3& p, double radius) const {
    double best = 1e300;
    for (int j = idx(p.y - radius, m_min.y, m_ny); j <= idx(p.y + radius, m_min.y, m_ny); ++j)
      for (int i = idx(p.x - radius, m_min.x, m_nx); i <= idx(p.x + radius, m_min.x, m_nx); ++i)
        for (int f : m_cells[size_t(j * m_nx + i)]) {
          auto it = m_mesh.cfv_iter(PanelMesh::FaceHandle(f));
          auto a = to_glm(m_mesh.point(*it)), b = to_glm(m_mesh.point(*++it)), c = to_glm(m_mesh.point(*++it));
          best = std::min(best, point_triangle_distance(p, a, b, c));
        }
    return best;
  }

 private:
  int idx(double v, double lo, int n) const { return std::clamp(int((v - lo) / m_cell), 0, n - 1); }
  const PanelMesh& m_mesh;
  double m_cell;
  glm::dvec2 m_min;
  int m_nx = 0, m_ny = 0;
  std::vector<std::vector<int>> m_cells;
};

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace

TEST(PanelGenerator, CadGroundTruthLiesOnTheMesh) {
  auto g = generate_panel(default_panel_design(), {.target_faces = 60000});
  ASSERT_TRUE(g.has_value()) << g.error();
  EXPECT_NEAR(double(g->mesh.n_faces()), 60000.0, 60000.0 * kFaceCountSlack);
  // A depth field seen from the driver: every face projects counter-clockwise onto (x, y), none folds over.
  size_t folded = 0;
  for (auto f : g->mesh.faces()) {
    auto it = g->mesh.cfv_iter(f);
    auto a = g->mesh.point(*it), b = g->mesh.point(*++it), c = g->mesh.point(*++it);
    folded += ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])) <= 0;
  }
  EXPECT_EQ(folded, 0u);
  XyGrid grid(g->mesh, 8.0);
  std::map<FeatureType, int> count;
  for (const auto& c : g->curves) {
    ++count[c.type];
    double worst = 0;
    glm::dvec3 where{0.0};
    for (const auto& p : c.points) {
      const double d = grid.distance(p, 1.0);
      if (d > worst) {
        worst = d;
        where = p;
      }
    }
    EXPECT_LE(worst, kTruthOnMesh) << c.source << " at (" << where.x << ", " << where.y << ", " << where.z << ")";
  }
  EXPECT_GE(count[FeatureType::sharp], 1);
  EXPECT_GE(count[FeatureType::fillet_boundary], 2 * 7);  // top fillet + two per step fillet
  EXPECT_EQ(count[FeatureType::outline], 1);
  for (auto v : g->mesh.vertices()) ASSERT_LE(distance_to_panel(g->design, to_glm(g->mesh.point(v))), kVertexOnSurface);
}

TEST(PanelGenerator, TruthCurvesAreOnTheAnalyticSurfaceAndFilletRadiiAreExact) {
  const PanelDesign d = default_panel_design();
  auto g = generate_panel(d, {.target_faces = 5000, .triangulation = Triangulation::scan});
  ASSERT_TRUE(g.has_value());
  for (const auto& c : g->curves)
    for (size_t i = 0; i < c.points.size(); i += 37) EXPECT_LE(distance_to_panel(d, c.points[i]), 1e-9);
  // Top fillet: the normal section across it is a circle of the declared radius; check the curvature
  // from three profile points.
  auto at = [&](double y) { return glm::dvec2(y, -panel_depth(d, 0.0, y)); };
  const double R = d.top_fillet_radius;
  const double y0 = d.top_fillet_y + 0.2 * R, y1 = d.top_fillet_y + 0.3 * R, y2 = d.top_fillet_y + 0.4 * R;
  const glm::dvec2 a = at(y0), b = at(y1), c = at(y2);
  const double area2 = std::abs((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
  const double circumradius = glm::length(b - a) * glm::length(c - b) * glm::length(a - c) / (2 * area2);
  EXPECT_NEAR(circumradius, R, 1e-6);
}

TEST(PanelGenerator, DeterministicFiles) {
  const fs::path root = fs::path(tapeline::test::kOutputDir) / "generator";
  for (auto tri : {Triangulation::cad, Triangulation::scan}) {
    GenerateOptions o{.target_faces = tri == Triangulation::cad ? 60000u : 8000u,
                      .seed = 7,
                      .triangulation = tri,
                      .scan_noise_mm = 0.05};
    auto a = generate_panel(default_panel_design(), o);
    auto b = generate_panel(default_panel_design(), o);
    ASSERT_TRUE(a && b);
    ASSERT_TRUE(write_generated_panel(*a, o, (root / "a").string()).has_value());
    ASSERT_TRUE(write_generated_panel(*b, o, (root / "b").string()).has_value());
    EXPECT_EQ(read_bytes(root / "a" / "panel.ply"), read_bytes(root / "b" / "panel.ply"));
    EXPECT_EQ(read_bytes(root / "a" / "ground_truth.json"), read_bytes(root / "b" / "ground_truth.json"));
    EXPECT_GT(read_bytes(root / "a" / "panel.ply").size(), 1000u);
  }
  // A different seed gives a different scan.
  GenerateOptions o1{.target_faces = 8000, .seed = 1, .triangulation = Triangulation::scan};
  GenerateOptions o2 = o1;
  o2.seed = 2;
  auto s1 = generate_panel(default_panel_design(), o1), s2 = generate_panel(default_panel_design(), o2);
  ASSERT_TRUE(s1 && s2);
  EXPECT_NE(to_glm(s1->mesh.point(PanelMesh::VertexHandle(500))), to_glm(s2->mesh.point(PanelMesh::VertexHandle(500))));
}

TEST(PanelGenerator, ScanHasNoiseOfTheRequestedSigmaAndSmallHoles) {
  const double sigma = 0.05;
  auto g =
      generate_panel(default_panel_design(),
                     {.target_faces = 30000, .seed = 3, .triangulation = Triangulation::scan, .scan_noise_mm = sigma});
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(double(g->mesh.n_faces()), 30000.0, 30000.0 * kFaceCountSlack);
  double sum2 = 0;
  size_t n = 0;
  for (auto v : g->mesh.vertices()) {
    const double d = distance_to_panel(g->design, to_glm(g->mesh.point(v)));
    sum2 += d * d;
    ++n;
  }
  // RMS distance to the surface estimates sigma; 15k samples give it to about 1%, curvature adds a little.
  EXPECT_NEAR(std::sqrt(sum2 / double(n)), sigma, 0.1 * sigma);
  // 6 holes + the outline, all manifold.
  auto loaded = build_mesh({[&] {
                              std::vector<glm::dvec3> p;
                              for (auto v : g->mesh.vertices()) p.push_back(to_glm(g->mesh.point(v)));
                              return p;
                            }(),
                            [&] {
                              std::vector<std::array<uint32_t, 3>> t;
                              for (auto f : g->mesh.faces()) {
                                std::array<uint32_t, 3> tri;
                                int k = 0;
                                for (auto v : g->mesh.fv_range(f)) tri[size_t(k++)] = uint32_t(v.idx());
                                t.push_back(tri);
                              }
                              return t;
                            }()});
  ASSERT_TRUE(loaded.has_value());
  EXPECT_EQ(loaded->report.non_manifold_vertices, 0u);
  EXPECT_EQ(loaded->report.non_manifold_edges, 0u);
  EXPECT_GE(loaded->report.boundary_loops, 4u);
  EXPECT_LE(loaded->report.boundary_loops, 7u);
  // The truth holds every hole's rim: closed outline curves through the mesh's rim vertices, which are the
  // truth's points plus the noise (within 6 sigma of them).
  std::vector<glm::dvec3> rim_vertices;
  for (auto h : g->mesh.halfedges())
    if (g->mesh.is_boundary(h)) rim_vertices.push_back(to_glm(g->mesh.point(g->mesh.from_vertex_handle(h))));
  std::size_t rims = 0;
  for (const auto& c : g->curves) {
    if (c.source != "hole_rim") continue;
    ++rims;
    EXPECT_EQ(c.type, FeatureType::outline);
    EXPECT_TRUE(c.closed);
    EXPECT_GE(c.points.size(), 3u);
    for (const auto& p : c.points) {
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& q : rim_vertices) nearest = std::min(nearest, glm::length(p - q));
      EXPECT_LE(nearest, 6.0 * sigma);
    }
  }
  EXPECT_EQ(rims + 1, loaded->report.boundary_loops);
}

TEST(PanelGenerator, BundledDefaultPanelMatchesTheGenerator) {
  const fs::path dir = fs::path(tapeline::test::kSourceDir) / "assets" / "panel";
  auto loaded = load_mesh((dir / "panel.ply").string());
  ASSERT_TRUE(loaded.has_value()) << loaded.error();
  EXPECT_NEAR(double(loaded->mesh.n_faces()), 60000.0, 60000.0 * kFaceCountSlack);
  std::ifstream in(dir / "ground_truth.json");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  auto design = design_from_json(text);
  ASSERT_TRUE(design.has_value()) << design.error();
  // The shipped file is what the generator makes today (regenerate with the command in assets/README.md).
  GenerateOptions o{.target_faces = 60000, .seed = 1};
  auto g = generate_panel(*design, o);
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->mesh.n_faces(), loaded->mesh.n_faces());
  EXPECT_EQ(ground_truth_json(*g, o) + "\n", text);
}

TEST(PanelGenerator, RejectsImpossibleDesigns) {
  PanelDesign d = default_panel_design();
  d.steps[0].corner_radius = 5;  // smaller than the wall's plan width
  EXPECT_FALSE(generate_panel(d, {}).has_value());
  EXPECT_FALSE(generate_panel(default_panel_design(), {.target_faces = 10}).has_value());
  auto too_few = generate_panel(default_panel_design(), {.target_faces = 20000, .relax_to_fit = false});
  ASSERT_FALSE(too_few.has_value());
  EXPECT_NE(too_few.error().find("needs at least"), std::string::npos) << too_few.error();
}

TEST(PanelGenerator, SmallCadPanelRelaxesItsTolerancesAndSaysSo) {
  // The paper's smaller test panel had 28,506 faces: a CAD-like ~30k panel, with coarser chords.
  auto g = generate_panel(default_panel_design(), {.target_faces = 30000});
  ASSERT_TRUE(g.has_value()) << g.error();
  EXPECT_NEAR(double(g->mesh.n_faces()), 30000.0, 30000.0 * kFaceCountSlack);
  const GenerateOptions defaults;
  EXPECT_GT(g->used.feature_chord_tolerance_mm, defaults.feature_chord_tolerance_mm);
  EXPECT_NE(ground_truth_json(*g, g->used).find("\"feature_chord_tolerance_mm\""), std::string::npos);
  // The truth still lies on the mesh, within the relaxed chord tolerance (plus the 0.01 mm floor).
  XyGrid grid(g->mesh, 8.0);
  double worst = 0;
  for (const auto& c : g->curves)
    for (size_t i = 0; i < c.points.size(); i += 3) worst = std::max(worst, grid.distance(c.points[i], 1.0));
  EXPECT_LE(worst, kTruthOnMesh * g->used.feature_chord_tolerance_mm / defaults.feature_chord_tolerance_mm);
  EXPECT_FALSE(design_from_json("{not json").has_value());
}
