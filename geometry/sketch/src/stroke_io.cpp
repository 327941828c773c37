// strokes.json reader and candidates.json writer.
#include "tapeline/geometry/sketch/stroke_io.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <iterator>

namespace tapeline::geometry {

using json = nlohmann::ordered_json;

namespace {

tl::unexpected<std::string> bad(const std::string& name, const std::string& why) {
  return tl::unexpected(name + ": " + why);
}

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

json pieces_json(const PlanarCurve& curve) {
  json out = json::array();
  for (const auto& p : curve.pieces) {
    if (!p.arc) {
      out.push_back({{"line", {{p.a.x, p.a.y}, {p.b.x, p.b.y}}}});
      continue;
    }
    out.push_back({{"arc",
                    {{"center", {p.center.x, p.center.y}},
                     {"radius_mm", p.radius},
                     {"start_deg", p.start * kDegPerRad},
                     {"sweep_deg", p.sweep * kDegPerRad}}}});
  }
  return out;
}

}  // namespace

std::string planar_curve_to_json(const PlanarCurve& curve) { return pieces_json(curve).dump(); }

namespace {

// The optional "plane" object: four [x, y, z] arrays, orthonormal and right-handed.
tl::expected<ImagingPlane, std::string> parse_plane(const json& p, const std::string& name) {
  if (!p.is_object()) return bad(name, "\"plane\" must be an object with origin, right, up and forward");
  ImagingPlane plane;
  for (auto [key, v] : {std::pair{"origin", &plane.origin}, std::pair{"right", &plane.right},
                        std::pair{"up", &plane.up}, std::pair{"forward", &plane.forward}}) {
    if (!p.contains(key) || !p[key].is_array() || p[key].size() != 3 || !p[key][0].is_number() ||
        !p[key][1].is_number() || !p[key][2].is_number())
      return bad(name, std::string("plane.") + key + " must be [x, y, z]");
    *v = {p[key][0].get<double>(), p[key][1].get<double>(), p[key][2].get<double>()};
  }
  if (auto ok = check_plane(plane); !ok) return bad(name, ok.error());
  return plane;
}

json candidate_json(const Candidate& c) {
  json j;
  j["kind"] = std::string(to_string(c.kind));
  j["label"] = c.label;
  j["score"] = c.score;
  j["closed"] = c.closed;
  j["quality"] = {{"rms_mm", c.quality.rms_mm}, {"max_mm", c.quality.max_mm}, {"coverage", c.quality.coverage}};
  json params = json::object();
  for (const auto& p : c.params) params[p.name] = p.value;
  j["params"] = params;
  if (c.kind == CandidateKind::composite) {
    json joins = json::array();
    for (auto k : c.joins) joins.push_back(k == Join::tangent ? "tangent" : "corner");
    j["joins"] = joins;
    json segs = json::array();
    for (const auto& s : c.segments) segs.push_back(candidate_json(s));
    j["segments"] = segs;
  }
  if (c.spline) {
    json ctrl = json::array();
    for (const auto& p : c.spline->control) ctrl.push_back({p.x, p.y});
    j["spline"] = {{"degree", c.spline->degree}, {"knots", c.spline->knots}, {"control", ctrl}};
  }
  if (c.target.kind != CurveRef::Kind::none) j["curve"] = c.target.name();
  if (!c.alternatives.empty()) {
    json also = json::array();
    for (const auto& a : c.alternatives) also.push_back(a.name());
    j["same_as"] = also;
  }
  if (!c.joints.empty()) {
    json joints = json::array();
    for (const auto& jt : c.joints)
      joints.push_back({{"curve", jt.curve.name()},
                        {"s_mm", jt.s_mm},
                        {"along_curve", jt.along_curve},
                        {"at", jt.at_start ? "start" : "end"},
                        {"angle_deg", jt.angle_deg}});
    j["joints"] = joints;
  }
  if (c.exact) j["pieces"] = pieces_json(*c.exact);
  json pts = json::array();
  for (const auto& p : c.points) pts.push_back({p.x, p.y});
  j["points"] = pts;
  return j;
}

}  // namespace

tl::expected<std::vector<Stroke>, std::string> parse_strokes_json(const std::string& text, const std::string& name,
                                                                  const StrokeFileLimits& limits) {
  auto file = parse_stroke_file(text, name, limits);
  if (!file) return tl::unexpected(file.error());
  return std::move(file->strokes);
}

tl::expected<StrokeFile, std::string> read_stroke_file(const std::string& path, const StrokeFileLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return bad(path, "cannot open stroke file");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  return parse_stroke_file(text, path, limits);
}

tl::expected<StrokeFile, std::string> parse_stroke_file(const std::string& text, const std::string& name,
                                                        const StrokeFileLimits& limits) {
  json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded()) return bad(name, "not valid JSON");
  if (!doc.is_object()) return bad(name, "expected a JSON object with \"units\" and \"strokes\"");
  if (!doc.contains("units") || !doc["units"].is_string()) return bad(name, "missing \"units\" (must be \"mm\")");
  if (doc["units"].get<std::string>() != "mm")
    return bad(name, "units are \"" + doc["units"].get<std::string>() + "\"; only \"mm\" is supported");
  if (!doc.contains("strokes") || !doc["strokes"].is_array()) return bad(name, "missing \"strokes\" array");
  StrokeFile file;
  if (doc.contains("plane")) {
    auto plane = parse_plane(doc["plane"], name);
    if (!plane) return tl::unexpected(plane.error());
    file.plane = *plane;
  }
  const auto& strokes = doc["strokes"];
  if (strokes.size() > limits.max_strokes)
    return bad(name, std::to_string(strokes.size()) + " strokes; more than the limit of " +
                         std::to_string(limits.max_strokes));
  std::size_t total = 0;
  for (std::size_t si = 0; si < strokes.size(); ++si) {
    const auto& s = strokes[si];
    const std::string where = "stroke " + std::to_string(si);
    if (!s.is_object() || !s.contains("points") || !s["points"].is_array())
      return bad(name, where + ": expected an object with a \"points\" array");
    const auto& pts = s["points"];
    total += pts.size();
    if (total > limits.max_total_points)
      return bad(name, "more than " + std::to_string(limits.max_total_points) + " points in all");
    const json* tilt = s.contains("tilt") ? &s["tilt"] : nullptr;
    if (tilt && (!tilt->is_array() || tilt->size() != pts.size()))
      return bad(name, where + ": \"tilt\" must be an array with one [tx, ty] per point");
    Stroke stroke;
    stroke.samples.reserve(pts.size());
    for (std::size_t pi = 0; pi < pts.size(); ++pi) {
      const auto& p = pts[pi];
      const std::string at = where + " point " + std::to_string(pi);
      if (!p.is_array() || p.size() < 2 || p.size() > 4)
        return bad(name, at + ": expected [x, y], [x, y, t_ms] or [x, y, t_ms, pressure]");
      double v[4] = {0.0, 0.0, 10.0 * double(pi), 1.0};
      for (std::size_t k = 0; k < p.size(); ++k) {
        if (!p[k].is_number()) return bad(name, at + ": element " + std::to_string(k) + " is not a number");
        v[k] = p[k].get<double>();
      }
      StrokeSample sample{.t_ms = v[2], .position = {v[0], v[1]}, .pressure = v[3]};
      if (tilt) {
        const auto& t = (*tilt)[pi];
        if (!t.is_array() || t.size() != 2 || !t[0].is_number() || !t[1].is_number())
          return bad(name, at + ": tilt must be [tx_deg, ty_deg]");
        sample.tilt_x_deg = t[0].get<double>();
        sample.tilt_y_deg = t[1].get<double>();
      }
      stroke.samples.push_back(sample);
    }
    file.strokes.push_back(std::move(stroke));
  }
  return file;
}

tl::expected<std::vector<Stroke>, std::string> read_strokes_json(const std::string& path,
                                                                 const StrokeFileLimits& limits) {
  auto file = read_stroke_file(path, limits);
  if (!file) return tl::unexpected(file.error());
  return std::move(file->strokes);
}

std::string candidates_to_json(const std::vector<BeautifyResult>& results, const std::vector<std::size_t>* chosen) {
  json strokes = json::array();
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    json s;
    if (chosen && r && i < chosen->size()) s["chosen"] = (*chosen)[i];
    json cands = json::array();
    if (r) {
      for (const auto& c : r->candidates) cands.push_back(candidate_json(c));
    } else {
      s["error"] = r.error();
    }
    s["candidates"] = cands;
    strokes.push_back(s);
  }
  return json{{"units", "mm"}, {"strokes", strokes}}.dump() + "\n";
}

std::string strokes_to_json(const std::vector<Stroke>& strokes) {
  json arr = json::array();
  for (const auto& s : strokes) {
    json pts = json::array();
    for (const auto& p : s.samples) pts.push_back({p.position.x, p.position.y, p.t_ms, p.pressure});
    arr.push_back({{"points", pts}});
  }
  return json{{"units", "mm"}, {"strokes", arr}}.dump() + "\n";
}

}  // namespace tapeline::geometry
