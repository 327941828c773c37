// The stroke and candidate files: how tests, recordings and other tools talk to the beautifier.
//
// strokes.json:    { "units": "mm", "strokes": [ { "points": [[x, y, t_ms, pressure], ...] }, ... ] }
//                  (t_ms and pressure optional per point: [x, y] or [x, y, t_ms]; missing t_ms = 10 ms apart,
//                  missing pressure = 1; an optional "tilt": [[tx_deg, ty_deg], ...] per stroke)
// candidates.json: { "units": "mm", "strokes": [ { "error": "..." (only when the stroke was refused),
//                    "candidates": [ { "kind", "label", "score", "closed", "quality": {rms_mm, max_mm, coverage},
//                    "params": {...}, "joins": [...] and "segments": [...] (composite only),
//                    "spline": {degree, knots, control} (free-form only), "points": [[x, y], ...] } ] } ] }
// Candidates are listed best first.
#pragma once

#include "tapeline/geometry/sketch/beautify.hpp"
#include "tapeline/geometry/sketch/stroke.hpp"

#include <tl/expected.hpp>

#include <string>
#include <vector>

namespace tapeline::geometry {

struct StrokeFileLimits {
  std::size_t max_strokes = 100'000;          // refuse files with more strokes
  std::size_t max_total_points = 20'000'000;  // refuse files with more points in all (memory guard)
};

// Parses strokes.json text; `name` (the file) starts every error message.
tl::expected<std::vector<Stroke>, std::string> parse_strokes_json(const std::string& text, const std::string& name,
                                                                  const StrokeFileLimits& limits = {});
tl::expected<std::vector<Stroke>, std::string> read_strokes_json(const std::string& path,
                                                                 const StrokeFileLimits& limits = {});

// One entry per stroke: its candidates, or the reason it was refused.
using BeautifyResult = tl::expected<CandidateList, std::string>;
std::string candidates_to_json(const std::vector<BeautifyResult>& results);
std::string strokes_to_json(const std::vector<Stroke>& strokes);

}  // namespace tapeline::geometry
