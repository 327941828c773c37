// Offset and overlap candidates of a stroke against target curves on the imaging plane (Song & Shimada 2009,
// §3.2, Fig. 4-5): the proximity and similarity search, then the exact offset (planar_curve.hpp) of each target
// the stroke runs beside, at the measured distance on the stroke's side, trimmed to the stroke's extent.
//
// The search, per target: every stroke sample's nearest target point (within twice the parallel tolerance);
// d_avg, the mean of those closest-point distances (Eqn. 3.1 as printed averages every stroke-target point
// pair; the mean closest-point distance is what it stands for); aborted above parallel_tolerance_mm (T_p);
// the stroke must run along the target (the mean cosine between the stroke's direction and the target's
// tangent at the feet at least min_direction_cos: a stroke crossing a feature is not its offset) and keep to
// one side of it (side_share of its samples); below overlap_tolerance_mm (T_o) the candidate is the overlap
// (the target itself), otherwise the offset at d_avg (or snapped to offset_step_mm). Trimming (Eqns. 3.2-3.3):
// from the foot of the stroke's first sample on the offset, the stroke's own length along it, in the direction
// it was drawn (against the target's direction too).
// Supports: open and closed targets, targets of many short pieces, strokes drawn either way, several targets or
// both sides qualifying (several candidates, best first; readings of parallel features that give the same curve
// are listed after the best of them as its alternative references — same_curve_as — and named in its same_as, so a
// click can switch which curve a typed distance is measured from), strokes drawn all round a closed target (its whole
// closed offset). Does not support: strokes beside a target over only part of their length (rejected: not every sample
// is near it), offsets measured on the surface (the paper's choice: on the imaging plane, as the driver sees them).
#pragma once

#include "tapeline/geometry/sketch/planar_curve.hpp"

#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tapeline::geometry {

struct OffsetCandidateOptions {
  double parallel_tolerance_mm = 40.0;  // T_p: a stroke whose d_avg exceeds this is no offset of the curve, mm
  double overlap_tolerance_mm = 1.0;    // T_o: below this d_avg the stroke is the curve itself (overlap), mm
  double min_direction_cos = 0.9;       // mean |cos| of the stroke's direction against the curve's tangent at the
                                        //   feet (0.9: within ~25 degrees on average)
  double side_share = 0.9;              // share of the samples (beyond T_o) on the stroke's side of the curve
  double offset_step_mm = 0.0;          // measured distances snapped to multiples of this (0: as measured), mm
  double sample_spacing_mm = 2.0;       // the stroke is measured every this along its length, mm,
  std::size_t max_samples = 40;         //   or at this many points evenly where that would be more (a hand's drift
                                        //   and wobble are slow: 40 samples measure d_avg to ~0.01 mm)
  // Score (lower is better, dimensionless): spread / hand_spread_mm + direction_weight · (1 - |mean cos|) +
  // d_avg / T_p. The spread of a stroke's distances is the same for parallel curves, so among them the nearest
  // wins; a stroke less parallel to a curve (more spread, lower cosine) ranks that curve lower.
  double hand_spread_mm = 1.0;  // a hand's spread beside a guide (0.5-1 mm over a 120 mm stroke), mm
  double direction_weight = 4.0;
  double duplicate_mm = 1.0;  // a reading whose offset runs within this of a better one's all along the stroke is
                              //   the same curve (a parallel feature's offset at its own distance): it is listed
                              //   as that candidate's alternative reference (same_as), not offered again; T_o, the
                              //   distance within which the paper calls two curves one, mm
  std::size_t max_alternatives = 2;  // of those, at most this many (the best) are offered as candidates of their
                                     //   own, after it (alternative references); the rest are only named
};

struct OffsetCandidate {
  std::size_t target = 0;         // index into the targets
  bool overlap = false;           // the target itself (offset 0)
  int side = 0;                   // +1: left of the target's direction, -1 right (0 for an overlap)
  double offset_mm = 0.0;         // the offset's distance (0 for an overlap), mm
  double mean_distance_mm = 0.0;  // d_avg as measured, mm
  double spread_mm = 0.0;         // standard deviation of the samples' distances, mm
  double direction_cos = 0.0;     // mean cosine against the target's tangent (negative: drawn against it)
  PlanarCurve curve;              // the exact offset (or overlap), trimmed, in the stroke's direction, mm
  // Where the stroke lies, for set_offset: its first point, its length along the curve, its direction.
  glm::dvec2 anchor{0.0};
  glm::dvec2 stroke_end{0.0};  // its last point
  double length_mm = 0.0;
  glm::dvec2 stroke_lo{0.0}, stroke_hi{0.0};  // the stroke's bounding box, mm
  bool against = false;                       // drawn against the target's direction
  int lean = 1;  // the side the stroke lies on, by the sign of its signed mean distance (+1 left; +1 at 0): where a
                 //   distance typed on an overlap puts the offset
  double score = 0.0;                        // lower is better (OffsetCandidateOptions says how it is made)
  std::vector<std::size_t> same_as;          // targets whose offset (at their own distance) is this same curve
  std::optional<std::size_t> same_curve_as;  // this reading's curve is that (better) candidate's, measured from
                                             //   another target (index into the same result)
  std::vector<glm::dvec2> beside;            // the target's offset at the measured mean distance on the stroke's
                                             //   side (an overlap: at the distances' signed mean), at the stroke's
                                             //   samples: what the stroke follows (an overlap's fit to the
                                             //   drawing is judged against it), mm
};

// Target curves with their nearest-point indices, built once for many strokes (cell_mm: the indices' grid, a few
// times a feature's point spacing: the searches start at the previous sample's distance, so finer cells cost
// little and test fewer pieces).
class OffsetTargets {
 public:
  explicit OffsetTargets(std::vector<PlanarCurve> curves, double cell_mm = 5.0);
  OffsetTargets(const OffsetTargets&) = delete;
  OffsetTargets& operator=(const OffsetTargets&) = delete;
  [[nodiscard]] const std::vector<PlanarCurve>& curves() const { return m_curves; }
  [[nodiscard]] const PlanarCurveIndex& index(std::size_t i) const { return m_indices[i]; }
  [[nodiscard]] const std::pair<glm::dvec2, glm::dvec2>& box(std::size_t i) const { return m_boxes[i]; }

 private:
  std::vector<PlanarCurve> m_curves;
  std::vector<PlanarCurveIndex> m_indices;                 // m_indices[i] refers to m_curves[i]
  std::vector<std::pair<glm::dvec2, glm::dvec2>> m_boxes;  // of each curve, mm
};

// Candidates of `stroke` (mm on the plane, in drawing order, at least two distinct points) against each target,
// best first. Errors: a stroke with fewer than two distinct points or non-finite coordinates.
tl::expected<std::vector<OffsetCandidate>, std::string> offset_candidates(std::span<const glm::dvec2> stroke,
                                                                          const OffsetTargets& targets,
                                                                          const OffsetCandidateOptions& options = {});
// The same against curves indexed for this call only.
tl::expected<std::vector<OffsetCandidate>, std::string> offset_candidates(std::span<const glm::dvec2> stroke,
                                                                          std::span<const PlanarCurve> targets,
                                                                          const OffsetCandidateOptions& options = {});

// The candidate re-made at an exact distance (the typed value), mm: on the candidate's side (an overlap: the side
// its stroke leans to), a negative value switches the side, 0 is the overlap. Errors: a non-finite distance, nothing
// left of the offset there (inside a tight curve).
tl::expected<OffsetCandidate, std::string> set_offset(const OffsetCandidate& candidate, const PlanarCurve& target,
                                                      double distance_mm);

}  // namespace tapeline::geometry
