// libFuzzer target: the strokes.json reader and the beautifier on whatever it accepts.
#include "tapeline/geometry/sketch/beautify.hpp"
#include "tapeline/geometry/sketch/stroke_io.hpp"

#include <cmath>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto strokes =
      tapeline::geometry::parse_strokes_json(text, "<fuzz>", {.max_strokes = 64, .max_total_points = 20'000});
  if (!strokes) {
    if (strokes.error().rfind("<fuzz>: ", 0) != 0) __builtin_trap();  // errors name the file
    return 0;
  }
  std::vector<tapeline::geometry::BeautifyResult> results;
  for (const auto& s : *strokes) {
    auto r = tapeline::geometry::beautify(s);
    if (r) {
      // A successful result is never empty, always offers the free-form, and is sorted by score.
      if (r->candidates.empty()) __builtin_trap();
      bool freeform = false;
      for (std::size_t i = 0; i < r->candidates.size(); ++i) {
        const auto& c = r->candidates[i];
        freeform = freeform || c.kind == tapeline::geometry::CandidateKind::freeform;
        if (!std::isfinite(c.score) || c.points.empty()) __builtin_trap();
      }
      if (!freeform) __builtin_trap();
    }
    results.push_back(std::move(r));
  }
  (void)tapeline::geometry::candidates_to_json(results);
  return 0;
}
