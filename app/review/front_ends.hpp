// The review app's two front-ends: the same App, driven by a window (GLFW, swapchain, tablets and the mouse) or
// headless by an events file (offscreen through the renderer, lavapipe without a GPU).
#pragma once

#include "app.hpp"

#include "tapeline/app/events.hpp"
#include "tapeline/engine/renderer.hpp"

#include <memory>
#include <string>
#include <vector>

namespace tapeline::app {

// The app renders without multisampling on a CPU Vulkan device (lavapipe): at 1080p it costs ~60 % of the frame
// there (97 ms against 38 ms for the bundled panel, bench/app_benchmarks.cpp); GPUs keep 4x.
inline constexpr uint32_t kAppMsaaOnCpu = 1;

struct ReplayArgs {
  AppOptions app;
  std::string events;                   // the events file (README "Events file")
  uint32_t width = 1280, height = 800;  // px
  std::string shots;                    // folder for the shot events' PNGs (made if missing)
  std::string session_out;              // the session at the end, when set
  bool validation = false;              // the Vulkan validation layer; any message fails the replay
  std::string device_filter;            // substring of the Vulkan device's name ("llvmpipe")
  bool realtime = false;                // play the events at their recorded pace (crash tests), not as fast as possible
  std::string pen_recording;  // a hid-recorder file: its pen reports, decoded as a live tablet's, are pen events
                              //   too (the tablet's area mapped onto the window, from t_ms 0), merged by time
};
// The headless replay as an object, for the command and for tests that look at the document between events.
class Replay {
 public:
  // Reads and checks the events file, opens the App and an offscreen renderer. Nothing changes on error.
  static tl::expected<std::unique_ptr<Replay>, std::string> open(const ReplayArgs& args);
  ~Replay();
  // Plays the next event; false when none is left. Commands the app refuses are counted and reported on stdout
  // (a flow may try what a user would); shots that cannot be written are errors.
  tl::expected<bool, std::string> step();
  // Plays events up to and including the shot named `name` (an error when there is none).
  tl::expected<void, std::string> play_until_shot(const std::string& name);
  tl::expected<void, std::string> play_all();
  // The current view rendered offscreen, after an ImGui frame at the last event's time.
  tl::expected<engine::Image, std::string> render();

  [[nodiscard]] App& app() { return *m_app; }
  [[nodiscard]] engine::Renderer& renderer() { return *m_renderer; }
  [[nodiscard]] std::size_t shots() const { return m_shots; }
  [[nodiscard]] std::size_t refused() const { return m_refused; }
  [[nodiscard]] std::size_t events_played() const { return m_next; }

 private:
  Replay() = default;
  ReplayArgs m_args;
  std::vector<TimedEvent> m_events;
  std::size_t m_next = 0;
  std::unique_ptr<App> m_app;  // declared before the renderer: outlives it (the ImGui context)
  std::unique_ptr<engine::Renderer> m_renderer;
  std::size_t m_shots = 0, m_refused = 0;
  double m_t = 0.0;
  double m_wall_start_ms = -1.0;
};

// Returns the process exit status; prints one line per problem.
int run_replay(const ReplayArgs& args);

struct WindowArgs {
  AppOptions app;
  int monitor = -1;                     // full screen on this monitor (0 = primary); -1: a window
  uint32_t width = 1600, height = 900;  // of the window, px
  std::string events;                   // optional: feed this events file into the window as it runs (tests under Xvfb)
  int frames = 0;                       // > 0: stop after this many presented frames
  std::string screenshot;               // the last frame as PNG, when set
  bool validation = false;
};
int run_window(const WindowArgs& args);

}  // namespace tapeline::app
