// The session file, version 1:
//   { "format": "tapeline-session", "version": 1,
//     "mesh": { "path": "...", "sha256": "<64 hex>", "units": "mm", "repair": { "weld_tolerance_mm": 1e-06 } },
//       ("repair" only where the panel is loaded with --repair: a session without it reads as before)
//     "curves": "<path>" | null,
//     "plane": { "origin": [x,y,z], "right": [...], "up": [...], "forward": [...] },
//     "strokes": [ { "samples": [[t_ms, u_mm, v_mm, pressure], ...], "choice": 0, "offset_mm": 15.0 | null,
//                    "accepted": true }, ... ],
//     "cuts": [ { "strokes": [first, end], "move_out_mm": 40.0, "hidden": false }, ... ] }
#include "tapeline/app/session_io.hpp"

#include "tapeline/geometry/core/atomic_file.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace tapeline::app {

namespace {

using json = nlohmann::ordered_json;
namespace g = geometry;

json vec3(const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); }

// Parse errors carry the path inside the file ("strokes[3].samples[10]") and the reason.
struct Bad {
  std::string what;
};

const json& field(const json& j, const char* key, const std::string& where) {
  if (!j.is_object()) throw Bad{where + " is not an object"};
  auto it = j.find(key);
  if (it == j.end()) throw Bad{where + " has no \"" + key + "\""};
  return *it;
}
double number(const json& j, const std::string& where) {
  if (!j.is_number()) throw Bad{where + " is not a number"};
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw Bad{where + " is not finite"};
  return v;
}
std::size_t index(const json& j, const std::string& where) {
  if (!j.is_number_unsigned()) throw Bad{where + " is not a non-negative integer"};
  return j.get<std::size_t>();
}
std::string string_of(const json& j, const std::string& where) {
  if (!j.is_string()) throw Bad{where + " is not a string"};
  return j.get<std::string>();
}
bool boolean(const json& j, const std::string& where) {
  if (!j.is_boolean()) throw Bad{where + " is not true or false"};
  return j.get<bool>();
}
glm::dvec3 vec3_of(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) throw Bad{where + " is not [x, y, z]"};
  return {number(j[0], where + "[0]"), number(j[1], where + "[1]"), number(j[2], where + "[2]")};
}

g::ImagingPlane plane_of(const json& j) {
  g::ImagingPlane p;
  p.origin = vec3_of(field(j, "origin", "plane"), "plane.origin");
  p.right = vec3_of(field(j, "right", "plane"), "plane.right");
  p.up = vec3_of(field(j, "up", "plane"), "plane.up");
  p.forward = vec3_of(field(j, "forward", "plane"), "plane.forward");
  if (auto ok = g::check_plane(p); !ok) throw Bad{"plane: " + ok.error()};
  return p;
}

DocStroke stroke_of(const json& j, const std::string& where, std::size_t& samples_left) {
  DocStroke s;
  const json& samples = field(j, "samples", where);
  if (!samples.is_array()) throw Bad{where + ".samples is not an array"};
  if (samples.size() > samples_left) throw Bad{where + ": more samples than the session limit"};
  samples_left -= samples.size();
  s.stroke.samples.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::string w = where + ".samples[" + std::to_string(i) + "]";
    const json& a = samples[i];
    if (!a.is_array() || a.size() != 4) throw Bad{w + " is not [t_ms, u_mm, v_mm, pressure]"};
    g::StrokeSample q;
    q.t_ms = number(a[0], w);
    q.position = {number(a[1], w), number(a[2], w)};
    q.pressure = number(a[3], w);
    if (q.pressure < 0.0 || q.pressure > 1.0) throw Bad{w + ": pressure outside 0..1"};
    s.stroke.samples.push_back(q);
  }
  if (auto ok = g::check_stroke(s.stroke); !ok) throw Bad{where + ": " + ok.error()};
  s.choice = index(field(j, "choice", where), where + ".choice");
  const json& off = field(j, "offset_mm", where);
  if (!off.is_null()) s.offset_mm = number(off, where + ".offset_mm");
  s.accepted = boolean(field(j, "accepted", where), where + ".accepted");
  return s;
}

DocCut cut_of(const json& j, const std::string& where) {
  DocCut c;
  const json& r = field(j, "strokes", where);
  if (!r.is_array() || r.size() != 2) throw Bad{where + ".strokes is not [first, end]"};
  c.first_stroke = index(r[0], where + ".strokes[0]");
  c.end_stroke = index(r[1], where + ".strokes[1]");
  c.move_out_mm = number(field(j, "move_out_mm", where), where + ".move_out_mm");
  c.hidden = boolean(field(j, "hidden", where), where + ".hidden");
  return c;
}

// Cuts follow each other over accepted strokes; only the latest stroke may still be unaccepted.
void check_structure(const Document& d) {
  for (std::size_t i = 0; i + 1 < d.strokes.size(); ++i)
    if (!d.strokes[i].accepted)
      throw Bad{"strokes[" + std::to_string(i) + "] is not accepted but a later stroke exists"};
  std::size_t next = 0;
  for (std::size_t k = 0; k < d.cuts.size(); ++k) {
    const auto& c = d.cuts[k];
    const std::string w = "cuts[" + std::to_string(k) + "]";
    if (c.first_stroke != next)
      throw Bad{w + " starts at stroke " + std::to_string(c.first_stroke) + ", expected " + std::to_string(next) +
                " (cuts follow each other)"};
    if (c.end_stroke <= c.first_stroke || c.end_stroke > d.strokes.size())
      throw Bad{w + ": stroke range [" + std::to_string(c.first_stroke) + ", " + std::to_string(c.end_stroke) +
                ") is empty or past the " + std::to_string(d.strokes.size()) + " strokes"};
    if (!d.strokes[c.end_stroke - 1].accepted) throw Bad{w + " uses a stroke that is not accepted"};
    next = c.end_stroke;
  }
}

}  // namespace

std::string session_to_json(const Document& d) {
  json strokes = json::array();
  for (const auto& s : d.strokes) {
    json samples = json::array();
    for (const auto& q : s.stroke.samples) samples.push_back({q.t_ms, q.position.x, q.position.y, q.pressure});
    strokes.push_back({{"samples", std::move(samples)},
                       {"choice", s.choice},
                       {"offset_mm", s.offset_mm ? json(*s.offset_mm) : json(nullptr)},
                       {"accepted", s.accepted}});
  }
  json cuts = json::array();
  for (const auto& c : d.cuts)
    cuts.push_back({{"strokes", {c.first_stroke, c.end_stroke}}, {"move_out_mm", c.move_out_mm}, {"hidden", c.hidden}});
  json mesh = {{"path", d.mesh_path}, {"sha256", d.mesh_sha256}, {"units", d.mesh_units}};
  if (d.mesh_repair_weld_mm) mesh["repair"] = {{"weld_tolerance_mm", *d.mesh_repair_weld_mm}};
  json j = {{"format", "tapeline-session"},
            {"version", kSessionVersion},
            {"mesh", std::move(mesh)},
            {"curves", d.curves_path.empty() ? json(nullptr) : json(d.curves_path)},
            {"plane",
             {{"origin", vec3(d.plane.origin)},
              {"right", vec3(d.plane.right)},
              {"up", vec3(d.plane.up)},
              {"forward", vec3(d.plane.forward)}}},
            {"strokes", std::move(strokes)},
            {"cuts", std::move(cuts)}};
  return j.dump(1) + "\n";
}

tl::expected<Document, std::string> parse_session(const std::string& text, const std::string& name,
                                                  const SessionLimits& limits) try {
  const json j = json::parse(text);
  if (!j.is_object() || j.value("format", std::string()) != "tapeline-session")
    return tl::unexpected(name + ": not a Tapeline session (no \"format\": \"tapeline-session\")");
  const json& v = field(j, "version", "the session");
  if (!v.is_number_integer() || v.get<long long>() != kSessionVersion)
    return tl::unexpected(name + ": session version " + v.dump() + " is not supported (this build reads version " +
                          std::to_string(kSessionVersion) + ")");
  Document d;
  const json& mesh = field(j, "mesh", "the session");
  d.mesh_path = string_of(field(mesh, "path", "mesh"), "mesh.path");
  d.mesh_sha256 = string_of(field(mesh, "sha256", "mesh"), "mesh.sha256");
  if (d.mesh_sha256.size() != 64 || d.mesh_sha256.find_first_not_of("0123456789abcdef") != std::string::npos)
    throw Bad{"mesh.sha256 is not 64 lower-case hex digits"};
  d.mesh_units = string_of(field(mesh, "units", "mesh"), "mesh.units");
  if (d.mesh_units != "mm" && d.mesh_units != "cm" && d.mesh_units != "m" && d.mesh_units != "in")
    throw Bad{"mesh.units \"" + d.mesh_units + "\" is not mm, cm, m or in"};
  if (auto it = mesh.find("repair"); it != mesh.end()) {
    const double weld = number(field(*it, "weld_tolerance_mm", "mesh.repair"), "mesh.repair.weld_tolerance_mm");
    if (!(weld > 0)) throw Bad{"mesh.repair.weld_tolerance_mm is not positive"};
    d.mesh_repair_weld_mm = weld;
  }
  const json& curves = field(j, "curves", "the session");
  if (!curves.is_null()) d.curves_path = string_of(curves, "curves");
  d.plane = plane_of(field(j, "plane", "the session"));
  const json& strokes = field(j, "strokes", "the session");
  if (!strokes.is_array()) throw Bad{"strokes is not an array"};
  if (strokes.size() > limits.max_strokes)
    throw Bad{"strokes: " + std::to_string(strokes.size()) + " strokes, more than the limit " +
              std::to_string(limits.max_strokes)};
  std::size_t samples_left = limits.max_total_samples;
  for (std::size_t i = 0; i < strokes.size(); ++i)
    d.strokes.push_back(stroke_of(strokes[i], "strokes[" + std::to_string(i) + "]", samples_left));
  const json& cuts = field(j, "cuts", "the session");
  if (!cuts.is_array()) throw Bad{"cuts is not an array"};
  for (std::size_t k = 0; k < cuts.size(); ++k) d.cuts.push_back(cut_of(cuts[k], "cuts[" + std::to_string(k) + "]"));
  check_structure(d);
  return d;
} catch (const Bad& b) {
  return tl::unexpected(name + ": " + b.what);
} catch (const nlohmann::json::exception& e) {
  return tl::unexpected(name + ": not valid JSON (" + std::string(e.what()) + ")");
}

tl::expected<Document, std::string> read_session(const std::string& path, const SessionLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return tl::unexpected(path + ": cannot open (no such file or no permission)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_session(ss.str(), path, limits);
}

tl::expected<void, std::string> write_session(const Document& doc, const std::string& path) {
  return g::write_text_atomic(path, session_to_json(doc));
}

}  // namespace tapeline::app
