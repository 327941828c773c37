// The replay's events file (README "Events file"): one JSON object a line, each with "t_ms" (non-decreasing), and
// the app's named commands (the same that buttons and keys call).
//
// Supports: pen (on the plane in mm, or window pixels), key, text, command, shot; blank lines and lines starting
// with '#'. Does not support: events out of time order (refused: the replay is the order things happened).
#pragma once

#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace tapeline::app {

struct PenInput {
  std::optional<glm::dvec2> uv_mm;   // a point on the imaging plane, mm (mapped through the current view)
  std::optional<glm::dvec2> px;      // or a window position, pixels from the top left
  std::optional<glm::dvec2> tablet;  // or a tablet position, 0..1 over its active area (y down): mapped onto the
                                     //   window through the display mapping and its calibration
  double pressure = 1.0;             // 0..1
  bool tip = false, barrel1 = false, barrel2 = false;
  bool in_range = true;
};
struct KeyInput {
  std::string key;  // "A".."Z", "0".."9", "Enter", "Escape", "Backspace", "Delete", "Tab", "Left", "Right", ...
  bool ctrl = false, shift = false, alt = false;
};
struct TextInput {
  std::string text;  // UTF-8, typed into the focused ImGui widget
};
using CommandValue = std::variant<std::monostate, double, std::string>;
struct CommandInput {
  std::string name;
  CommandValue value;
};
struct ShotInput {
  std::string name;  // writes SHOTS/NAME.png
};

using AppEvent = std::variant<PenInput, KeyInput, TextInput, CommandInput, ShotInput>;
struct TimedEvent {
  double t_ms = 0.0;
  AppEvent event;
  std::size_t line = 0;  // 1-based line in the file, for messages
};

// The app's named commands and what value each takes.
enum class ValueKind { none, number, index, text };
struct CommandSpec {
  std::string_view name;
  ValueKind value;
  std::string_view help;
};
std::span<const CommandSpec> command_specs();
const CommandSpec* find_command(std::string_view name);
// Checks a command's value against its spec ("set_offset needs a number (mm)").
tl::expected<void, std::string> check_command(const CommandInput& c);

struct EventLimits {
  std::size_t max_events = 5'000'000;
};
tl::expected<std::vector<TimedEvent>, std::string> parse_events(const std::string& text, const std::string& name,
                                                                const EventLimits& limits = {});
tl::expected<std::vector<TimedEvent>, std::string> read_events(const std::string& path, const EventLimits& limits = {});
// Named keys a key event may give.
bool known_key(std::string_view key);

}  // namespace tapeline::app
