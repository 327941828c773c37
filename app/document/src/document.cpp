#include "tapeline/app/document.hpp"

namespace tapeline::app {

namespace {
// What a session stores of a sample: time, position, pressure (tilt, buttons and raw device units are not kept).
bool same_samples(const geometry::Stroke& a, const geometry::Stroke& b) {
  if (a.samples.size() != b.samples.size()) return false;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const auto &x = a.samples[i], &y = b.samples[i];
    if (x.t_ms != y.t_ms || x.position != y.position || x.pressure != y.pressure) return false;
  }
  return true;
}
bool same_plane(const geometry::ImagingPlane& a, const geometry::ImagingPlane& b) {
  return a.origin == b.origin && a.right == b.right && a.up == b.up && a.forward == b.forward;
}
}  // namespace

bool operator==(const DocStroke& a, const DocStroke& b) {
  return a.choice == b.choice && a.offset_mm == b.offset_mm && a.accepted == b.accepted &&
         same_samples(a.stroke, b.stroke);
}
bool operator==(const DocCut& a, const DocCut& b) {
  return a.first_stroke == b.first_stroke && a.end_stroke == b.end_stroke && a.move_out_mm == b.move_out_mm &&
         a.hidden == b.hidden;
}
bool operator==(const Document& a, const Document& b) {
  return a.mesh_path == b.mesh_path && a.mesh_sha256 == b.mesh_sha256 && a.mesh_units == b.mesh_units &&
         a.mesh_repair_weld_mm == b.mesh_repair_weld_mm && a.curves_path == b.curves_path &&
         same_plane(a.plane, b.plane) && a.strokes == b.strokes && a.cuts == b.cuts;
}

}  // namespace tapeline::app
