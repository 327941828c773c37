// Tests for tapeline/geometry/features/feature_curves.hpp: against the generator's exact ground truth (CAD-like and
// scan-like panels), the bunny (no sharp features), import, projection and bad input.
#include "tapeline/geometry/features/feature_curves.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/geometry/mesh/panel_generator.hpp"

#include "feature_match.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <random>

namespace tapeline::geometry {
namespace {

namespace fs = std::filesystem;
constexpr double kMatchToleranceMm = 0.5;  // the issue's match tolerance
constexpr double kStepMm = 0.25;           // densification for the length-weighted figures

test::MatchFigures figures(const FeatureCurveSet& set, const std::vector<TruthCurve>& truth) {
  return test::match_curve_sets(set.curves, truth, kMatchToleranceMm, kStepMm);
}

void report(const char* what, const FeatureCurveSet& set, const test::MatchFigures& m) {
  int sharp = 0, fillet = 0, outline = 0;
  for (const auto& c : set.curves) {
    sharp += c.type == FeatureCurveType::sharp;
    fillet += c.type == FeatureCurveType::fillet_boundary;
    outline += c.type == FeatureCurveType::outline;
  }
  std::printf(
      "%s: %zu curves (%d sharp, %d fillet boundaries, %d outline) in %.1f ms, %s path; precision %.3f, "
      "recall %.3f, mean distance %.3f mm (%.0f of %.0f mm of truth)\n",
      what, set.curves.size(), sharp, fillet, outline, set.extract_ms, set.exact_mesh ? "exact" : "scan", m.precision,
      m.recall, m.mean_distance_mm, m.recall * m.truth_mm, m.truth_mm);
}

// The bundled CAD-like panel. Acceptance (issue 5): precision and recall >= 0.95, mean <= 0.1 mm (this
// version: 0.973 / 0.992, 0.001 mm; 0.968 / 0.982 before fillet boundary pieces joined across missed edges: the exact
// path's points are mesh vertices, which the generator puts on the feature lines). Every truth curve is mostly found,
// the walls' boundaries in the rounded corners (cones meeting tori, 36-40% of each step's length) included.
TEST(FeatureCurves, BundledCadPanelAgainstGroundTruth) {
  PanelMesh mesh;
  ASSERT_TRUE(load_mesh_into((fs::path(test::kSourceDir) / "assets/panel/panel.ply").string(), mesh));
  std::ifstream in(fs::path(test::kSourceDir) / "assets/panel/ground_truth.json");
  const auto j = nlohmann::json::parse(in);
  std::vector<TruthCurve> truth;
  for (const auto& c : j["curves"]) {
    TruthCurve t;
    t.closed = c["closed"];
    t.source = c["source"];
    for (const auto& p : c["points"]) t.points.push_back({p[0], p[1], p[2]});
    truth.push_back(std::move(t));
  }
  auto set = extract_feature_curves(mesh);
  ASSERT_TRUE(set) << set.error();
  EXPECT_TRUE(set->exact_mesh);
  const auto m = figures(*set, truth);
  report("bundled CAD-like panel", *set, m);
  EXPECT_GE(m.precision, 0.95);
  EXPECT_LE(m.mean_distance_mm, 0.1);
  EXPECT_GE(m.recall, 0.95);
  constexpr double kPerCurveRecall =
      0.85;  // this version's weakest, cluster_hood:inner_start, is 0.907; before the cone rule 0.48
  for (const auto& t : truth) {
    const auto one = test::match_curve_sets(set->curves, std::vector<TruthCurve>{t}, kMatchToleranceMm, kStepMm);
    EXPECT_GE(one.recall, kPerCurveRecall) << "truth curve " << t.source;
  }
  // The crease and the two top-fillet boundaries come out whole, with their types.
  int long_sharp = 0;
  for (const auto& c : set->curves) long_sharp += c.type == FeatureCurveType::sharp && c.length_mm > 1300.0;
  EXPECT_EQ(long_sharp, 1);
  for (const auto& c : set->curves) {
    EXPECT_GE(c.points.size(), 2u);
    EXPECT_GE(c.length_mm, FeatureOptions{}.min_length_mm);
  }
}

// The CAD-like panel at the benchmark's 1M faces: finer fillet strips and a finely faceted cone in every
// rounded corner (its ray edges kink by about a degree, which the exact path must not take for features).
// No acceptance figure at this size; this version: 0.988 / 0.945, 0.001 mm (precision before the cone rule 0.877,
// before the tangent-vertex share 0.969).
TEST(FeatureCurves, CadPanelAtOneMillionFaces) {
#ifdef TAPELINE_SANITIZED
  GTEST_SKIP() << "generation and extraction of 1M faces take minutes under ASan at -O0";
#endif
  auto panel = generate_panel(default_panel_design(), {.target_faces = 1'000'000});
  ASSERT_TRUE(panel) << panel.error();
  auto set = extract_feature_curves(panel->mesh);
  ASSERT_TRUE(set) << set.error();
  EXPECT_TRUE(set->exact_mesh);
  const auto m = figures(*set, panel->curves);
  report("CAD-like panel, 1M faces", *set, m);
  EXPECT_GE(m.precision, 0.97);
  EXPECT_GE(m.recall, 0.93);
  EXPECT_LE(m.mean_distance_mm, 0.1);
}

// A scan-like panel of the default design (seed 3), extracted and scored; nullopt (with a failure) if
// either step fails.
struct ScanRun {
  FeatureCurveSet set;
  test::MatchFigures m;
  test::MeshBound bound;  // the best recall any curves lying on this mesh could reach
};
std::optional<ScanRun> run_scan(std::size_t faces, double noise_mm, const char* what) {
  const GenerateOptions g{
      .target_faces = faces, .seed = 3, .triangulation = Triangulation::scan, .scan_noise_mm = noise_mm};
  auto panel = generate_panel(default_panel_design(), g);
  EXPECT_TRUE(panel);
  if (!panel) return std::nullopt;
  auto set = extract_feature_curves(panel->mesh);
  EXPECT_TRUE(set) << set.error();
  if (!set) return std::nullopt;
  EXPECT_FALSE(set->exact_mesh);
  ScanRun run{.set = std::move(*set), .m = {}, .bound = {}};
  run.m = figures(run.set, panel->curves);
  run.bound = test::mesh_recall_bound(ClosestPointIndex(panel->mesh), panel->curves, kMatchToleranceMm, kStepMm);
  report(what, run.set, run.m);
  std::printf("  the mesh itself comes within %.2f mm of %.3f of the truth (mean distance %.3f mm)\n",
              kMatchToleranceMm, run.bound.recall_bound, run.bound.mean_distance_mm);
  return run;
}

// A scan-like panel with normal noise at the generator's default 60k faces (median edge 5.7 mm): the
// scale-aware path on a mesh too coarse for the acceptance. Its chords cut across the R 4-12 fillets, so
// the mesh itself stays farther than the match tolerance from a fifth of the truth (0.810 within it; the
// same without noise): no curves on this mesh can reach recall 0.95, which is why the acceptance is asserted
// at a scan's resolution below. The floors record where this version is.
TEST(FeatureCurves, NoisyScanPanel) {
  const auto run = run_scan(60000, 0.05, "scan-like panel, noise 0.05 mm");
  ASSERT_TRUE(run);
  EXPECT_LT(run->bound.recall_bound, 0.95) << "the 60k scan now resolves its fillets: assert the acceptance here";
  const auto& m = run->m;
  EXPECT_GE(m.recall, 0.42);     // this version: 0.447 (5.7 mm edges cannot place R 4-12 fillets to 0.5 mm)
  EXPECT_GE(m.precision, 0.53);  // this version: 0.579
}

// The same design at a laser scan's resolution (1M faces, median edge ~1.4 mm): where a scan of a clay
// model is, and where the mesh resolves its features (within the tolerance of all of the truth). The
// acceptance: >= 0.95 / 0.95 and mean <= 0.2 mm (this version: 0.969 / 0.979, 0.096 mm; every point fitted,
// fit_stride 1: 0.966 / 0.977; before the scan-speed work of issue 17 0.967 / 0.976).
TEST(FeatureCurves, NoisyScanPanelAtScanResolution) {
#ifdef TAPELINE_SANITIZED
  GTEST_SKIP() << "4 min under ASan at -O0; NoisyScanPanel runs the same code at 60k faces there";
#endif
  const auto run = run_scan(1'000'000, 0.05, "scan-like panel, 1M faces, noise 0.05 mm");
  ASSERT_TRUE(run);
  EXPECT_GE(run->bound.recall_bound, 0.999);
  const auto& m = run->m;
  EXPECT_LE(m.mean_distance_mm, 0.2);
  EXPECT_GE(m.precision, 0.95);
  EXPECT_GE(m.recall, 0.95);
  // Twice the noise: the curvature threshold rises with the normals' roughness (without that floor the
  // curved class floods the panel and recall falls to 0.28). No acceptance figure; floors at this version
  // (0.901 / 0.940, 0.148 mm).
  const auto rough = run_scan(1'000'000, 0.1, "scan-like panel, 1M faces, noise 0.1 mm");
  ASSERT_TRUE(rough);
  const auto& mr = rough->m;
  EXPECT_GE(mr.precision, 0.88);
  EXPECT_GE(mr.recall, 0.90);
  EXPECT_LE(mr.mean_distance_mm, 0.2);
}

// Half a scan's resolution (500k faces, median edge ~2 mm, a steep wall's faces 6.5 mm long across it): the
// mesh still comes within the tolerance of all of the truth. No acceptance figure here; this version is at
// it (0.955 / 0.956, 0.124 mm; before fit_stride 0.954 / 0.953, seed 5: 0.952 / 0.954); the floors keep it near.
TEST(FeatureCurves, NoisyScanPanelAtHalfScanResolution) {
#ifdef TAPELINE_SANITIZED
  GTEST_SKIP() << "minutes under ASan at -O0; NoisyScanPanel runs the same code at 60k faces there";
#endif
  const auto run = run_scan(500'000, 0.05, "scan-like panel, 500k faces, noise 0.05 mm");
  ASSERT_TRUE(run);
  EXPECT_GE(run->bound.recall_bound, 0.999);
  EXPECT_GE(run->m.precision, 0.93);
  EXPECT_GE(run->m.recall, 0.93);
  EXPECT_LE(run->m.mean_distance_mm, 0.2);
}

// The scan path's fits run on threads; the curves must not depend on how many (bit for bit).
namespace {
// Both sets hold the same curves, bit for bit.
void expect_same_curves(const FeatureCurveSet& one, const FeatureCurveSet& many) {
  ASSERT_EQ(one.curves.size(), many.curves.size());
  for (std::size_t i = 0; i < one.curves.size(); ++i) {
    const auto& a = one.curves[i];
    const auto& b = many.curves[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.type, b.type);
    EXPECT_EQ(a.closed, b.closed);
    ASSERT_EQ(a.points.size(), b.points.size()) << "curve " << i;
    for (std::size_t k = 0; k < a.points.size(); ++k)
      ASSERT_EQ(a.points[k], b.points[k]) << "curve " << i << " point " << k;
  }
}
}  // namespace

TEST(FeatureCurves, ScanPathIsTheSameOnAnyNumberOfThreads) {
  const GenerateOptions g{
      .target_faces = 20000, .seed = 4, .triangulation = Triangulation::scan, .scan_noise_mm = 0.05};
  auto panel = generate_panel(default_panel_design(), g);
  ASSERT_TRUE(panel) << panel.error();
  auto one = extract_feature_curves(panel->mesh, {.threads = 1});
  auto many = extract_feature_curves(panel->mesh, {.threads = 5});
  ASSERT_TRUE(one && many);
  ASSERT_FALSE(one->exact_mesh);
  ASSERT_GT(one->curves.size(), 10u);
  expect_same_curves(*one, *many);
}

// CAD geometry without feature-aligned rows (the generator's irregular scan triangulation, no noise): the exact path
// takes it (flat is flat), and its fillet boundary chains zig-zag across the faces the tangent lines cut (median turn
// 22° a vertex; 0.6° on the bundled panel). They are re-located across the fillets by the scan path's section fit.
// This version 0.554 / 0.691 (the fillet boundaries alone 0.685 precision, before 0.337); before, the chains as they
// ran, 0.366 / 0.520. What stays low is the crease step's: fillets two 3 mm faces across read as creases (7 m of
// sharp lines, 0.05 on the truth) and the 25° knee bevelled by the faces across it, found by neither step.
TEST(FeatureCurves, ExactPathRelocatesFilletBoundariesOnAnIrregularTessellation) {
#ifdef TAPELINE_SANITIZED
  GTEST_SKIP() << "a minute under ASan at -O0; the scan tests run the same section fits there";
#endif
  const GenerateOptions g{
      .target_faces = 200000, .seed = 3, .triangulation = Triangulation::scan, .scan_noise_mm = 0.0};
  auto panel = generate_panel(default_panel_design(), g);
  ASSERT_TRUE(panel) << panel.error();
  auto set = extract_feature_curves(panel->mesh);
  ASSERT_TRUE(set) << set.error();
  ASSERT_TRUE(set->exact_mesh);
  const auto m = figures(*set, panel->curves);
  report("irregular CAD-like panel, 200k faces, no noise", *set, m);
  EXPECT_GE(m.precision, 0.52);  // this version 0.554 (before 0.366)
  EXPECT_GE(m.recall, 0.66);     // this version 0.691 (before 0.520)
}

// FeatureOptions::fit_stride: fitting every fourth border point first and taking the points between midway where
// their neighbours run straight gives the curves of fitting every point, to the match tolerance. On the 200k scan
// (median edge ~3 mm), each set against the other as truth, this version: 0.998 / 0.993 of the length within 0.5 mm;
// against the panel's truth 0.765 / 0.732 strided, 0.761 / 0.733 every point.
TEST(FeatureCurves, ScanPathFittingEveryFourthPointKeepsTheCurves) {
#ifdef TAPELINE_SANITIZED
  GTEST_SKIP() << "a minute under ASan at -O0; ScanPathIsTheSameOnAnyNumberOfThreads runs the strided passes there";
#endif
  constexpr double kAgreement = 0.98;    // of either set's length within the match tolerance of the other's
  constexpr double kFigureSlack = 0.01;  // the strided set's figures against the truth, below every point's
  const GenerateOptions g{
      .target_faces = 200000, .seed = 3, .triangulation = Triangulation::scan, .scan_noise_mm = 0.05};
  auto panel = generate_panel(default_panel_design(), g);
  ASSERT_TRUE(panel) << panel.error();
  ASSERT_EQ(FeatureOptions{}.fit_stride, 4);
  auto every = extract_feature_curves(panel->mesh, {.fit_stride = 1});
  auto strided = extract_feature_curves(panel->mesh);
  ASSERT_TRUE(every && strided);
  ASSERT_FALSE(strided->exact_mesh);
  auto as_truth = [](const FeatureCurveSet& set) {
    std::vector<TruthCurve> truth;
    for (const auto& c : set.curves) truth.push_back({.id = c.id, .closed = c.closed, .points = c.points});
    return truth;
  };
  const auto m = test::match_curve_sets(strided->curves, as_truth(*every), kMatchToleranceMm, kStepMm);
  std::printf("strided against every point: %.3f of its length on them, %.3f of theirs covered\n", m.precision,
              m.recall);
  EXPECT_GE(m.precision, kAgreement);
  EXPECT_GE(m.recall, kAgreement);
  const auto fe = figures(*every, panel->curves), fs = figures(*strided, panel->curves);
  std::printf("against the truth: every point %.3f / %.3f, strided %.3f / %.3f\n", fe.precision, fe.recall,
              fs.precision, fs.recall);
  EXPECT_GE(fs.precision, fe.precision - kFigureSlack);
  EXPECT_GE(fs.recall, fe.recall - kFigureSlack);
}

TEST(FeatureCurves, ExactPathIsTheSameOnAnyNumberOfThreads) {
  PanelMesh mesh;
  ASSERT_TRUE(load_mesh_into((fs::path(test::kSourceDir) / "assets/panel/panel.ply").string(), mesh));
  auto one = extract_feature_curves(mesh, {.threads = 1});
  auto many = extract_feature_curves(mesh, {.threads = 5});
  ASSERT_TRUE(one && many);
  ASSERT_TRUE(one->exact_mesh);
  ASSERT_GT(one->curves.size(), 10u);
  expect_same_curves(*one, *many);
}

// The bunny (no sharp features), scaled to a 150 mm scan: no more than a few short false features.
TEST(FeatureCurves, StanfordBunnyHasFewFeatures) {
  auto bunny = load_mesh(test::kBunny);
  ASSERT_TRUE(bunny);
  const auto bb = bounding_box(bunny->mesh);
  const double scale = 150.0 / glm::length(bb.max - bb.min);
  for (auto v : bunny->mesh.vertices()) bunny->mesh.set_point(v, bunny->mesh.point(v) * scale);
  auto set = extract_feature_curves(bunny->mesh);
  ASSERT_TRUE(set) << set.error();
  double feature_length = 0.0, outline = 0.0;
  for (const auto& c : set->curves) (c.type == FeatureCurveType::outline ? outline : feature_length) += c.length_mm;
  std::size_t features = 0;
  double longest = 0.0;
  for (const auto& c : set->curves)
    if (c.type != FeatureCurveType::outline) {
      ++features;
      longest = std::max(longest, c.length_mm);
    }
  std::printf(
      "bunny (150 mm): %zu curves, %zu features, %.1f mm of features (longest %.1f mm), %.1f mm of outline, %s path\n",
      set->curves.size(), features, feature_length, longest, outline, set->exact_mesh ? "exact" : "scan");
  EXPECT_LE(features, 60u);
  EXPECT_LE(feature_length, 2000.0);
}

// The bundled panel written in metres and read with --units m (LoadOptions::unit) gives the curves it gives in mm:
// the same count, types and closedness, every point within kSameMm (the scale round trip's rounding).
TEST(FeatureCurves, PanelInMetresReadInMetresGivesTheSameCurves) {
  constexpr double kSameMm = 1e-6;  // 1e-3 then 1e3 rounds coordinates by ~1e-13 mm; thresholds see no difference
  PanelMesh mm;
  ASSERT_TRUE(load_mesh_into((fs::path(test::kSourceDir) / "assets/panel/panel.ply").string(), mm));
  // (OFF: read in double precision; PLY and STL keep single precision, ~3e-5 mm at 500 mm, which is enough to
  // move a 0.01 mm sliver's normal, and so a few fillet boundaries' ends.)
  const fs::path metres = fs::path(test::kOutputDir) / "panel_in_metres.off";
  {
    std::ofstream out(metres);
    out.precision(17);
    out << "OFF\n" << mm.n_vertices() << ' ' << mm.n_faces() << " 0\n";
    for (auto v : mm.vertices()) {
      const auto p = mm.point(v) * 1e-3;
      out << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
    }
    for (auto f : mm.faces()) {
      out << '3';
      for (auto v : mm.fv_range(f)) out << ' ' << v.idx();
      out << '\n';
    }
  }
  auto read = load_mesh(metres.string(), {.unit = MeshUnit::m});
  ASSERT_TRUE(read) << read.error();
  double moved = 0.0;
  for (auto v : mm.vertices()) moved = std::max(moved, (mm.point(v) - read->mesh.point(v)).norm());
  EXPECT_LE(moved, kSameMm);
  const auto a = extract_feature_curves(mm), b = extract_feature_curves(read->mesh);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->curves.size(), b->curves.size());
  for (std::size_t i = 0; i < a->curves.size(); ++i) {
    const auto &x = a->curves[i], &y = b->curves[i];
    EXPECT_EQ(x.type, y.type) << "curve " << i;
    EXPECT_EQ(x.closed, y.closed) << "curve " << i;
    ASSERT_EQ(x.points.size(), y.points.size()) << "curve " << i;
    for (std::size_t k = 0; k < x.points.size(); ++k) EXPECT_LE(glm::length(x.points[k] - y.points[k]), kSameMm);
  }
  // Read as mm (the default), the same file is 1000 times too small: the report says so.
  const auto as_mm = load_mesh(metres.string());
  ASSERT_TRUE(as_mm);
  ASSERT_FALSE(as_mm->report.warnings.empty());
  EXPECT_NE(as_mm->report.warnings.front().find("--units m"), std::string::npos) << as_mm->report.warnings.front();
}

TEST(FeatureCurves, DegenerateInput) {
  PanelMesh empty;
  EXPECT_FALSE(extract_feature_curves(empty));
  PanelMesh one;
  const auto a = one.add_vertex({0, 0, 0}), b = one.add_vertex({10, 0, 0}), c = one.add_vertex({0, 10, 0});
  one.add_face(a, b, c);
  auto set = extract_feature_curves(one, {.min_length_mm = 1.0});
  ASSERT_TRUE(set) << set.error();
  ASSERT_EQ(set->curves.size(), 1u);  // its outline
  EXPECT_EQ(set->curves[0].type, FeatureCurveType::outline);
  EXPECT_NEAR(set->curves[0].length_mm, 20.0 + std::sqrt(200.0), 1e-9);
  PanelMesh nan = one;
  nan.set_point(a, {std::nan(""), 0, 0});
  auto bad = extract_feature_curves(nan);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("not finite"), std::string::npos);
  // A flat grid: no features, only the outline.
  PanelMesh flat;
  std::vector<PanelMesh::VertexHandle> v;
  for (int y = 0; y <= 10; ++y)
    for (int x = 0; x <= 10; ++x) v.push_back(flat.add_vertex({5.0 * x, 5.0 * y, 0.0}));
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x) {
      const auto i = std::size_t(y * 11 + x);
      flat.add_face(v[i], v[i + 1], v[i + 12]);
      flat.add_face(v[i], v[i + 12], v[i + 11]);
    }
  auto fs = extract_feature_curves(flat);
  ASSERT_TRUE(fs);
  ASSERT_EQ(fs->curves.size(), 1u);
  EXPECT_EQ(fs->curves[0].type, FeatureCurveType::outline);
  EXPECT_TRUE(fs->curves[0].closed);
  EXPECT_NEAR(fs->curves[0].length_mm, 200.0, 1e-9);
}

// A noisy flat plate (the scan path): noise makes small curved patches; they are taken for what they are.
// Without the patch rule the same plate shows spurious features; with it, at most a few short ones.
// A CAD-like strip across an R 25 fillet (flat, 30 degrees of fillet in equal strips, a flat slope), 100 mm
// long: both fillet boundaries lie on the tangent rows, however finely the strips turn down to twice
// bend_angle_deg (a tangent vertex sees half a strip's turn; at bend_angle_deg itself, strips of 1-2 degrees
// put the boundary a row into the fillet: 0.45 mm at 4M faces).
TEST(FeatureCurves, FilletBoundariesOnTheTangentRows) {
  constexpr double kR = 25.0, kTurnDeg = 30.0, kLength = 100.0, kOnRowMm = 1e-6;
  const double turn = kTurnDeg * std::numbers::pi / 180.0;
  const glm::dvec2 far_tangent{kR * std::sin(turn), -kR * (1.0 - std::cos(turn))};  // (y, z)
  for (const double strip_deg : {1.2, 1.5, 2.0, 3.0, 6.0, 15.0}) {
    // The profile in (y, z): flat to y = 0, the fillet's strips, then the slope.
    std::vector<glm::dvec2> profile;
    for (int i = 15; i > 0; --i) profile.push_back({-2.0 * i, 0.0});
    const int strips = int(std::lround(kTurnDeg / strip_deg));
    for (int i = 0; i <= strips; ++i) {
      const double a = turn * i / strips;
      profile.push_back({kR * std::sin(a), -kR * (1.0 - std::cos(a))});
    }
    for (int i = 1; i <= 15; ++i)
      profile.push_back(far_tangent + 2.0 * i * glm::dvec2(std::cos(turn), -std::sin(turn)));
    TriangleSoup soup;
    constexpr int kColumns = 50;
    for (const auto& q : profile)
      for (int x = 0; x <= kColumns; ++x) soup.points.push_back({kLength * x / kColumns, q.x, q.y});
    for (uint32_t r = 0; r + 1 < profile.size(); ++r)
      for (uint32_t x = 0; x < uint32_t(kColumns); ++x) {
        const uint32_t i = r * (kColumns + 1) + x, j = i + kColumns + 1;
        soup.triangles.push_back({i, i + 1, j + 1});
        soup.triangles.push_back({i, j + 1, j});
      }
    PanelMesh mesh;
    ASSERT_TRUE(build_mesh_into(soup, mesh));
    auto set = extract_feature_curves(mesh, {.mode = FeatureMode::exact});
    ASSERT_TRUE(set) << set.error();
    double at_start = 0.0, at_end = 0.0;  // boundary length on each tangent row, mm
    for (const auto& c : set->curves) {
      if (c.type == FeatureCurveType::outline) continue;
      EXPECT_EQ(c.type, FeatureCurveType::fillet_boundary) << strip_deg << " deg strips";
      for (const auto& p : c.points) {
        const bool start = glm::length(glm::dvec2(p.y, p.z)) <= kOnRowMm;
        const bool end = glm::length(glm::dvec2(p.y, p.z) - far_tangent) <= kOnRowMm;
        EXPECT_TRUE(start || end) << strip_deg << " deg strips: a boundary point off the tangent rows at y " << p.y
                                  << ", z " << p.z;
      }
      const bool start = glm::length(glm::dvec2(c.points[0].y, c.points[0].z)) <= kOnRowMm;
      (start ? at_start : at_end) += c.length_mm;
    }
    EXPECT_NEAR(at_start, kLength, 1e-6) << strip_deg << " deg strips";
    EXPECT_NEAR(at_end, kLength, 1e-6) << strip_deg << " deg strips";
  }
}

TEST(FeatureCurves, NoisyFlatPlateHasNoFeatures) {
  constexpr double kNoiseMm = 0.3;  // sigma along the normal on a 2 mm grid: a rough scan of a flat part
  PanelMesh plate;
  std::vector<PanelMesh::VertexHandle> v;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, kNoiseMm);
  constexpr int kN = 100;
  for (int y = 0; y <= kN; ++y)
    for (int x = 0; x <= kN; ++x) v.push_back(plate.add_vertex({2.0 * x, 2.0 * y, noise(rng)}));
  for (int y = 0; y < kN; ++y)
    for (int x = 0; x < kN; ++x) {
      const auto i = std::size_t(y * (kN + 1) + x);
      plate.add_face(v[i], v[i + 1], v[i + kN + 2]);
      plate.add_face(v[i], v[i + kN + 2], v[i + kN + 1]);
    }
  auto feature_length = [&](const FeatureOptions& o) {
    auto set = extract_feature_curves(plate, o);
    EXPECT_TRUE(set) << set.error();
    double length = 0.0;
    if (set) {
      EXPECT_FALSE(set->exact_mesh);
      for (const auto& c : set->curves)
        if (c.type != FeatureCurveType::outline) length += c.length_mm;
    }
    return length;
  };
  // Without the patch rule and without the largest-fillet gate (either alone removes them all now).
  const double without = feature_length({.max_fillet_radius_mm = 1e9, .min_region_mm2 = 0.0});
  const double with = feature_length({});
  std::printf(
      "noisy flat plate 200 x 200 mm: %.0f mm of false features without the patch rule and fillet gate, %.0f mm with\n",
      without, with);
  EXPECT_GT(without, 0.0);
  EXPECT_LE(with, 0.5 * without);
}

// Non-manifold parts: three sheets on one edge (a T-junction), and two components sharing one vertex.
TEST(FeatureCurves, NonManifoldInputGivesAResult) {
  TriangleSoup soup;
  soup.points = {{0, 0, 0}, {10, 0, 0}, {5, 8, 0}, {5, -8, 0}, {5, 0, 8}, {20, 0, 0}, {15, 8, 0}};
  soup.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {1, 5, 6}};
  PanelMesh mesh;
  auto built = build_mesh_into(soup, mesh, {});
  ASSERT_TRUE(built) << built.error();
  auto set = extract_feature_curves(mesh, {.min_length_mm = 1.0});
  ASSERT_TRUE(set) << set.error();
  for (const auto& c : set->curves) {
    EXPECT_GE(c.points.size(), 2u);
    for (const auto& p : c.points) EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
  }
}

TEST(FeatureCurves, ImportSnapsAndReports) {
  PanelMesh mesh;
  ASSERT_TRUE(load_mesh_into((fs::path(test::kSourceDir) / "assets/panel/panel.ply").string(), mesh));
  const fs::path dir = test::kOutputDir;
  // JSON: the crease, lifted 0.3 mm off the surface, and one curve 5 mm away.
  {
    std::ofstream f(dir / "import.json");
    f << R"({"units": "mm", "curves": [{"id": 0, "type": "sharp", "closed": false, "points": [[-600, 90, 0.3], [0, 90, 0.3], [600, 90, 0.3]]},)"
      << R"({"id": 1, "closed": false, "points": [[0, 200, 5], [10, 200, 5]]}]})";
  }
  auto r = import_feature_curves((dir / "import.json").string(), mesh, {.snap_tolerance_mm = 1.0});
  ASSERT_TRUE(r) << r.error();
  ASSERT_EQ(r->set.curves.size(), 2u);
  EXPECT_EQ(r->set.curves[0].type, FeatureCurveType::sharp);
  EXPECT_EQ(r->set.curves[1].type, FeatureCurveType::imported);
  for (const auto& p : r->set.curves[0].points) EXPECT_NEAR(p.z, 0.0, 1e-6);  // snapped onto the crease
  EXPECT_EQ(r->far_points, 2u);
  ASSERT_EQ(r->warnings.size(), 1u);
  EXPECT_NE(r->warnings[0].find("curve 1: 2 of 2 points"), std::string::npos) << r->warnings[0];
  // OBJ polylines.
  {
    std::ofstream f(dir / "import.obj");
    f << "# crease\nv -600 90 0\nv 0 90 0\nv 600 90 0\nl 1 2 3\nv 0 150 0\nv 10 150 0\nv 10 160 0\nl -3 -2 -1 -3\n";
  }
  auto o = import_feature_curves((dir / "import.obj").string(), mesh);
  ASSERT_TRUE(o) << o.error();
  ASSERT_EQ(o->set.curves.size(), 2u);
  EXPECT_FALSE(o->set.curves[0].closed);
  EXPECT_TRUE(o->set.curves[1].closed);
  EXPECT_EQ(o->set.curves[1].points.size(), 3u);
  {
    std::ofstream f(dir / "bad.obj");
    f << "v 0 0 0\nl 1 7\n";
  }
  auto bad = import_feature_curves((dir / "bad.obj").string(), mesh);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("bad.obj:2: polyline index 7"), std::string::npos) << bad.error();
  EXPECT_FALSE(import_feature_curves((dir / "missing.json").string(), mesh));
  // The writer's output reads back through the importer.
  auto set = extract_feature_curves(mesh);
  ASSERT_TRUE(set);
  {
    std::ofstream f(dir / "roundtrip.json");
    f << feature_curves_json(*set);
  }
  auto back = import_feature_curves((dir / "roundtrip.json").string(), mesh);
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->set.curves.size(), set->curves.size());
  EXPECT_LT(back->max_distance_mm, 1e-6);  // extracted points are on the mesh
}

TEST(FeatureCurves, ProjectionMapsBackToTheSurface) {
  FeatureCurveSet set;
  set.curves.push_back({.id = 7,
                        .type = FeatureCurveType::sharp,
                        .closed = false,
                        .points = {{0, 0, -1}, {10, 0, -2}, {10, 10, -3}},
                        .length_mm = 0});
  const ImagingPlane plane;  // driver's view: looks down -z
  const auto p = project_curves(set, plane);
  ASSERT_EQ(p.size(), 1u);
  ASSERT_EQ(p[0].uv.size(), 3u);
  EXPECT_EQ(p[0].uv[1], glm::dvec2(10, 0));
  EXPECT_EQ(p[0].depth_mm[2], 3.0);
  EXPECT_EQ(p[0].lift(0.0), glm::dvec3(0, 0, -1));
  EXPECT_EQ(p[0].lift(1.0), glm::dvec3(10, 10, -3));
  const auto mid = p[0].lift(0.5);  // halfway along the 20 mm projected length: the corner
  EXPECT_NEAR(glm::length(mid - glm::dvec3(10, 0, -2)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(p[0].lift_nearest({5, 1}) - glm::dvec3(5, 0, -1.5)), 0.0, 1e-12);
}

}  // namespace
}  // namespace tapeline::geometry
