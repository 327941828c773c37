// Fillet boundaries of an exact mesh re-located across the fillets (see exact_fillet_refinement.hpp).
#include "exact_fillet_refinement.hpp"

#include "cross_section.hpp"
#include "feature_common.hpp"
#include "scan_tables.hpp"

#include <algorithm>
#include <cmath>

namespace tapeline::geometry::feature_steps {

namespace {

// A chain following the mesh's rows turns by a degree or two per vertex (the generator's feature-aligned panel: median
// 0.6°, CGAL's fandisk 0.5°, blade 0°); one cutting across the faces by tens of degrees (the generator's panel
// tessellated irregularly: 17-27° at 60k-1M faces; CGAL's fandisk_large 51°, anchor_dense 26°, patch-20 33°).
constexpr double kZigZagDeg = 15.0;
// Fewer chain vertices than this say nothing of the tessellation (CGAL's patch-20: 20, a few short chains).
constexpr std::size_t kZigZagVertices = 100;

}  // namespace

bool chains_zig_zag(const std::vector<Chain>& chains) {
  std::vector<double> turns;  // rad
  for (const auto& c : chains)
    for (std::size_t i = 1; i + 1 < c.points.size(); ++i) {
      const glm::dvec3 a = c.points[i] - c.points[i - 1], b = c.points[i + 1] - c.points[i];
      const double la = glm::length(a), lb = glm::length(b);
      if (la > 0 && lb > 0) turns.push_back(std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0)));
    }
  if (turns.size() < kZigZagVertices) return false;
  std::nth_element(turns.begin(), turns.begin() + std::ptrdiff_t(turns.size() / 2), turns.end());
  return turns[turns.size() / 2] >= kZigZagDeg * kPi / 180.0;
}

std::vector<RawCurve> refine_exact_fillet_boundaries(const PanelMesh& mesh, const FaceTables& faces,
                                                     const std::vector<Chain>& chains, const FeatureOptions& o) {
  ScanTables s;
  scan_face_geometry(mesh, faces, o, s);
  const ClosestPointIndex closest(mesh);
  const CrossSection section(mesh, faces, s, o);
  std::vector<RawCurve> curves = refined_curves(section.refine_chains(chains, closest), o);
  // The crease step's lines are the sharp lines here (as on the scan path where it runs): the fit's narrow ramps
  // are a crease's duplicate a facet off it or a fillet two facets across (kept where bent edges bear them out,
  // they cost CGAL's anchor_dense 1.000 -> 0.905 sharp precision and found the generator's 25° knee: 1M-face
  // irregular panel 0.834 / 0.822 -> 0.840 / 0.854).
  std::erase_if(curves, [](const RawCurve& c) { return c.type == FeatureCurveType::sharp; });
  return curves;
}

}  // namespace tapeline::geometry::feature_steps
