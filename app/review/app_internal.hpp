// Internal to the review app: the state of the pen, the ImGui layer and the GPU copies, and the app's constants.
#pragma once

#include "app.hpp"

#include "tapeline/geometry/sketch/stroke.hpp"

#include <array>
#include <chrono>
#include <future>
#include <map>
#include <string>
#include <vector>

struct ImGuiContext;

namespace tapeline::app {

// A barrel button press that moves less than this before release is a click (next / previous reading), px.
inline constexpr double kClickSlopPx = 6.0;
// Barrel button 1 held this long without moving is a long press: the previous reading (for pens with one button),
// ms.
inline constexpr double kLongPressMs = 600.0;
// Orbit speed of a barrel-button (or tip, in the orbit view) drag, degrees per pixel.
inline constexpr float kOrbitDegPerPx = 0.3f;
// A moved-out sub-panel travels to its place at this speed (the animation), mm per second.
inline constexpr double kMoveOutSpeedMmPerS = 400.0;
// The ImGui panel's width at 100 % scale, px; and its margin to the window's edge.
inline constexpr float kPanelWidthPx = 380.0f;
inline constexpr float kPanelMarginPx = 12.0f;
// The base font size at 100 % scale (DejaVu Sans where installed, else ImGui's own), px. Stylus-sized targets:
// buttons and list rows are at least kTargetPx tall at 100 %.
inline constexpr float kFontPx = 18.0f;
inline constexpr float kTargetPx = 36.0f;

struct Pointer {
  glm::dvec2 px{-1.0};
  bool tip = false, barrel1 = false, barrel2 = false, in_range = false;
};

struct App::Ink {
  Pointer pointer;
  struct Press {
    glm::dvec2 at{0.0};
    double t_ms = 0.0;
    bool dragged = false;
  };
  std::array<Press, 2> barrel_press{};
  bool ui_captured = false;  // the tip went down on the ImGui panel
  bool drawing = false;
  std::vector<geometry::StrokeSample> samples;  // the stroke being drawn, mm on the plane
};

struct App::Ui {
  ImGuiContext* context = nullptr;
  std::vector<int> keys_to_release;  // key events are taps: released after the frame that saw them pressed
  bool editing_text = false;         // a text field is active (after the last frame): keys are not shortcuts
  bool focus_offset = false;         // put the keyboard focus into the offset field this frame
  enum class Drag { none, started, continuing };
  Drag offset_drag = Drag::none;            // the stylus drags the distance
  double offset_drag_value = 0.0;           // mm
  double offset_field = 0.0;                // what the offset field shows / was typed, mm
  std::size_t offset_field_for = SIZE_MAX;  // the stroke whose reading the field shows (refilled on change)
  uint64_t offset_field_generation = 0;
  std::string message;                                             // last notice (saved ...)
  std::map<std::string, std::pair<glm::dvec2, glm::dvec2>> rects;  // of the last frame's widgets, px
  std::vector<CommandInput> deferred;                              // pressed in this frame, run after it
  double last_frame_ms = -1.0;
  bool font_loaded = false;
};

struct App::Gpu {
  engine::Renderer* renderer = nullptr;
  uint64_t generation = UINT64_MAX;  // of the derived mesh uploaded
  engine::MeshId panel = 0;
  std::vector<engine::MeshId> subpanels;  // per cut
};

// A change being derived on the worker (background_change.cpp).
struct App::PendingChange {
  Document next;
  ChangeKind kind = ChangeKind::push;
  std::size_t history_to = 0;
  std::chrono::steady_clock::time_point started;
  std::future<tl::expected<DerivedState, std::string>> result;
};

// The ImGui key index of a key name of the events file (GLFW's key codes, which ImGui's KeyMap points into); -1
// for names ImGui does not need.
int key_code(const std::string& name);

}  // namespace tapeline::app
