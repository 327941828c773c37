// The stroke and candidate files: how tests, recordings and other tools talk to the beautifier.
//
// strokes.json:    { "units": "mm", "plane": { "origin": [x, y, z], "right": [...], "up": [...], "forward": [...] },
//                    "strokes": [ { "points": [[x, y, t_ms, pressure], ...] }, ... ] }
//                  ("plane" optional: the imaging plane the strokes were drawn on, as in loop.json; without it the
//                  default plane: origin 0, right +x, up +y, forward -z, the generated panels' driver's view)
//                  (t_ms and pressure optional per point: [x, y] or [x, y, t_ms]; missing t_ms = 10 ms apart,
//                  missing pressure = 1; an optional "tilt": [[tx_deg, ty_deg], ...] per stroke)
// candidates.json: { "units": "mm", "strokes": [ { "error": "..." (only when the stroke was refused),
//                    "candidates": [ { "kind", "label", "score", "closed", "quality": {rms_mm, max_mm, coverage},
//                    "params": {...}, "joins": [...] and "segments": [...] (composite only),
//                    "curve": "feature 7" | "stroke 2" (offset, overlap), "same_as": ["feature 4", ...] (other curves
//                    whose offset is the same curve; for an alternative reference, the better reading's curve),
//                    "joints": [{curve, s_mm, along_curve,
//                    at: "start" | "end", angle_deg}] (connection), "pieces": [{"line": [[x, y], [x, y]]} |
//                    {"arc": {center, radius_mm, start_deg, sweep_deg}}] (offset, overlap, connection: exact),
//                    "spline": {degree, knots, control} (free-form only), "points": [[x, y], ...] } ] } ] }
// Candidates are listed best first.
#pragma once

#include "tapeline/geometry/core/imaging_plane.hpp"
#include "tapeline/geometry/sketch/beautify.hpp"
#include "tapeline/geometry/sketch/stroke.hpp"

#include <tl/expected.hpp>

#include <optional>
#include <string>
#include <vector>

namespace tapeline::geometry {

struct StrokeFileLimits {
  std::size_t max_strokes = 100'000;          // refuse files with more strokes
  std::size_t max_total_points = 20'000'000;  // refuse files with more points in all (memory guard)
};

struct StrokeFile {
  std::vector<Stroke> strokes;
  std::optional<ImagingPlane> plane;  // when the file names one (checked orthonormal and right-handed)
};

// Parses strokes.json text; `name` (the file) starts every error message.
tl::expected<StrokeFile, std::string> parse_stroke_file(const std::string& text, const std::string& name,
                                                        const StrokeFileLimits& limits = {});
tl::expected<StrokeFile, std::string> read_stroke_file(const std::string& path, const StrokeFileLimits& limits = {});
// The strokes alone (the plane, if any, is checked and dropped).
tl::expected<std::vector<Stroke>, std::string> parse_strokes_json(const std::string& text, const std::string& name,
                                                                  const StrokeFileLimits& limits = {});
tl::expected<std::vector<Stroke>, std::string> read_strokes_json(const std::string& path,
                                                                 const StrokeFileLimits& limits = {});

// One entry per stroke: its candidates, or the reason it was refused.
using BeautifyResult = tl::expected<CandidateList, std::string>;
// `chosen` (optional, one per stroke): the index of the candidate the sketch accepted, written as "chosen".
// A curve's exact pieces as JSON text: [{"line": [[x0, y0], [x1, y1]]} | {"arc": {"center": [x, y], "radius_mm",
// "start_deg", "sweep_deg"}}, ...] (mm, degrees; the same as the candidates file's "pieces").
std::string planar_curve_to_json(const PlanarCurve& curve);

std::string candidates_to_json(const std::vector<BeautifyResult>& results,
                               const std::vector<std::size_t>* chosen = nullptr);
std::string strokes_to_json(const std::vector<Stroke>& strokes);

}  // namespace tapeline::geometry
