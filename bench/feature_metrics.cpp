// Feature-extraction figures on generated panels against the generator's ground truth, with options
// overridden: feature_metrics [cad|scan] [faces=N] [noise=MM] [seed=N] [name=value ...]
#include "feature_match.hpp"
#include "knobs.hpp"
#include "tapeline/geometry/features/feature_curves.hpp"
#include "tapeline/geometry/mesh/panel_generator.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>

int main(int argc, char** argv) {
  using namespace tapeline::geometry;
  GenerateOptions g{.target_faces = 60000, .seed = 3, .triangulation = Triangulation::scan, .scan_noise_mm = 0.05};
  FeatureOptions o;
  // The extraction's options by name.
  // clang-format off
  static constexpr std::pair<const char*, double FeatureOptions::*> kKnobs[] = {
      {"normal_radius_mm", &FeatureOptions::normal_radius_mm}, {"max_radius_mm", &FeatureOptions::max_radius_mm},
      {"sharp_width_mm", &FeatureOptions::sharp_width_mm}, {"min_length_mm", &FeatureOptions::min_length_mm},
      {"profile_half_width_mm", &FeatureOptions::profile_half_width_mm},
      {"profile_bin_mm", &FeatureOptions::profile_bin_mm}, {"bridge_gap_mm", &FeatureOptions::bridge_gap_mm},
      {"bridge_gap_edges", &FeatureOptions::bridge_gap_edges},
      {"merge_distance_mm", &FeatureOptions::merge_distance_mm}, {"spike_mm", &FeatureOptions::spike_mm},
      {"corner_angle_deg", &FeatureOptions::corner_angle_deg}, {"bend_angle_deg", &FeatureOptions::bend_angle_deg},
      {"curvature_jump", &FeatureOptions::curvature_jump},
      {"max_fillet_radius_mm", &FeatureOptions::max_fillet_radius_mm},
      {"far_agreement_mm", &FeatureOptions::far_agreement_mm}, {"min_region_mm2", &FeatureOptions::min_region_mm2},
      {"tangent_span_factor", &FeatureOptions::tangent_span_factor},
      {"sharp_support_deg", &FeatureOptions::sharp_support_deg},
      {"sharp_support_edges", &FeatureOptions::sharp_support_edges},
      {"sharp_support_share", &FeatureOptions::sharp_support_share}};
  // clang-format on
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "cad") == 0) g.triangulation = Triangulation::cad;
    if (std::strcmp(argv[i], "scan") == 0) g.triangulation = Triangulation::scan;
  }
  tapeline::bench::Knobs k;
  for (const auto& [name, member] : kKnobs) k.add(name, &(o.*member));
  k.add("noise", &g.scan_noise_mm);
  k.add("faces", &g.target_faces);
  k.add("seed", &g.seed);
  k.add("threads", &o.threads);
  k.add("cross_plateaus", &o.cross_plateaus);
  k.add("fit_stride", &o.fit_stride);
  int mode = 0;  // FeatureMode: 0 automatic, 1 exact, 2 scan
  k.add("mode", &mode);
  if (!k.apply(argc, argv)) return 2;
  o.mode = mode == 1 ? FeatureMode::exact : mode == 2 ? FeatureMode::scan : FeatureMode::automatic;
  auto panel = generate_panel(default_panel_design(), g);
  if (!panel) {
    std::fprintf(stderr, "%s\n", panel.error().c_str());
    return 1;
  }
  auto set = extract_feature_curves(panel->mesh, o);
  if (!set) {
    std::fprintf(stderr, "%s\n", set.error().c_str());
    return 1;
  }
  constexpr double kStep = 0.25, kTolerance = 0.5;  // as the tests
  const auto m = tapeline::test::match_curve_sets(set->curves, panel->curves, kTolerance, kStep);
  if (std::getenv("MESH_BOUND")) {
    // Curves on the mesh can match a truth sample only where the mesh itself comes that close to it.
    const auto bound =
        tapeline::test::mesh_recall_bound(ClosestPointIndex(panel->mesh), panel->curves, kTolerance, kStep);
    std::printf(
        "mesh bound: %.3f of the truth lies within %.2f mm of the mesh (the best recall of curves on it), "
        "mean distance %.3f mm\n",
        bound.recall_bound, kTolerance, bound.mean_distance_mm);
  }
  if (const char* out = std::getenv("CURVES_OUT")) {
    // The curves themselves, to compare two versions' output (scripts/compare_outputs.sh).
    std::FILE* f = std::fopen(out, "wb");
    const std::string json = feature_curves_json(*set);
    if (!f || std::fwrite(json.data(), 1, json.size(), f) != json.size() || std::fclose(f) != 0) {
      std::fprintf(stderr, "%s: cannot write the curves\n", out);
      return 1;
    }
  }
  if (std::getenv("PER_CURVE")) {
    // Recall per truth curve.
    for (const auto& c : panel->curves) {
      const auto one = tapeline::test::match_curve_sets(set->curves, std::vector<TruthCurve>{c}, kTolerance, kStep);
      std::printf("  truth %2d %-28s r=%5.1f len %7.1f recall %.3f\n", c.id, c.source.c_str(), c.fillet_radius,
                  one.truth_mm, one.recall);
    }
  }
  std::printf(
      "%zu faces, %s path: %zu curves, %.0f ms; precision %.3f recall %.3f mean %.3f mm (extracted %.0f, truth %.0f "
      "mm)\n",
      panel->mesh.n_faces(), set->exact_mesh ? "exact" : "scan", set->curves.size(), set->extract_ms, m.precision,
      m.recall, m.mean_distance_mm, m.extracted_mm, m.truth_mm);
}
