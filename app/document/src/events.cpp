// The events file: one JSON object a line (README "Events file").
#include "tapeline/app/events.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace tapeline::app {

namespace {

using json = nlohmann::json;

constexpr std::array kCommands{
    CommandSpec{"next_candidate", ValueKind::none, "show the stroke's next reading (barrel button 1)"},
    CommandSpec{"previous_candidate", ValueKind::none, "show the previous reading (barrel button 2)"},
    CommandSpec{"choose", ValueKind::index, "show reading N of the stroke's ranked list (0 = best)"},
    CommandSpec{"set_offset", ValueKind::number,
                "re-make the shown offset at this distance, mm (negative: other side)"},
    CommandSpec{"edit_offset", ValueKind::none, "put the keyboard focus in the offset field (as a tap on it does)"},
    CommandSpec{"accept", ValueKind::none, "accept the shown reading (the next stroke does this too)"},
    CommandSpec{"discard", ValueKind::none, "drop the stroke whose reading is being chosen"},
    CommandSpec{"cut", ValueKind::none, "scissor the panel along the closed loop"},
    CommandSpec{"select_subpanel", ValueKind::index, "the sub-panel the next three act on (a new cut selects itself)"},
    CommandSpec{"move_out", ValueKind::number,
                "move the selected sub-panel out along its normal by this much more, mm"},
    CommandSpec{"put_back", ValueKind::none, "put the selected sub-panel back into the panel (move-out 0)"},
    CommandSpec{"toggle_subpanel", ValueKind::none, "hide or show the selected sub-panel"},
    CommandSpec{"undo", ValueKind::none, "undo the last change of the document"},
    CommandSpec{"redo", ValueKind::none, "redo what was undone"},
    CommandSpec{"save", ValueKind::text, "save the session to this path (atomic)"},
    CommandSpec{"export", ValueKind::text,
                "export panel, sub-panels (PLY), loops (OBJ, JSON) and the view (PNG) to DIR"},
    CommandSpec{"driver_view", ValueKind::none, "back to the driver's view (the imaging plane)"},
    CommandSpec{"orbit", ValueKind::none, "an orbit view around the panel"},
    CommandSpec{"calibrate", ValueKind::none, "tablet-to-screen calibration: tap the four targets shown"},
    CommandSpec{"life_size", ValueKind::none, "driver's view at full scale (a mm on the panel is a mm on the glass)"},
    CommandSpec{"recover_autosave", ValueKind::none, "after an unclean exit: take the offered autosave in (undoable)"},
    CommandSpec{"discard_autosave", ValueKind::none,
                "after an unclean exit: start fresh, keeping the autosave as <autosave>.discarded.json"},
};

constexpr std::array kKeys{"Enter", "Escape", "Backspace", "Delete", "Tab",   "Left",  "Right",
                           "Up",    "Down",   "Home",      "End",    "Space", "Minus", "Period"};

struct Bad {
  std::string what;
};

bool flag(const json& j, const char* key, bool fallback) {
  auto it = j.find(key);
  if (it == j.end()) return fallback;
  if (!it->is_boolean()) throw Bad{std::string("\"") + key + "\" is not true or false"};
  return it->get<bool>();
}
double finite(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end()) throw Bad{std::string("no \"") + key + "\""};
  if (!it->is_number() || !std::isfinite(it->get<double>()))
    throw Bad{std::string("\"") + key + "\" is not a finite number"};
  return it->get<double>();
}
std::string string_field(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_string()) throw Bad{std::string("no \"") + key + "\" string"};
  return it->get<std::string>();
}

PenInput pen_of(const json& j) {
  PenInput p;
  const bool has_uv = j.contains("u_mm") || j.contains("v_mm");
  const bool has_px = j.contains("x_px") || j.contains("y_px");
  const bool has_tablet = j.contains("x_tablet") || j.contains("y_tablet");
  if (int(has_uv) + int(has_px) + int(has_tablet) != 1)
    throw Bad{"a pen event needs one of u_mm and v_mm, x_px and y_px, or x_tablet and y_tablet"};
  if (has_uv)
    p.uv_mm = glm::dvec2(finite(j, "u_mm"), finite(j, "v_mm"));
  else if (has_px)
    p.px = glm::dvec2(finite(j, "x_px"), finite(j, "y_px"));
  else
    p.tablet = glm::dvec2(finite(j, "x_tablet"), finite(j, "y_tablet"));
  if (j.contains("pressure")) {
    p.pressure = finite(j, "pressure");
    if (p.pressure < 0.0 || p.pressure > 1.0) throw Bad{"\"pressure\" is outside 0..1"};
  }
  p.tip = flag(j, "tip", false);
  p.barrel1 = flag(j, "barrel1", false);
  p.barrel2 = flag(j, "barrel2", false);
  p.in_range = flag(j, "in_range", true);
  return p;
}

KeyInput key_of(const json& j) {
  KeyInput k;
  k.key = string_field(j, "key");
  if (!known_key(k.key)) throw Bad{"unknown key \"" + k.key + "\" (A-Z, 0-9, Enter, Escape, Backspace, ...)"};
  if (auto it = j.find("mods"); it != j.end()) {
    if (!it->is_array()) throw Bad{"\"mods\" is not an array"};
    for (const auto& m : *it) {
      const std::string s = m.is_string() ? m.get<std::string>() : std::string();
      if (s == "ctrl")
        k.ctrl = true;
      else if (s == "shift")
        k.shift = true;
      else if (s == "alt")
        k.alt = true;
      else
        throw Bad{"unknown modifier " + m.dump() + " (ctrl, shift, alt)"};
    }
  }
  return k;
}

CommandInput command_of(const json& j) {
  CommandInput c;
  c.name = string_field(j, "name");
  if (auto it = j.find("value"); it != j.end() && !it->is_null()) {
    if (it->is_number()) {
      if (!std::isfinite(it->get<double>())) throw Bad{"\"value\" is not finite"};
      c.value = it->get<double>();
    } else if (it->is_string()) {
      c.value = it->get<std::string>();
    } else {
      throw Bad{"\"value\" is neither a number nor a string"};
    }
  }
  if (auto ok = check_command(c); !ok) throw Bad{ok.error()};
  return c;
}

AppEvent event_of(const json& j) {
  const std::string type = string_field(j, "type");
  if (type == "pen") return pen_of(j);
  if (type == "key") return key_of(j);
  if (type == "text") return TextInput{string_field(j, "text")};
  if (type == "command") return command_of(j);
  if (type == "shot") {
    ShotInput s{string_field(j, "name")};
    if (s.name.empty() || s.name.find_first_of("/\\") != std::string::npos || s.name[0] == '.')
      throw Bad{"shot name \"" + s.name + "\" must be a plain file name"};
    return s;
  }
  throw Bad{"unknown event type \"" + type + "\" (pen, key, text, command, shot)"};
}

}  // namespace

std::span<const CommandSpec> command_specs() { return kCommands; }

const CommandSpec* find_command(std::string_view name) {
  for (const auto& c : kCommands)
    if (c.name == name) return &c;
  return nullptr;
}

tl::expected<void, std::string> check_command(const CommandInput& c) {
  const CommandSpec* spec = find_command(c.name);
  if (!spec) return tl::unexpected("unknown command \"" + c.name + "\" (tapeline replay --list-commands lists them)");
  const std::string n(spec->name);
  switch (spec->value) {
    case ValueKind::none:
      if (!std::holds_alternative<std::monostate>(c.value)) return tl::unexpected(n + " takes no value");
      break;
    case ValueKind::number:
      if (!std::holds_alternative<double>(c.value)) return tl::unexpected(n + " needs a number (mm)");
      break;
    case ValueKind::index: {
      const double* v = std::get_if<double>(&c.value);
      if (!v || *v < 0 || *v != std::floor(*v) || *v > 1e6)
        return tl::unexpected(n + " needs a candidate index (0, 1, 2, ...)");
      break;
    }
    case ValueKind::text: {
      const std::string* s = std::get_if<std::string>(&c.value);
      if (!s || s->empty()) return tl::unexpected(n + " needs a path");
      break;
    }
  }
  return {};
}

bool known_key(std::string_view key) {
  if (key.size() == 1 && ((key[0] >= 'A' && key[0] <= 'Z') || (key[0] >= '0' && key[0] <= '9'))) return true;
  for (const auto* k : kKeys)
    if (key == k) return true;
  return false;
}

tl::expected<std::vector<TimedEvent>, std::string> parse_events(const std::string& text, const std::string& name,
                                                                const EventLimits& limits) {
  std::vector<TimedEvent> out;
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  double last_t = -std::numeric_limits<double>::infinity();
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = name + ":" + std::to_string(number) + ": ";
    if (out.size() >= limits.max_events)
      return tl::unexpected(where + "more than " + std::to_string(limits.max_events) + " events");
    try {
      const json j = json::parse(line);
      if (!j.is_object()) throw Bad{"not a JSON object"};
      TimedEvent e;
      e.t_ms = finite(j, "t_ms");
      if (e.t_ms < last_t)
        throw Bad{"t_ms " + std::to_string(e.t_ms) + " is before the previous event's " + std::to_string(last_t)};
      last_t = e.t_ms;
      e.event = event_of(j);
      e.line = number;
      out.push_back(std::move(e));
    } catch (const Bad& b) {
      return tl::unexpected(where + b.what);
    } catch (const json::exception& ex) {
      return tl::unexpected(where + "not valid JSON (" + std::string(ex.what()) + ")");
    }
  }
  return out;
}

tl::expected<std::vector<TimedEvent>, std::string> read_events(const std::string& path, const EventLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return tl::unexpected(path + ": cannot open (no such file or no permission)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_events(ss.str(), path, limits);
}

}  // namespace tapeline::app
