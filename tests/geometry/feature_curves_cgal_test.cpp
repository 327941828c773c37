// Feature curves on real CAD meshes this project did not make: CGAL's data set (Debian libcgal-demo), each scaled
// to 300 mm across. No ground truth: the mesh's own creases (dihedral > 40°) are what must be recalled, and the
// curves typed sharp must lie on creases (dihedral > 25°). See tests/support/crease_figures.hpp.
#include "tapeline/geometry/features/feature_curves.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"

#include "crease_figures.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>

namespace tapeline::geometry {
namespace {

namespace fs = std::filesystem;
constexpr double kAcrossMm = 300.0;             // the size: an instrument-panel part
constexpr double kToleranceShare = 0.003;       // the match tolerance: 0.3 % of the bounding-box diagonal
constexpr double kRecallDihedralDeg = 40.0;     // a crease to recall
constexpr double kPrecisionDihedralDeg = 25.0;  // a sharp curve must lie on an edge bending more than this

struct Run {
  test::CreaseFigures f;
  FeatureCurveSet set;
};

std::optional<Run> run_on(const fs::path& path) {
  auto loaded = load_mesh(path.string());
  if (!loaded) {
    ADD_FAILURE() << loaded.error();
    return std::nullopt;
  }
  auto& mesh = loaded->mesh;
  const auto bb = bounding_box(mesh);
  const double scale = kAcrossMm / glm::length(bb.max - bb.min);
  for (auto v : mesh.vertices()) mesh.set_point(v, mesh.point(v) * scale);
  auto set = extract_feature_curves(mesh);
  if (!set) {
    ADD_FAILURE() << path << ": " << set.error();
    return std::nullopt;
  }
  const double tol = kToleranceShare * kAcrossMm;
  Run r{test::crease_figures(mesh, *set, kRecallDihedralDeg, kPrecisionDihedralDeg, tol, tol / 4), std::move(*set)};
  int sharp = 0;
  for (const auto& c : r.set.curves) sharp += c.type == FeatureCurveType::sharp;
  std::printf(
      "%-24s %7zu faces  %s  %3zu curves (%3d sharp) %8.1f ms  crease %7.0f mm  recall %.3f  sharp %7.0f mm "
      "precision %.3f  folded edges %zu\n",
      path.filename().string().c_str(), mesh.n_faces(), r.set.exact_mesh ? "exact" : "scan ", r.set.curves.size(),
      sharp, r.set.extract_ms, r.f.crease_mm, r.f.recall, r.f.sharp_mm, r.f.sharp_precision,
      loaded->report.folded_edges);
  return r;
}

// The meshes and what each must reach. Tuned on the first three (the examples); the rest are held out:
// every mechanical (CAD-like) mesh of the folder that was run, not only those that pass. Where a mesh stays under
// the acceptance (recall 0.95, sharp precision 0.9) its floor is this version's figure, and why it falls short.
struct CgalCase {
  const char* name;
  double min_recall, min_precision;
  double max_off_crease_mm = std::numeric_limits<double>::infinity();  // sharp-curve length off the creases, mm
};
constexpr double kRecall = 0.95, kPrecision = 0.9;  // the acceptance
constexpr CgalCase kCases[] = {
    // Tuned on:
    {"fandisk", kRecall, kPrecision},
    {"fandisk_large", kRecall, kPrecision},  // a remeshed fandisk: its creases zig-zag, with side edges
    {"cross", kRecall, kPrecision},          // a polyhedron: every crease a right angle, three at each corner
    // Held out:
    {"anchor", kRecall, kPrecision},
    {"anchor_dense", kRecall, kPrecision},
    {"blade", kRecall, kPrecision},
    {"boeing", kRecall, kPrecision},
    {"couplingdown", kRecall, kPrecision},
    {"cube", kRecall, kPrecision},
    {"cube-meshed", kRecall, kPrecision},
    {"cylinder", kRecall, kPrecision},
    {"dragknob", kRecall, kPrecision},
    {"joint", kRecall, kPrecision},
    {"mask_cone", kRecall, kPrecision},
    {"oblong", kRecall, kPrecision},
    {"part", kRecall, kPrecision},
    {"pinion", kRecall, kPrecision},
    {"pipe", kRecall, kPrecision},
    {"rotor", kRecall, kPrecision},
    {"rotor_small", kRecall, kPrecision},
    {"spool", kRecall, kPrecision},
    {"star", kRecall, kPrecision},
    {"tripod", kRecall, kPrecision},
    {"u", kRecall, kPrecision},
    {"turbine", kRecall, kPrecision},
    {"cheese", kRecall, kPrecision},  // a block with round holes in 20-40 degree facets: the holes' facet edges
                                      //   are creases of this mesh
    // Under the acceptance (floors at this version). Remeshed CAD parts without a single flat edge: taken for noisy
    // scans (no dihedral creases), the section fit alone finds little. Their crease length is short (53 and 115 mm)
    // and mostly defects: smooth free-form surfaces whose edges over 40 degrees are, in ALSTOM_TEST4, 46 of 48 mm at
    // sliver faces flipped back over their neighbours (28 mm at its 12 edges bent by over 150 degrees, which the load
    // report counts as folded, 18 mm at 3 boundary slivers bent by 136-144), in mech-holes-shark 38 of 107 mm at its
    // 4 folded edges and the rest in pinches of one to three edges about single vertices and slivers at its holes'
    // rims (measured by a separate script on the same scaled meshes). Their sharp lines are the section fit's
    // readings of coarse fillets and saddles; those no bent edge bears out are dropped (sharp_support.hpp: ALSTOM_TEST4
    // 100 -> 26 mm of sharp lines, none on a crease before or after; the shark's 58 -> 11 mm, precision 0.13 -> 0.67).
    {"ALSTOM_TEST4", 0.60, 0.0, 30.0},
    {"mech-holes-shark", 0.28, 0.6, 6.0},
};

TEST(FeatureCurvesCgal, CreasesOfCadMeshes) {
  ASSERT_TRUE(fs::exists(fs::path(test::kCgalMeshes) / "fandisk.off"))
      << test::kCgalMeshes << ": CGAL's data meshes are missing (Debian package libcgal-demo; reconfigure after "
      << "installing it)";
  for (const auto& c : kCases) {
    SCOPED_TRACE(c.name);
    const auto r = run_on(fs::path(test::kCgalMeshes) / (std::string(c.name) + ".off"));
    ASSERT_TRUE(r);
    EXPECT_GE(r->f.recall, c.min_recall);
    EXPECT_GE(r->f.sharp_precision, c.min_precision);
    EXPECT_LE(r->f.sharp_mm * (1.0 - r->f.sharp_precision), c.max_off_crease_mm);
  }
}

// Smooth shapes of the same folder with no edge over 40 degrees: coarse spheres (320 faces, facets bending by
// about 12 degrees), an ellipsoid, a blob, the Stanford bunny. The section fit read sharp lines on all of them (453,
// 453, 90, 32 and 742 mm) before sharp_support.hpp asked for bent edges beside a sharp line; none is a crease.
TEST(FeatureCurvesCgal, SmoothShapesHaveNoSharpLines) {
  for (const char* name : {"sphere", "geosphere", "ellipsoid", "blobby", "bunny00"}) {
    SCOPED_TRACE(name);
    const auto r = run_on(fs::path(test::kCgalMeshes) / (std::string(name) + ".off"));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->f.crease_mm, 0.0);  // the premise: nothing to recall
    EXPECT_FALSE(r->set.exact_mesh);
    EXPECT_EQ(r->f.sharp_mm, 0.0);
  }
}

// Fandisk read in metres (1450 mm across, ~20 mm edges): the exact path's per-edge rule misses an edge or two along
// its boundaries between curved surfaces; pieces whose ends face each other across up to two median edges
// (bridge_gap_edges) join. This version: 51 fillet boundary pieces, 4,094 mm; before 64 pieces, 3,793 mm (median
// piece 38 -> 55 mm; the gaps left are three edges or more).
TEST(FeatureCurvesCgal, FandiskFilletBoundariesJoinAcrossMissedEdges) {
  auto loaded = load_mesh((fs::path(test::kCgalMeshes) / "fandisk.off").string(), {.unit = MeshUnit::m});
  ASSERT_TRUE(loaded) << loaded.error();
  auto set = extract_feature_curves(loaded->mesh);
  ASSERT_TRUE(set) << set.error();
  ASSERT_TRUE(set->exact_mesh);
  std::size_t pieces = 0;
  double length = 0.0;
  for (const auto& c : set->curves)
    if (c.type == FeatureCurveType::fillet_boundary) {
      ++pieces;
      length += c.length_mm;
    }
  std::printf("fandisk in metres: %zu fillet boundary pieces, %.0f mm\n", pieces, length);
  EXPECT_LE(pieces, 55u);
  EXPECT_GE(length, 4000.0);
  auto unjoined = extract_feature_curves(loaded->mesh, {.bridge_gap_edges = 0.0});
  ASSERT_TRUE(unjoined);
  std::size_t unjoined_pieces = 0;
  for (const auto& c : unjoined->curves) unjoined_pieces += c.type == FeatureCurveType::fillet_boundary;
  EXPECT_GT(unjoined_pieces, pieces);
}

// Any folder of meshes, for tuning: TAPELINE_SURVEY_DIR=/path ./geometry_tests --gtest_filter='*Survey'.
TEST(FeatureCurvesCgal, Survey) {
  const char* dir = std::getenv("TAPELINE_SURVEY_DIR");
  if (!dir) GTEST_SKIP() << "set TAPELINE_SURVEY_DIR to a folder of meshes";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) run_on(f);
}

}  // namespace
}  // namespace tapeline::geometry
