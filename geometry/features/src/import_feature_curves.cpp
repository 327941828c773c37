// Feature curves from CAD: the curves JSON or an OBJ file's polylines, snapped onto the mesh.
// Supports: OBJ `v` and `l` (negative indices, "12/7" forms, closed polylines repeating their first index),
// the curves schema of feature_curves_json. Does not support: OBJ curves (`curv`), units other than mm.
#include "tapeline/geometry/features/feature_curves.hpp"

#include "feature_common.hpp"
#include "tapeline/geometry/core/format.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace tapeline::geometry {

using detail::fmt;
using feature_steps::polyline_length;

namespace {

using Curves = tl::expected<std::vector<FeatureCurve>, std::string>;

// An OBJ file's polylines (`l` over its `v` vertices); errors name the file and line.
Curves parse_obj_polylines(const std::string& path, const std::string& text) {
  std::vector<FeatureCurve> raw;
  std::vector<glm::dvec3> verts;
  std::istringstream ss(text);
  std::string line;
  int lineno = 0;
  while (std::getline(ss, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      glm::dvec3 p;
      if (!(ls >> p.x >> p.y >> p.z) || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        return tl::unexpected(fmt("%s:%d: a vertex needs three finite numbers", path.c_str(), lineno));
      verts.push_back(p);
    } else if (tag == "l") {
      FeatureCurve c{.id = int(raw.size()), .type = FeatureCurveType::imported};
      std::string tok;
      std::vector<long> idx;
      while (ls >> tok) {
        const long i = std::strtol(tok.c_str(), nullptr, 10);  // "12/7" -> 12
        const long n = long(verts.size());
        const long k = i < 0 ? n + i : i - 1;
        if (i == 0 || k < 0 || k >= n)
          return tl::unexpected(
              fmt("%s:%d: polyline index %s is not a vertex defined above", path.c_str(), lineno, tok.c_str()));
        idx.push_back(k);
      }
      if (idx.size() < 2)
        return tl::unexpected(fmt("%s:%d: a polyline needs at least 2 vertices", path.c_str(), lineno));
      if (idx.size() > 2 && idx.front() == idx.back()) {
        c.closed = true;
        idx.pop_back();
      }
      for (long k : idx) c.points.push_back(verts[std::size_t(k)]);
      raw.push_back(std::move(c));
    }
  }
  return raw;
}

// The curves schema (feature_curves_json); errors name the file and the curve.
Curves parse_json_curves(const std::string& path, const std::string& text) {
  std::vector<FeatureCurve> raw;
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return tl::unexpected(path + ": not valid JSON");
  if (!j.is_object() || !j.contains("curves") || !j["curves"].is_array())
    return tl::unexpected(path + ": expected { \"units\": \"mm\", \"curves\": [...] }");
  if (j.contains("units") && j["units"] != "mm") return tl::unexpected(path + ": units must be \"mm\"");
  for (std::size_t ci = 0; ci < j["curves"].size(); ++ci) {
    const auto& c = j["curves"][ci];
    if (!c.is_object() || !c.contains("points") || !c["points"].is_array())
      return tl::unexpected(fmt("%s: curve %zu has no \"points\" array", path.c_str(), ci));
    const bool has_id = c.contains("id") && c["id"].is_number_integer();
    FeatureCurve fcv{.id = has_id ? c["id"].get<int>() : int(ci),
                     .type = FeatureCurveType::imported,
                     .closed = c.contains("closed") && c["closed"].is_boolean() && c["closed"].get<bool>()};
    const std::string type = c.contains("type") && c["type"].is_string() ? c["type"].get<std::string>() : "imported";
    if (type == "sharp") fcv.type = FeatureCurveType::sharp;
    if (type == "fillet_boundary") fcv.type = FeatureCurveType::fillet_boundary;
    if (type == "outline") fcv.type = FeatureCurveType::outline;
    for (std::size_t pi = 0; pi < c["points"].size(); ++pi) {
      const auto& p = c["points"][pi];
      if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
        return tl::unexpected(fmt("%s: curve %zu point %zu is not [x, y, z]", path.c_str(), ci, pi));
      const glm::dvec3 q(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
        return tl::unexpected(fmt("%s: curve %zu point %zu is not finite", path.c_str(), ci, pi));
      fcv.points.push_back(q);
    }
    if (fcv.points.size() < 2) return tl::unexpected(fmt("%s: curve %zu has fewer than 2 points", path.c_str(), ci));
    raw.push_back(std::move(fcv));
  }
  return raw;
}

Curves read_curves(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return tl::unexpected(path + ": cannot open curves file");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  const bool is_obj = path.size() >= 4 && (path.ends_with(".obj") || path.ends_with(".OBJ"));
  return is_obj ? parse_obj_polylines(path, text) : parse_json_curves(path, text);
}

}  // namespace

tl::expected<FeatureCurveSet, std::string> read_feature_curves(const std::string& path) {
  Curves parsed = read_curves(path);
  if (!parsed) return tl::unexpected(parsed.error());
  FeatureCurveSet set;
  for (auto& c : *parsed) {
    c.length_mm = polyline_length(c.points, c.closed);
    set.curves.push_back(std::move(c));
  }
  return set;
}

tl::expected<ImportReport, std::string> import_feature_curves(const std::string& path, const PanelMesh& mesh,
                                                              const ImportOptions& options) {
  Curves parsed = read_curves(path);
  if (!parsed) return tl::unexpected(parsed.error());
  std::vector<FeatureCurve>& raw = *parsed;
  if (mesh.n_faces() == 0) return tl::unexpected(path + ": the mesh has no faces to snap the curves to");
  ImportReport report;
  const ClosestPointIndex index(mesh);
  for (auto& c : raw) {
    std::size_t far = 0;
    for (auto& p : c.points) {
      const auto hit = index.closest(p);
      report.max_distance_mm = std::max(report.max_distance_mm, hit.distance_mm);
      if (hit.distance_mm > options.snap_tolerance_mm) ++far;
      p = hit.point;
    }
    report.points += c.points.size();
    report.far_points += far;
    if (far)
      report.warnings.push_back(fmt("curve %d: %zu of %zu points were farther than %.3g mm from the mesh", c.id, far,
                                    c.points.size(), options.snap_tolerance_mm));
    c.length_mm = polyline_length(c.points, c.closed);
    report.set.curves.push_back(std::move(c));
  }
  return report;
}

}  // namespace tapeline::geometry
