// tapeline beautify / sketch: strokes beautified (alone, or in order against the sketch state), the accepted
// curves closed into a loop and projected onto the panel.
#pragma once

#include "scene.hpp"

#include <string>
#include <vector>

namespace tapeline::app {

struct BeautifyArgs {
  std::string strokes, out;
  std::string curves;  // optional: target curves (curves JSON or OBJ)
  std::string mesh;    // optional: visibility of the curves (and snapping them to it)
  MeshFileArgs file;   // the mesh file's unit and repairs
};
int run_beautify(const BeautifyArgs& a);

struct SketchArgs {
  std::string mesh, curves, strokes, out;
  MeshFileArgs file;                 // the mesh file's unit and repairs
  std::vector<std::string> choose;   // "STROKE:CANDIDATE"
  std::vector<std::string> offsets;  // "STROKE:MM"
  std::string mode = "auto";         // feature extraction when no curves are given
};
int run_sketch(const SketchArgs& a);

}  // namespace tapeline::app
