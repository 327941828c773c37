// The sketch (Song & Shimada 2009, §3.2-3.3): the imaging plane, the target curves on it — the panel's feature
// curves projected along the view, only their parts visible there — and the curves the designer has accepted.
// A stroke is beautified against this state: template readings (beautify.hpp), offsets and overlaps of every
// target and accepted curve it runs beside (offset_candidates.hpp), tangent connections between the curves its
// ends lie near (tangent_connection.hpp), in one ranked list; the accepted curves close into the loop
// (close_loop.hpp).
//
// Ranking: every candidate is scored by beautify's rules against the drawing (fit error relative to size,
// uncovered length) plus the simplicity penalty of its kind. A constrained reading's penalty is
//   offset / overlap:  constrained_penalty + constrained_rank_weight * (the offset search's own score)
//   connection:        connection_penalty (both ends joined) or connection_one_end_penalty (one end free),
//                      plus connection_beside_penalty where the stroke also has an offset or overlap reading
// constrained_penalty plus the weighted own score is below a line's segment_penalty for a stroke a hand drew
// beside a feature, so a stroke drawn beside a feature, which its offset fits
// as well as any template, reads as the offset first; the own score (spread, direction, distance) orders the
// offsets of parallel curves; a stroke no target runs along (a circle on a flat face) has no constrained reading.
//
// Supports: features visible in part (each visible run is a target of its own), accepted curves as targets of
// later strokes, connections to features and accepted curves (accepted ones are trimmed at the joints).
// Does not support: strokes that snap to several curves in turn (a stroke is one reading), targets measured on the
// surface instead of the plane (the paper's choice: the driver's view).
#pragma once

#include "tapeline/geometry/core/imaging_plane.hpp"
#include "tapeline/geometry/features/feature_curves.hpp"
#include "tapeline/geometry/mesh/visibility_index.hpp"
#include "tapeline/geometry/sketch/beautify.hpp"
#include "tapeline/geometry/sketch/close_loop.hpp"
#include "tapeline/geometry/sketch/offset_candidates.hpp"
#include "tapeline/geometry/sketch/tangent_connection.hpp"

#include <tl/expected.hpp>

#include <memory>
#include <string>
#include <vector>

namespace tapeline::geometry {

// A visible run of a feature curve on the imaging plane.
struct TargetCurve {
  int feature_id = 0;                               // the curve's id in the curves file
  FeatureCurveType type = FeatureCurveType::sharp;  // what it is
  std::size_t run = 0;                              // which visible run of that feature (0 when all of it shows)
  PlanarCurve curve;  // mm on the plane, as a polyline of its points (collinear runs as one piece)
};

struct VisibleTargetOptions {
  double occlusion_tolerance_mm = 0.5;   // a curve point is hidden when the first surface hit lies this much nearer
                                         //   the viewer than the point (the curves' points lie on the mesh to
                                         //   ~0.1 mm; what hides a point is a part of the panel in front), mm
  double min_run_mm = 5.0;               // visible runs shorter than this are no targets, mm
  double collinear_tolerance_mm = 1e-9;  // a curve point within this of the segment between its neighbours is
                                         //   dropped (drop_collinear_points): a straight run is one line piece, the
                                         //   same curve to rounding, and the offset search's cost falls with the
                                         //   number of pieces (the bundled panel's 34,212 pieces become 5,787), mm
};

// The feature curves projected onto `plane`, split into their visible runs (a point is visible when no surface
// lies in front of it along the view: the first hit through its projection is at its own depth). Without a mesh
// (nullptr) every curve is wholly visible.
std::vector<TargetCurve> visible_targets(const FeatureCurveSet& curves, const ImagingPlane& plane,
                                         const PanelMesh* mesh = nullptr, const VisibilityIndex* index = nullptr,
                                         const VisibleTargetOptions& options = {});

// A curve the designer accepted: the reading chosen for a stroke, and its exact geometry (trimmed where a later
// connection joined it).
struct AcceptedCurve {
  std::size_t stroke = 0;  // index of the stroke it was drawn with
  Candidate candidate;     // the reading as chosen
  PlanarCurve curve;       // exact geometry, mm
  bool exact = true;       // offsets, overlaps, lines, arcs, composites, connections; false: free-form, ellipses
};

// The exact geometry of any candidate: constrained ones carry it; lines, arcs, circles and composites are read
// back from their parameters; ellipses and free-form curves are their sampled points.
PlanarCurve candidate_curve(const Candidate& c);
bool candidate_is_exact(const Candidate& c);

struct SketchOptions {
  BeautifyOptions beautify{};
  OffsetCandidateOptions offset{};
  ConnectionOptions connection{};
  double constrained_penalty = 0.0;           // an offset's or overlap's kind penalty (a line pays 0.02)
  double constrained_rank_weight = 0.005;     // times the offset search's own score (0.5-1 for a hand's stroke
                                              //   beside a feature: 0.003-0.005; a loose one, 4: a line's 0.02)
  double connection_penalty = 0.008;          // a connection joined at both ends: above a good offset's (a stroke
                                              //   along a feature whose ends reach other curves is its offset),
                                              //   below an arc's 0.024 (a stroke turning between two curves)
  double connection_one_end_penalty = 0.03;   // a connection with one end free
  double connection_beside_penalty = 0.01;    // extra, where the stroke also reads as an offset or overlap (it runs
                                              //   beside a curve: a side of an offset rectangle whose ends overlap
                                              //   the neighbouring sides is that offset, not a connection of them)
  double connection_max_deviation_mm = 10.0;  // connections straying farther than this from the stroke are no
                                              //   reading of it, mm
  double candidate_spacing_mm = 0.5;          // constrained candidates' points are sampled this finely, mm
  LoopClosingOptions loop{};
};

class SketchState {
 public:
  SketchState(ImagingPlane plane, std::vector<TargetCurve> targets);
  [[nodiscard]] const ImagingPlane& plane() const { return m_plane; }
  [[nodiscard]] const std::vector<TargetCurve>& targets() const { return m_targets; }
  [[nodiscard]] const std::vector<AcceptedCurve>& accepted() const { return m_accepted; }

  // Every reading of `stroke` against this state, best first (never empty for a valid stroke).
  [[nodiscard]] tl::expected<CandidateList, std::string> beautify(const Stroke& stroke,
                                                                  const SketchOptions& options = {}) const;
  // An offset or overlap reading of `stroke` re-made at an exact distance (the typed value, mm; negative switches
  // the side, 0 is the overlap). Errors: not an offset or overlap, its curve is gone, nothing left at that distance.
  [[nodiscard]] tl::expected<Candidate, std::string> set_offset(const Stroke& stroke, const Candidate& candidate,
                                                                double distance_mm,
                                                                const SketchOptions& options = {}) const;
  // Accepts a reading of stroke `stroke`: it joins the accepted curves (and the targets of later strokes); a
  // connection trims the accepted curves it joins at its joints. Errors (the state is unchanged): a candidate
  // with no geometry, a connection to an accepted curve that is no longer there.
  tl::expected<void, std::string> accept(std::size_t stroke, const Candidate& candidate);
  // The accepted curves closed into one loop (close_loop.hpp's errors name them as "curve k (stroke s, kind)").
  [[nodiscard]] tl::expected<ClosedLoop, std::string> close(const LoopClosingOptions& options = {}) const;
  [[nodiscard]] std::string curve_name(std::size_t accepted_index) const;

 private:
  ImagingPlane m_plane;
  std::vector<TargetCurve> m_targets;
  std::unique_ptr<OffsetTargets> m_target_index;  // over m_targets' curves, built once
  std::vector<AcceptedCurve> m_accepted;
};

}  // namespace tapeline::geometry
