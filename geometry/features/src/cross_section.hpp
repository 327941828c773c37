// The scan path's step 3: every border point re-located on the surface's cross-section (feature_curves.hpp,
// step 3): the sin θ profile across the border fitted by flat–ramp–flat, creases checked by a position fit,
// fillet tangent points from a line–arc–line fit of the section's vertices, the fillet's far boundary
// re-fitted from its own side, and across a plateau beyond it the next fillet's start; every fit_stride-th point
// fitted first and the points between taken midway where their fitted neighbours run straight (else fitted too).
// Then the refined points become curves (refined_curves.cpp).
// Supports: any border direction (the section is re-taken across the feature's axis), threads (the result
// does not depend on their number). Does not support: two fillets in one cross-section window, far flats
// under 1 mm wide.
#pragma once

#include "chains.hpp"
#include "finish_curves.hpp"
#include "grid3.hpp"
#include "scan_tables.hpp"

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tapeline::geometry::feature_steps {

// One border point's result.
struct Refined {
  bool ok = false;
  glm::dvec3 point{0.0};  // mm, on the mesh
  bool sharp = false;
  double radius = 0.0;  // mm (fillets)
  bool far_ok = false;  // the fillet's other boundary (the ramp's far end) was placed
  glm::dvec3 far_point{0.0};
  bool cross_ok = false;  // beyond a narrow flat past the far boundary, the next fillet's boundary
  glm::dvec3 cross_point{0.0};
  double far_flat_mm = 0.0;  // how far the far side was seen flat beyond it, mm
};

// The border chains re-sampled, and every point's result: chain k's points are refined[first_point[k] ...]
// (none when FeatureOptions::refine is off).
struct RefinedChains {
  std::vector<Chain> resampled;
  std::vector<std::size_t> first_point;
  std::vector<Refined> refined;
};

struct CrossSectionScratch;

class CrossSection {
 public:
  CrossSection(const PanelMesh& mesh, const FaceTables& faces, const ScanTables& scan, const FeatureOptions& o);
  // Every border point's fits, independent of each other: in parallel; the fitted points placed on the mesh by
  // `closest` (the same mesh's).
  [[nodiscard]] RefinedChains refine_chains(const std::vector<Chain>& chains, const ClosestPointIndex& closest) const;

 private:
  // Flat–ramp–flat breakpoints (bins b1 <= b2) and levels of sin θ (ours a, the far side's b).
  struct RampFit {
    int b1 = -1, b2 = -1;
    double a = 0.0, b = 0.0;
  };
  Refined refine(CrossSectionScratch& sc, const glm::dvec3& p, const glm::dvec3& u, const glm::dvec3& n) const;
  Refined refine_across(CrossSectionScratch& sc, const glm::dvec3& p, const glm::dvec3& u, const glm::dvec3& n,
                        glm::dvec3& far, double flat_mm) const;
  Refined refine_once(CrossSectionScratch& sc, const glm::dvec3& p, const glm::dvec3& u, const glm::dvec3& n,
                      glm::dvec3* far_normal, double flat_mm) const;
  void gather_window(CrossSectionScratch& sc, const glm::dvec3& p, const glm::dvec3& u, const glm::dvec3& n,
                     const glm::dvec3& t, double flat_mm) const;
  void bin_profile(CrossSectionScratch& sc, const glm::dvec3& u, const glm::dvec3& n) const;
  [[nodiscard]] RampFit fit_ramp(const CrossSectionScratch& sc, double flat_mm) const;
  const std::vector<glm::dvec3>& vertex_section(CrossSectionScratch& sc, const glm::dvec3& p, const glm::dvec3& u,
                                                const glm::dvec3& n, const glm::dvec3& t, double flat_mm) const;

  const PanelMesh& m_mesh;
  const FaceTables& m_faces;
  const ScanTables& m_scan;
  const FeatureOptions& m_o;
  double m_w;      // the cross-section window each side, mm
  double m_along;  // the window's half-width along the border, mm
  double m_bin;    // profile bin, mm
  int m_nbins;
  std::vector<double> m_inv_ramp;  // 1 / (k bins' width) for a ramp k bins wide, 1/mm
  detail::Grid3 m_centroid_grid;
  // A live face's data, stored in the centroid grid's cell order (m_cell_start[k]: cell k's first).
  struct FaceRecord {
    glm::dvec3 centroid, normal;  // mm; unit
    double area, longest_edge;    // mm², mm
    uint32_t face;                // the face's index
  };
  std::vector<FaceRecord> m_records;
  std::vector<uint32_t> m_cell_start;
  double m_longest_edge = 0.0;  // the live faces' longest edge, mm
};

// The refined points as curves: runs of good points per chain (typed sharp by majority), the far boundaries
// and plateau crossings as fillet boundaries of their own (gaps over bridge_gap_mm split them), spikes off
// each run dropped.
std::vector<RawCurve> refined_curves(const RefinedChains& chains, const FeatureOptions& o);

}  // namespace tapeline::geometry::feature_steps
