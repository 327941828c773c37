// The loop file: { "units": "mm", "plane": { origin, right, up, forward }, "points": [[u, v], ...] }.
// Supports: any JSON number form, extra keys (ignored), either handedness of the frame (read right-handed). Does not
// support: units other than mm, 3-D points.
#include "tapeline/geometry/scissor/scissor.hpp"

#include <nlohmann/json.hpp>

#include <fstream>
#include <stdexcept>

namespace tapeline::geometry {

tl::expected<Loop, std::string> parse_loop_json(const std::string& text, const std::string& name) try {
  auto j = nlohmann::json::parse(text);
  if (j.contains("units") && j["units"] != "mm") return tl::unexpected(name + ": units must be \"mm\"");
  Loop loop;
  const auto& p = j.at("plane");
  auto vec3 = [&](const char* key) {
    const auto& a = p.at(key);
    if (!a.is_array() || a.size() != 3) throw std::runtime_error(std::string("plane.") + key + " must be [x, y, z]");
    return glm::dvec3(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  };
  loop.plane = {vec3("origin"), vec3("right"), vec3("up"), vec3("forward")};
  if (auto ok = check_plane(loop.plane, {.allow_left_handed = true}); !ok)
    return tl::unexpected(name + ": " + ok.error());
  for (const auto& q : j.at("points")) {
    if (!q.is_array() || q.size() != 2) return tl::unexpected(name + ": every point must be [u, v]");
    loop.points.emplace_back(q[0].get<double>(), q[1].get<double>());
  }
  return right_handed_twin(loop);
} catch (const std::exception& e) {
  return tl::unexpected(name + ": " + e.what());
}

Loop right_handed_twin(const Loop& loop) {
  if (!is_left_handed(loop.plane)) return loop;
  Loop twin = loop;
  twin.plane.up = -loop.plane.up;
  for (auto& p : twin.points) p.y = -p.y;
  return twin;
}

std::string loop_to_json(const Loop& loop) {
  nlohmann::ordered_json j;
  j["units"] = "mm";
  auto vec3 = [](const glm::dvec3& v) { return nlohmann::ordered_json::array({v.x, v.y, v.z}); };
  j["plane"] = {{"origin", vec3(loop.plane.origin)},
                {"right", vec3(loop.plane.right)},
                {"up", vec3(loop.plane.up)},
                {"forward", vec3(loop.plane.forward)}};
  auto points = nlohmann::ordered_json::array();
  for (const auto& p : loop.points) points.push_back({p.x, p.y});
  j["points"] = points;
  return j.dump() + "\n";
}

tl::expected<Loop, std::string> read_loop_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return tl::unexpected(path + ": cannot open loop file");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  return parse_loop_json(text, path);
}

}  // namespace tapeline::geometry
