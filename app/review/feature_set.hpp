// The feature curves a sketch is read against: from a curves file (snapped to the mesh, refused when it is for
// another mesh), or extracted from the mesh.
#pragma once

#include "tapeline/geometry/features/feature_curves.hpp"
#include "tapeline/geometry/mesh/mesh.hpp"

#include <tl/expected.hpp>

#include <string>

namespace tapeline::app {

// A curves file whose points lie mostly farther than the import's snap tolerance from the mesh is for another
// mesh (or in other units): more than this share of far points is an error, not a warning.
inline constexpr double kForeignCurvesShare = 0.5;

// `path` empty: extracted from `mesh` with `mode` ("auto", "exact", "scan"). `mesh` null: the file as it is.
// Warnings of the import are printed to stderr, naming the file.
tl::expected<geometry::FeatureCurveSet, std::string> load_feature_set(const std::string& path,
                                                                      const std::string& mesh_path,
                                                                      const geometry::PanelMesh* mesh,
                                                                      const std::string& mode = "auto");

}  // namespace tapeline::app
