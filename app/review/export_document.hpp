// Export of a review: the remaining panel and each sub-panel (moved out as shown) as PLY (default), OBJ or STL;
// the loops as 3D polylines (OBJ "l", the seams on the panel) and as their exact pieces (lines and arcs on the
// imaging plane, JSON); a PNG of the current view when a renderer is given. Every file is written atomically.
//
// Supports: any number of cuts (the panel is what no cut took). Does not support: splines in the pieces (loops are
// lines and arcs, free-form readings are written as their polylines' lines).
#pragma once

#include "app.hpp"

#include <tl/expected.hpp>

#include <string>
#include <vector>

namespace tapeline::app {

struct ExportOptions {
  std::string format = "ply";                    // ply | obj | stl
  bool png = true;                               // also the current view as view.png (needs a renderer)
  uint32_t png_width = 1920, png_height = 1080;  // px
};

struct ExportReport {
  std::vector<std::string> files;  // written, in order
};

tl::expected<ExportReport, std::string> export_document(App& app, const std::string& dir, engine::Renderer* renderer,
                                                        const ExportOptions& options = {});

}  // namespace tapeline::app
