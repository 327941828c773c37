// libFuzzer target: the strokes.json reader (with its optional plane) and, on whatever it accepts, the template
// beautifier and the sketch: each stroke read against three fixed target curves and the curves accepted before
// it (offsets, overlaps, connections), its first reading accepted, and the accepted curves closed at the end.
#include "tapeline/geometry/sketch/beautify.hpp"
#include "tapeline/geometry/sketch/sketch.hpp"
#include "tapeline/geometry/sketch/stroke_io.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

namespace g = tapeline::geometry;

namespace {

// The sorted, finite, never empty list every successful reading gives.
void check_list(const g::CandidateList& list, bool needs_freeform) {
  if (list.candidates.empty()) __builtin_trap();
  bool freeform = false;
  for (std::size_t i = 0; i < list.candidates.size(); ++i) {
    const auto& c = list.candidates[i];
    freeform = freeform || c.kind == g::CandidateKind::freeform;
    if (!std::isfinite(c.score) || c.points.empty()) __builtin_trap();
    // Sorted by score, but for a best conic's simpler relative (circle after ellipse, arc after elliptic arc),
    // which rank() moves up to second place.
    const auto best = list.candidates.front().kind;
    const bool relative_second =
        list.candidates.size() > 1 &&
        ((best == g::CandidateKind::ellipse && list.candidates[1].kind == g::CandidateKind::circle) ||
         (best == g::CandidateKind::elliptic_arc && list.candidates[1].kind == g::CandidateKind::arc));
    const std::size_t before = (relative_second && i == 2) ? 0 : i - 1;
    if (i > 0 && !(relative_second && i == 1) && c.score < list.candidates[before].score) __builtin_trap();
    const bool constrained = c.kind == g::CandidateKind::offset || c.kind == g::CandidateKind::overlap ||
                             c.kind == g::CandidateKind::connection;
    if (constrained && (!c.exact || c.exact->pieces.empty())) __builtin_trap();
  }
  if (needs_freeform && !freeform) __builtin_trap();
}

std::vector<g::TargetCurve> targets() {
  std::vector<g::TargetCurve> t(3);
  t[0].feature_id = 0;
  t[0].curve = g::polyline_curve(std::vector<glm::dvec2>{{0, 0}, {100, 0}}, false);
  t[1].feature_id = 1;
  t[1].curve.pieces.push_back(g::CurvePiece::arc_of({50, 60}, 30, 0.0, 2 * std::numbers::pi));
  t[1].curve.closed = true;
  t[2].feature_id = 2;
  std::vector<glm::dvec2> zig;
  for (int i = 0; i <= 40; ++i) zig.push_back({-60.0 + 3.0 * i, 120.0 + (i % 2 ? 1.5 : -1.5)});
  t[2].curve = g::polyline_curve(zig, false);
  return t;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto file = g::parse_stroke_file(text, "<fuzz>", {.max_strokes = 16, .max_total_points = 20'000});
  if (!file) {
    if (file.error().rfind("<fuzz>: ", 0) != 0) __builtin_trap();  // errors name the file
    return 0;
  }
  if (file->plane && !g::check_plane(*file->plane)) __builtin_trap();  // a plane it returns is valid
  std::vector<g::BeautifyResult> results;
  g::SketchState sketch(file->plane.value_or(g::ImagingPlane{}), targets());
  for (std::size_t i = 0; i < file->strokes.size(); ++i) {
    const auto& s = file->strokes[i];
    auto r = g::beautify(s);
    if (r) check_list(*r, true);
    auto in_sketch = sketch.beautify(s);
    if (bool(in_sketch) != bool(r)) __builtin_trap();  // the same strokes are refused
    if (in_sketch) {
      check_list(*in_sketch, true);
      const auto before = sketch.accepted().size();
      if (auto ok = sketch.accept(i, in_sketch->candidates.front()); ok) {
        if (sketch.accepted().size() != before + 1) __builtin_trap();
      } else if (sketch.accepted().size() != before) {
        __builtin_trap();  // a refused accept changes nothing
      }
      const auto& c = in_sketch->candidates.front();
      if (c.kind == g::CandidateKind::offset || c.kind == g::CandidateKind::overlap) {
        auto typed = sketch.set_offset(s, c, 3.0);
        if (typed && (!typed->exact || typed->param("offset_mm") != 3.0)) __builtin_trap();
      }
    }
    results.push_back(std::move(r));
  }
  if (auto loop = sketch.close(); loop) {
    if (!loop->curve.closed || !(loop->area_mm2 > 0) || loop->order.size() != sketch.accepted().size())
      __builtin_trap();
  }
  (void)g::candidates_to_json(results);
  return 0;
}
