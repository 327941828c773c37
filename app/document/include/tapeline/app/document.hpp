// The review app's document: what a session holds and nothing else. Everything on screen (candidates, the loop,
// the cut panel, GPU buffers) is derived from it and can be rebuilt from it (app.hpp); undo restores an earlier
// document and re-derives, so a stroke undone after a cut takes the cut with it.
//
// The strokes are the raw drawing (every sample, mm on the imaging plane), not their readings: each stroke keeps
// which candidate was chosen and the typed distance, and the readings are re-made from the strokes on load, so a
// session reloads to the same geometry bit for bit (the derivation is deterministic).
#pragma once

#include "tapeline/geometry/core/imaging_plane.hpp"
#include "tapeline/geometry/sketch/stroke.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace tapeline::app {

struct DocStroke {
  geometry::Stroke stroke;          // every sample as drawn, mm on the plane
  std::size_t choice = 0;           // the shown / accepted candidate, index into its ranked list
  std::optional<double> offset_mm;  // typed distance of an offset / overlap reading (negative: the other side), mm
  bool accepted = false;            // false only for the latest stroke while its reading is still being chosen
};

// A cut: the loop closed from strokes [first_stroke, end_stroke), scissored out of the panel.
struct DocCut {
  std::size_t first_stroke = 0;
  std::size_t end_stroke = 0;
  double move_out_mm = 0.0;  // how far the sub-panel is moved out along its average normal, mm
  bool hidden = false;       // the sub-panel is not drawn
};

struct Document {
  std::string mesh_path;    // as given (relative paths are relative to the working folder)
  std::string mesh_sha256;  // of the mesh file's bytes, lower-case hex
  std::string mesh_units = "mm";
  std::optional<double> mesh_repair_weld_mm;  // set: the panel is loaded with --repair, welding at this distance, mm
  std::string curves_path;                    // feature curves file; empty: extracted from the mesh
  geometry::ImagingPlane plane;
  std::vector<DocStroke> strokes;
  std::vector<DocCut> cuts;  // in order; their stroke ranges follow each other

  // The first stroke of the loop being drawn now (after the last cut).
  [[nodiscard]] std::size_t open_loop_start() const { return cuts.empty() ? 0 : cuts.back().end_stroke; }
};

bool operator==(const DocStroke& a, const DocStroke& b);
bool operator==(const DocCut& a, const DocCut& b);
bool operator==(const Document& a, const Document& b);

}  // namespace tapeline::app
