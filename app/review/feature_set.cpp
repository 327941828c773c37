#include "feature_set.hpp"

#include "tapeline/geometry/core/format.hpp"

#include <iostream>

namespace tapeline::app {

namespace g = geometry;

tl::expected<g::FeatureCurveSet, std::string> load_feature_set(const std::string& path, const std::string& mesh_path,
                                                               const g::PanelMesh* mesh, const std::string& mode) {
  if (path.empty()) {
    g::FeatureOptions fo;
    fo.mode = mode == "exact"  ? g::FeatureMode::exact
              : mode == "scan" ? g::FeatureMode::scan
                               : g::FeatureMode::automatic;
    auto set = g::extract_feature_curves(*mesh, fo);
    if (!set) return tl::unexpected(mesh_path + ": " + set.error());
    return set;
  }
  if (!mesh) return g::read_feature_curves(path);
  auto imported = g::import_feature_curves(path, *mesh);
  if (!imported) return tl::unexpected(imported.error());
  if (imported->points > 0 && double(imported->far_points) > kForeignCurvesShare * double(imported->points))
    return tl::unexpected(path + ": " + std::to_string(imported->far_points) + " of " +
                          std::to_string(imported->points) + " curve points lie farther than 1 mm from " + mesh_path +
                          g::detail::fmt(" (up to %.1f mm): these curves are not of this mesh (or not in mm)",
                                         imported->max_distance_mm));
  for (const auto& w : imported->warnings) std::cerr << "tapeline: " << path << ": " << w << "\n";
  return std::move(imported->set);
}

}  // namespace tapeline::app
