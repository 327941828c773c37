// The window front-end: GLFW window (or full screen on a monitor), Vulkan swapchain, the mouse and every USB pen
// tablet as the pen, keys and typed text. GLFW callbacks only queue what happened (nothing throws through C);
// the loop hands it to the App, builds the ImGui frame and presents. An events file can drive it as well (the
// same flows the headless replay runs, in a real window under Xvfb).
#include "front_ends.hpp"

#include "tapeline/engine/renderer.hpp"
#include "tapeline/input/glfw_mouse.hpp"
#include "tapeline/input/wacom_hid.hpp"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <deque>
#include <future>
#include <iostream>
#include <mutex>

namespace tapeline::app {

namespace {

std::atomic<bool> g_quit{false};
void on_signal(int) { g_quit.store(true); }

struct Queued {
  std::deque<AppEvent> events;  // keys and text, in order
  input::GlfwMouseSource* mouse = nullptr;
  bool quit = false;
};

const char* key_name(int key) {
  static char letter[2] = {0, 0};
  if (key >= GLFW_KEY_A && key <= GLFW_KEY_Z) return (letter[0] = char('A' + key - GLFW_KEY_A), letter);
  if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9) return (letter[0] = char('0' + key - GLFW_KEY_0), letter);
  switch (key) {
    case GLFW_KEY_ENTER:
    case GLFW_KEY_KP_ENTER: return "Enter";
    case GLFW_KEY_ESCAPE: return "Escape";
    case GLFW_KEY_BACKSPACE: return "Backspace";
    case GLFW_KEY_DELETE: return "Delete";
    case GLFW_KEY_TAB: return "Tab";
    case GLFW_KEY_LEFT: return "Left";
    case GLFW_KEY_RIGHT: return "Right";
    case GLFW_KEY_UP: return "Up";
    case GLFW_KEY_DOWN: return "Down";
    case GLFW_KEY_HOME: return "Home";
    case GLFW_KEY_END: return "End";
    case GLFW_KEY_SPACE: return "Space";
    case GLFW_KEY_MINUS: return "Minus";
    case GLFW_KEY_PERIOD: return "Period";
    default: return nullptr;
  }
}

void on_key(GLFWwindow* w, int key, int /*scancode*/, int action, int mods) {
  if (action == GLFW_RELEASE) return;
  auto* q = static_cast<Queued*>(glfwGetWindowUserPointer(w));
  if (key == GLFW_KEY_Q && (mods & GLFW_MOD_CONTROL)) q->quit = true;
  if (const char* name = key_name(key))
    q->events.push_back(
        KeyInput{name, (mods & GLFW_MOD_CONTROL) != 0, (mods & GLFW_MOD_SHIFT) != 0, (mods & GLFW_MOD_ALT) != 0});
}
void on_char(GLFWwindow* w, unsigned codepoint) {
  auto* q = static_cast<Queued*>(glfwGetWindowUserPointer(w));
  std::string s;
  if (codepoint < 0x80) {
    s += char(codepoint);
  } else if (codepoint < 0x800) {
    s += char(0xC0 | (codepoint >> 6));
    s += char(0x80 | (codepoint & 0x3F));
  } else {
    s += char(0xE0 | (codepoint >> 12));
    s += char(0x80 | ((codepoint >> 6) & 0x3F));
    s += char(0x80 | (codepoint & 0x3F));
  }
  q->events.push_back(TextInput{s});
}

int fail(const std::string& m) {
  std::cerr << "tapeline: " << m << "\n";
  return 1;
}

// A window, or full screen on the chosen monitor at its own resolution.
tl::expected<GLFWwindow*, std::string> create_window(const WindowArgs& args) {
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  GLFWmonitor* monitor = nullptr;
  uint32_t width = args.width, height = args.height;
  if (args.monitor >= 0) {
    int count = 0;
    GLFWmonitor** monitors = glfwGetMonitors(&count);
    if (args.monitor >= count)
      return tl::unexpected("--monitor " + std::to_string(args.monitor) + ": " + std::to_string(count) +
                            " monitor(s) found");
    monitor = monitors[args.monitor];
    const GLFWvidmode* mode = glfwGetVideoMode(monitor);
    width = uint32_t(mode->width);
    height = uint32_t(mode->height);
  }
  GLFWwindow* window = glfwCreateWindow(int(width), int(height), "Tapeline", monitor, nullptr);
  if (!window) return tl::unexpected(std::string("cannot create a window"));
  return window;
}

// The callbacks only queue (keys, text) or forward to the mouse pen source; nothing throws through GLFW.
void install_callbacks(GLFWwindow* window, Queued& queued) {
  glfwSetWindowUserPointer(window, &queued);
  glfwSetKeyCallback(window, on_key);
  glfwSetCharCallback(window, on_char);
  glfwSetMouseButtonCallback(window, [](GLFWwindow* w, int button, int action, int) {
    static_cast<Queued*>(glfwGetWindowUserPointer(w))->mouse->button(button, action, input::monotonic_us());
  });
  glfwSetCursorPosCallback(window, [](GLFWwindow* w, double x, double y) {
    static_cast<Queued*>(glfwGetWindowUserPointer(w))->mouse->cursor_moved(x, y, input::monotonic_us());
  });
  glfwSetCursorEnterCallback(window, [](GLFWwindow* w, int entered) {
    static_cast<Queued*>(glfwGetWindowUserPointer(w))
        ->mouse->cursor_entered(entered == GLFW_TRUE, input::monotonic_us());
  });
}

// The app's options completed from the window: the UI scale from the monitor's content scale (HiDPI) and the
// display's pixels per mm of glass (life-size mode) from its physical size, unless given.
AppOptions app_options_for(GLFWwindow* window, AppOptions o) {
  float xs = 1.0f, ys = 1.0f;
  glfwGetWindowContentScale(window, &xs, &ys);
  if (o.ui_scale == 1.0f && xs > 0.0f) o.ui_scale = xs;
  GLFWmonitor* monitor = glfwGetWindowMonitor(window);
  if (!monitor) monitor = glfwGetPrimaryMonitor();
  int wmm = 0, hmm = 0;
  if (monitor) glfwGetMonitorPhysicalSize(monitor, &wmm, &hmm);
  const GLFWvidmode* mode = monitor ? glfwGetVideoMode(monitor) : nullptr;
  if (o.px_per_mm <= 0.0 && wmm > 0 && mode) o.px_per_mm = double(mode->width) / double(wmm);
  return o;
}

// Opens the App on a worker thread while the window keeps drawing a progress bar with the step's name; Esc (or
// closing the window) cancels between steps.
tl::expected<std::unique_ptr<App>, std::string> load_in_background(GLFWwindow* window, engine::Renderer& renderer,
                                                                   AppOptions options) {
  struct Shared {
    std::mutex mutex;
    std::string step = "starting";
    double done = 0.0;
    std::atomic<bool> cancel{false};
  } shared;
  options.progress = [&shared](const char* step, double done) {
    std::lock_guard lock(shared.mutex);
    shared.step = step;
    shared.done = done;
    return !shared.cancel.load();
  };
  struct Loaded {
    std::unique_ptr<App> app;
    std::string error;
  };
  auto job = std::async(std::launch::async, [options] {
    auto opened = App::open(options);
    return opened ? Loaded{std::move(*opened), {}} : Loaded{nullptr, opened.error()};
  });
  engine::Frame f;
  f.camera = engine::imaging_plane_camera({{0, 0, -1}, {1, 1, 1}}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1}, 1.0f, 0.0f);
  while (job.wait_for(std::chrono::milliseconds(15)) != std::future_status::ready) {
    glfwPollEvents();
    if (glfwWindowShouldClose(window) || glfwGetKey(window, GLFW_KEY_ESCAPE) == GLFW_PRESS || g_quit.load())
      shared.cancel.store(true);
    std::string step;
    double done = 0.0;
    {
      std::lock_guard lock(shared.mutex);
      step = shared.step;
      done = shared.done;
    }
    glfwSetWindowTitle(window, ("Tapeline: " + step + " (Esc cancels)").c_str());
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window, &fw, &fh);
    if (fw <= 0 || fh <= 0) continue;
    f.camera = engine::imaging_plane_camera({{0, 0, -1}, {1, 1, 1}}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1},
                                            float(fw) / float(fh), 0.0f);
    f.curves = {
        {{{0.1f, 0.5f, 0.0f}, {0.9f, 0.5f, 0.0f}}, {0.8f, 0.82f, 0.86f, 1.0f}, 24.0f, false},
        {{{0.1f, 0.5f, 0.0f}, {0.1f + 0.8f * float(done), 0.5f, 0.0f}}, {0.2f, 0.45f, 0.8f, 1.0f}, 24.0f, false}};
    if (auto ok = renderer.present(f, uint32_t(fw), uint32_t(fh)); !ok) {
      shared.cancel.store(true);
      job.wait();
      return tl::unexpected(ok.error());
    }
  }
  glfwSetWindowTitle(window, "Tapeline");
  Loaded loaded = job.get();
  if (!loaded.app) return tl::unexpected(loaded.error);
  return std::move(loaded.app);
}

// One event of a scripted flow, at the window's time `t` (shots are the headless replay's; skipped here).
void play_scripted(App& a, const TimedEvent& e, double t, const std::string& file) {
  if (auto ok = a.play(e, t); !ok) std::cout << file << ":" << e.line << ": " << ok.error() << "\n";
  a.ui_frame(t);
}

double now_ms() { return double(input::monotonic_us()) * 1e-3; }

}  // namespace

int run_window(const WindowArgs& args) {
  std::vector<TimedEvent> script;
  if (!args.events.empty()) {
    auto e = read_events(args.events);
    if (!e) return fail(e.error());
    script = std::move(*e);
  }
  if (!glfwInit()) {
    const char* why = nullptr;
    glfwGetError(&why);
    return fail(std::string("no display: cannot open a window (") + (why ? why : "glfwInit failed") +
                "); use 'tapeline replay' for the headless app");
  }
  struct GlfwGuard {
    ~GlfwGuard() { glfwTerminate(); }
  } glfw_guard;
  if (!glfwVulkanSupported()) return fail("the Vulkan loader cannot present to this display");
  std::unique_ptr<App> app;  // declared before the renderer: its ImGui context outlives the renderer's backend
  auto created = create_window(args);
  if (!created) return fail(created.error());
  GLFWwindow* window = *created;
  struct WindowGuard {
    GLFWwindow* w;
    ~WindowGuard() { glfwDestroyWindow(w); }
  } window_guard{window};
  Queued queued;
  input::GlfwMouseSource mouse;
  queued.mouse = &mouse;
  install_callbacks(window, queued);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  auto tablets = input::UsbPenSource::open();
  if (!tablets) std::cerr << "tapeline: pen tablets unavailable: " << tablets.error() << "\n";

  uint32_t ext_count = 0;
  const char** exts = glfwGetRequiredInstanceExtensions(&ext_count);
  engine::WindowTarget target;
  target.instance_extensions.assign(exts, exts + ext_count);
  target.make_surface = [window](VkInstance instance) {
    VkSurfaceKHR surface = VK_NULL_HANDLE;
    if (glfwCreateWindowSurface(instance, window, nullptr, &surface) != VK_SUCCESS) return VkSurfaceKHR(VK_NULL_HANDLE);
    return surface;
  };
  auto renderer =
      engine::Renderer::create({.validation = args.validation, .msaa_samples_on_cpu = kAppMsaaOnCpu, .window = target});
  if (!renderer) return fail(renderer.error());
  {
    AppOptions options = app_options_for(window, args.app);
    options.background_cuts = true;  // the window keeps drawing while the panel is cut
    auto loaded = load_in_background(window, **renderer, options);
    if (!loaded) return fail(loaded.error());
    app = std::move(*loaded);
  }
  if (auto ok = app->attach(**renderer); !ok) return fail(ok.error());

  std::vector<input::PenEvent> pen;
  const double start_ms = now_ms();
  double script_start = script.empty() ? 0.0 : script.front().t_ms;
  double busy_since = -1.0;  // the scripted flow waits while a cut is being made, as a user would
  std::size_t next_scripted = 0;
  int presented = 0, presented_while_cutting = 0;
  tl::expected<engine::Frame, std::string> last_frame = tl::unexpected(std::string("no frame"));
  // With a scripted flow and no frame count, the window closes a few frames after the flow's last event.
  constexpr int kFramesAfterScript = 10;
  int after_script = 0;
  while (!glfwWindowShouldClose(window) && !queued.quit && !g_quit.load() &&
         (args.frames <= 0 || presented < args.frames) &&
         !(args.frames <= 0 && !script.empty() && after_script > kFramesAfterScript)) {
    if (!script.empty() && next_scripted == script.size()) ++after_script;
    glfwPollEvents();
    int ww = 0, wh = 0, fw = 0, fh = 0;
    glfwGetWindowSize(window, &ww, &wh);
    glfwGetFramebufferSize(window, &fw, &fh);
    mouse.set_window_size(ww, wh);
    if (fw <= 0 || fh <= 0) {
      glfwWaitEventsTimeout(0.1);  // minimised
      continue;
    }
    App& a = *app;
    a.set_viewport(uint32_t(fw), uint32_t(fh));
    const double t = now_ms() - start_ms;
    // Every pen sample, in order (not one per frame), mapped from the window's normalised range to pixels.
    pen.clear();
    mouse.poll(pen);
    if (tablets) (*tablets)->poll(pen);
    for (const auto& e : pen) {
      const auto& s = e.sample;
      PenInput p;
      // The mouse reports window-relative positions; tablets their own 0..1 range, which the app maps (and calibrates)
      // onto the window.
      if (e.device == 0)
        p.px = glm::dvec2(s.x * fw, s.y * fh);
      else
        p.tablet = glm::dvec2(s.x, s.y);
      p.pressure = s.pressure;
      p.tip = s.tip;
      p.barrel1 = s.barrel1;
      p.barrel2 = s.barrel2;
      p.in_range = s.in_range;
      a.pen(p, std::max(t, double(s.timestamp_us) * 1e-3 - start_ms));
      a.ui_frame(t);
    }
    while (!queued.events.empty()) {
      const AppEvent e = std::move(queued.events.front());
      queued.events.pop_front();
      if (const auto* k = std::get_if<KeyInput>(&e)) {
        // A shortcut's key press also typed its character: it is not text.
        if (a.key(*k, t) && !queued.events.empty() && std::holds_alternative<TextInput>(queued.events.front()))
          queued.events.pop_front();
      }
      if (const auto* x = std::get_if<TextInput>(&e)) a.text(*x, t);
      a.ui_frame(t);
    }
    // The scripted flow, on the window's clock (held while a cut is being made).
    if (a.busy() && busy_since < 0.0) busy_since = t;
    if (!a.busy() && busy_since >= 0.0) {
      script_start -= t - busy_since;
      busy_since = -1.0;
    }
    while (!a.busy() && next_scripted < script.size() && script[next_scripted].t_ms - script_start <= t)
      play_scripted(a, script[next_scripted++], t, args.events);
    a.ui_frame(t);
    last_frame = a.scene(**renderer);
    if (!last_frame) return fail(last_frame.error());
    auto ok = (*renderer)->present(*last_frame, uint32_t(fw), uint32_t(fh));
    if (!ok) return fail(ok.error());
    if (*ok) ++presented;
    if (*ok && a.busy()) ++presented_while_cutting;
  }
  if (!args.screenshot.empty() && last_frame) {
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window, &fw, &fh);
    auto img = (*renderer)->render(*last_frame, uint32_t(std::max(fw, 16)), uint32_t(std::max(fh, 16)));
    if (!img) return fail(img.error());
    if (auto w = engine::write_png(*img, args.screenshot); !w) return fail(w.error());
  }
  if (auto ok = app->close(); !ok) return fail(ok.error());
  const auto& doc = app->document();
  const auto messages = (*renderer)->validation_messages();
  std::cout << "presented " << presented << " frames (" << presented_while_cutting << " while a cut was made) on "
            << (*renderer)->device().name << "; " << doc.strokes.size() << " strokes, " << doc.cuts.size() << " cuts"
            << (args.validation ? ", validation messages: " + std::to_string(messages.size()) : std::string()) << "\n";
  if (args.validation && !messages.empty()) return fail("validation: " + messages.front());
  return 0;
}

}  // namespace tapeline::app
