// Crease figures of feature curves on a mesh without ground truth (the real CAD meshes of CGAL's data set): the
// creases are the mesh's own edges whose dihedral angle exceeds a bound. Recall: the share of crease length
// (dihedral > recall_dihedral_deg) that any curve comes within `tolerance` of; sharp precision: the share of
// the length of the curves typed sharp that lies within `tolerance` of an edge whose dihedral exceeds
// precision_dihedral_deg. Length-weighted by densifying both sides every `step` (feature_match.hpp).
#pragma once

#include "feature_match.hpp"
#include "tapeline/geometry/features/feature_curves.hpp"
#include "tapeline/geometry/mesh/mesh.hpp"

#include <glm/glm.hpp>

#include <cmath>
#include <numbers>
#include <vector>

namespace tapeline::test {

struct CreaseFigures {
  double recall = 0.0;           // crease length (dihedral > recall bound) near any curve / crease length
  double sharp_precision = 0.0;  // sharp-curve length near an edge with dihedral > precision bound / sharp length
  double crease_mm = 0.0;        // crease length (dihedral > recall bound), mm
  double sharp_mm = 0.0;         // length of the curves typed sharp, mm
};

struct EdgePolyline {
  std::vector<glm::dvec3> points;
  bool closed = false;
};

// The interior edges of `mesh` whose dihedral angle exceeds `min_dihedral_deg`, each as a two-point polyline.
inline std::vector<EdgePolyline> crease_edges(const geometry::PanelMesh& mesh, double min_dihedral_deg) {
  std::vector<EdgePolyline> out;
  const double min_rad = min_dihedral_deg * std::numbers::pi / 180.0;
  for (auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const auto h = mesh.halfedge_handle(e, 0), ho = mesh.halfedge_handle(e, 1);
    const auto n0 = mesh.calc_face_normal(mesh.face_handle(h)), n1 = mesh.calc_face_normal(mesh.face_handle(ho));
    const double c = std::clamp(double(n0 | n1), -1.0, 1.0);
    if (!(std::acos(c) > min_rad)) continue;
    const auto a = mesh.point(mesh.from_vertex_handle(h)), b = mesh.point(mesh.to_vertex_handle(h));
    out.push_back({{{a[0], a[1], a[2]}, {b[0], b[1], b[2]}}, false});
  }
  return out;
}

inline CreaseFigures crease_figures(const geometry::PanelMesh& mesh, const geometry::FeatureCurveSet& set,
                                    double recall_dihedral_deg, double precision_dihedral_deg, double tolerance,
                                    double step) {
  CreaseFigures f;
  const auto creases = crease_edges(mesh, recall_dihedral_deg);
  const MatchFigures r = match_curve_sets(set.curves, creases, tolerance, step);
  f.recall = r.recall;
  f.crease_mm = r.truth_mm;
  std::vector<geometry::FeatureCurve> sharp;
  for (const auto& c : set.curves)
    if (c.type == geometry::FeatureCurveType::sharp) sharp.push_back(c);
  const MatchFigures p = match_curve_sets(sharp, crease_edges(mesh, precision_dihedral_deg), tolerance, step);
  f.sharp_precision = sharp.empty() ? 1.0 : p.precision;
  f.sharp_mm = p.extracted_mm;
  return f;
}

}  // namespace tapeline::test
