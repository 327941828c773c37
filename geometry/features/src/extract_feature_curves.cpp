// extract_feature_curves: checks the mesh, builds the face and edge tables, picks the path (exact on
// CAD-like meshes, where most dihedral angles are zero; scan otherwise) and runs it; the curves JSON.
// The method of each path is described in feature_curves.hpp; the steps live in the files named after them.
#include "tapeline/geometry/features/feature_curves.hpp"

#include "extraction_paths.hpp"
#include "face_tables.hpp"
#include "tapeline/geometry/core/format.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>

namespace tapeline::geometry {

using detail::fmt;

const char* to_string(FeatureCurveType t) {
  switch (t) {
    case FeatureCurveType::sharp: return "sharp";
    case FeatureCurveType::fillet_boundary: return "fillet_boundary";
    case FeatureCurveType::outline: return "outline";
    case FeatureCurveType::imported: return "imported";
  }
  return "?";
}

tl::expected<FeatureCurveSet, std::string> extract_feature_curves(const PanelMesh& mesh, const FeatureOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (mesh.n_faces() == 0) return tl::unexpected(std::string("the mesh has no faces"));
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      return tl::unexpected(fmt("vertex %d is not finite", v.idx()));
  }
  const feature_steps::FaceTables faces = feature_steps::face_tables(mesh, o.threads);
  // Exact (CAD-like) meshes: flat regions are exactly flat, so most dihedral angles are zero and features are
  // chains of mesh edges, found exactly and fast; noisy scans take the scale-aware path. Dihedrals are kept
  // as cosines; the angle is taken only where it is needed.
  const feature_steps::EdgeDihedrals dihedrals = feature_steps::edge_dihedrals(mesh, faces, o);
  FeatureCurveSet set;
  set.median_dihedral_deg = dihedrals.median_deg;
  // Median below the threshold <=> more than half of the interior edges are.
  set.exact_mesh = o.mode == FeatureMode::exact || (o.mode == FeatureMode::automatic && dihedrals.interior > 0 &&
                                                    2 * dihedrals.below_exact > dihedrals.interior);
  // Creases by dihedral angle, on any tessellation, for both paths (not on a noisy scan).
  const bool noisy = !set.exact_mesh && feature_steps::noisy_scan(dihedrals, o);
  const feature_steps::CreaseEdges creases = feature_steps::crease_edges(mesh, dihedrals, o, noisy);
  if (set.exact_mesh)
    feature_steps::extract_exact(mesh, faces, dihedrals, creases, o, set);
  else
    feature_steps::extract_scan(mesh, faces, creases, o, set);
  set.extract_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return set;
}

std::string feature_curves_json(const FeatureCurveSet& set) {
  nlohmann::ordered_json j;
  j["units"] = "mm";
  auto& arr = j["curves"] = nlohmann::ordered_json::array();
  for (const auto& c : set.curves) {
    nlohmann::ordered_json o;
    o["id"] = c.id;
    o["type"] = to_string(c.type);
    o["closed"] = c.closed;
    o["length_mm"] = c.length_mm;
    if (c.type == FeatureCurveType::fillet_boundary) o["fillet_radius_mm"] = c.fillet_radius_mm;
    auto& pts = o["points"] = nlohmann::ordered_json::array();
    for (const auto& p : c.points) pts.push_back({p.x, p.y, p.z});
    arr.push_back(o);
  }
  return j.dump() + "\n";
}

}  // namespace tapeline::geometry
