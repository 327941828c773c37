// Everything the review app shows that is not the document: the readings of every stroke, the accepted curves of
// the loop being drawn and whether they close, and the panel with every cut made. Re-made from the document
// (derive_state), deterministically, so undo, redo and a reloaded session give the same geometry bit for bit.
//
// Supports: any number of loops, each cut in turn out of the panel as left by the earlier cuts; cuts re-used from
// the previous derivation when the strokes and cuts before them did not change.
// Does not support: moving a sub-panel in the mesh (a move-out is a display offset; export applies it).
#pragma once

#include "tapeline/app/document.hpp"
#include "tapeline/geometry/mesh/mesh.hpp"
#include "tapeline/geometry/mesh/visibility_index.hpp"
#include "tapeline/geometry/scissor/scissor.hpp"
#include "tapeline/geometry/sketch/sketch.hpp"

#include <tl/expected.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace tapeline::app {

// The inputs a document is read against: the panel as loaded (mm) and the visible feature curves on its plane.
struct SketchInputs {
  std::shared_ptr<const geometry::PanelMesh> mesh;  // as loaded, before any cut, mm
  geometry::FeatureCurveSet features;               // on the mesh, mm
  std::vector<geometry::TargetCurve> targets;       // the visible runs of `features` on the document's plane
  geometry::SketchOptions options{};
};

struct StrokeReading {
  geometry::CandidateList list;  // every reading, best first; list.current == the document's choice
  geometry::Candidate shown;     // the chosen reading, at the typed distance when one was typed
};

struct CutState {
  std::size_t first_stroke = 0, end_stroke = 0;
  geometry::ClosedLoop loop;        // on the plane
  geometry::ScissorResult result;   // region, normal, areas
  double projected_area_mm2 = 0.0;  // the sub-panel's shadow on the plane
  std::vector<glm::dvec3> seam;     // the seam on the panel, mm
};

struct DerivedState {
  std::vector<StrokeReading> readings;               // one per document stroke
  std::vector<geometry::AcceptedCurve> open_curves;  // accepted curves of the loop being drawn
  std::vector<std::string> open_curve_names;         // "curve k (stroke s, kind)"
  std::optional<geometry::ClosedLoop> open_loop;     // when they close
  std::string open_loop_problem;                     // why they do not (empty when closed or none yet)
  std::shared_ptr<const geometry::PanelMesh> mesh;   // the panel after every cut (shared with the next state)
  std::vector<CutState> cuts;
};

// Re-makes the derived state of `doc`. `previous` (may be null) lends the cuts whose strokes did not change.
// Errors name the stroke or cut and the reason (a choice past the list, a distance that leaves nothing, a loop
// that does not close or does not cut); the caller keeps its old document and state.
tl::expected<DerivedState, std::string> derive_state(const SketchInputs& in, const Document& doc,
                                                     const Document* previous_doc, const DerivedState* previous);

// Whether deriving `doc` after `previous` cuts the panel (a copy of the mesh, its index and the scissor: the long
// part, ~1 s a cut at 1M faces), rather than re-using every cut `previous` has.
bool derivation_cuts(const Document& doc, const Document* previous_doc, const DerivedState* previous);

// The loop's polygon strays at most this far from its exact pieces (inside the cut's 0.01 mm), mm.
inline constexpr double kLoopChordToleranceMm = 0.002;

}  // namespace tapeline::app
