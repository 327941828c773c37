// tapeline view — GLFW window + Vulkan swapchain. Controls: left-drag orbits, wheel zooms, D toggles the
// driver's view, W the wireframe, C the curves, Esc/Q quits. GLFW callbacks only record input (no throwing
// through C).
#include "viewer.hpp"

#include "scene.hpp"

#include "tapeline/engine/renderer.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/input/glfw_mouse.hpp"
#include "tapeline/input/wacom_hid.hpp"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>

namespace tapeline::app {
namespace {

struct Input {
  bool dragging = false;
  double last_x = 0, last_y = 0;
  float azimuth = -30.0f, elevation = 20.0f, zoom = 1.0f;
  bool driver = false, wireframe = false, curves = true, quit = false;
  input::GlfwMouseSource* mouse = nullptr;  // the pen fallback: sees every mouse event too
};

std::atomic<bool> g_signal_quit{false};
void on_signal(int) { g_signal_quit.store(true); }  // closes normally: tablets are given back

void on_mouse_button(GLFWwindow* w, int button, int action, int /*mods*/) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  if (in->mouse) in->mouse->button(button, action, input::monotonic_us());
  if (button == GLFW_MOUSE_BUTTON_LEFT) {
    in->dragging = action == GLFW_PRESS;
    glfwGetCursorPos(w, &in->last_x, &in->last_y);
  }
}
void on_cursor(GLFWwindow* w, double x, double y) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  if (in->mouse) in->mouse->cursor_moved(x, y, input::monotonic_us());
  if (!in->dragging) return;
  in->azimuth += float(x - in->last_x) * 0.3f;
  in->elevation = std::clamp(in->elevation + float(y - in->last_y) * 0.3f, -85.0f, 85.0f);
  in->last_x = x;
  in->last_y = y;
  in->driver = false;
}
void on_scroll(GLFWwindow* w, double /*dx*/, double dy) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  in->zoom = std::clamp(in->zoom * (dy > 0 ? 1.1f : 1.0f / 1.1f), 0.2f, 50.0f);
}
void on_key(GLFWwindow* w, int key, int /*scancode*/, int action, int /*mods*/) {
  if (action != GLFW_PRESS) return;
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  if (key == GLFW_KEY_ESCAPE || key == GLFW_KEY_Q) in->quit = true;
  if (key == GLFW_KEY_D) in->driver = !in->driver;
  if (key == GLFW_KEY_W) in->wireframe = !in->wireframe;
  if (key == GLFW_KEY_C) in->curves = !in->curves;
}

int fail(const std::string& m) {
  std::cerr << "tapeline: " << m << "\n";
  return 1;
}

}  // namespace

int run_viewer(const ViewerArgs& args) {
  geometry::PanelMesh mesh;
  if (auto ok = load_command_mesh(args.mesh, args.file, mesh); !ok) return fail(ok.error());
  std::vector<engine::CurveDraw> curves;
  if (!args.curves.empty()) {
    auto c = load_curves(args.curves);
    if (!c) return fail(c.error());
    curves = std::move(*c);
  }
  if (!glfwInit()) {
    const char* why = nullptr;
    glfwGetError(&why);
    return fail(std::string("no display: cannot open a window (") + (why ? why : "glfwInit failed") +
                "); use 'tapeline render' for a headless PNG");
  }
  struct GlfwGuard {
    ~GlfwGuard() { glfwTerminate(); }
  } glfw_guard;
  if (!glfwVulkanSupported()) return fail("the Vulkan loader cannot present to this display");
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  GLFWwindow* window = glfwCreateWindow(1600, 900, "Tapeline", nullptr, nullptr);
  if (!window) return fail("cannot create a window");
  struct WindowGuard {
    GLFWwindow* w;
    ~WindowGuard() { glfwDestroyWindow(w); }
  } window_guard{window};
  Input input;
  input.wireframe = args.wireframe;
  glfwSetWindowUserPointer(window, &input);
  glfwSetMouseButtonCallback(window, on_mouse_button);
  glfwSetCursorPosCallback(window, on_cursor);
  glfwSetScrollCallback(window, on_scroll);
  glfwSetKeyCallback(window, on_key);
  glfwSetCursorEnterCallback(window, [](GLFWwindow* w, int entered) {
    auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
    if (in->mouse) in->mouse->cursor_entered(entered == GLFW_TRUE, input::monotonic_us());
  });
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  // Pen input: every USB tablet found (and any plugged in later); the mouse always works too.
  input::GlfwMouseSource mouse;
  input.mouse = &mouse;
  auto tablets = input::UsbPenSource::open();
  if (!tablets) std::cerr << "tapeline: pen tablets unavailable: " << tablets.error() << "\n";
  const std::size_t tablet_count = tablets ? (*tablets)->device_count() : 0;
  if (tablets)
    for (const auto& p : (*tablets)->problems()) std::cerr << "tapeline: pen tablet " << p << "\n";
  if (tablet_count == 0) {
    std::cout << "input: no pen tablet found; using the mouse (left button = pen tip, right button = stylus button)\n";
  } else {
    std::cout << "input: " << tablet_count << " pen tablet(s) and the mouse\n";
  }
  std::vector<input::PenEvent> pen_events;
  std::size_t pen_event_count = 0;

  uint32_t ext_count = 0;
  const char** exts = glfwGetRequiredInstanceExtensions(&ext_count);
  engine::WindowTarget target;
  target.instance_extensions.assign(exts, exts + ext_count);
  target.make_surface = [window](VkInstance instance) {
    VkSurfaceKHR surface = VK_NULL_HANDLE;
    if (glfwCreateWindowSurface(instance, window, nullptr, &surface) != VK_SUCCESS) return VkSurfaceKHR(VK_NULL_HANDLE);
    return surface;
  };
  auto renderer = engine::Renderer::create({.validation = args.validation, .window = target});
  if (!renderer) return fail(renderer.error());
  auto buffers = geometry::render_buffers(mesh);
  auto id = (*renderer)->upload_mesh(buffers.positions, buffers.normals, buffers.indices);
  if (!id) return fail(id.error());
  const engine::Bounds bounds = to_bounds(geometry::bounding_box(mesh));

  int presented = 0;
  engine::Frame frame;
  auto t0 = std::chrono::steady_clock::now();
  while (!glfwWindowShouldClose(window) && !input.quit && (args.frames <= 0 || presented < args.frames)) {
    glfwPollEvents();
    if (g_signal_quit.load()) break;
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window, &fw, &fh);
    {
      int ww = 0, wh = 0;
      glfwGetWindowSize(window, &ww, &wh);
      mouse.set_window_size(ww, wh);
    }
    // Drain the pen sources once a frame (never blocks). Strokes are not drawn yet (later issues).
    pen_events.clear();
    mouse.poll(pen_events);
    if (tablets) (*tablets)->poll(pen_events);
    pen_event_count += pen_events.size();
    if (fw <= 0 || fh <= 0) {
      glfwWaitEvents();
      continue;
    }
    const float aspect = float(fw) / float(fh);
    engine::Bounds b = bounds;
    const glm::vec3 c = 0.5f * (b.min + b.max), half = 0.5f * (b.max - b.min) / input.zoom;
    b = {c - half, c + half};
    frame.camera = input.driver
                       ? make_camera({ViewSpec::Kind::driver}, b, mesh.axes, aspect)
                       : make_camera({ViewSpec::Kind::orbit, input.azimuth, input.elevation}, b, mesh.axes, aspect);
    frame.meshes = {{.mesh = *id, .wireframe = input.wireframe}};
    frame.curves = input.curves ? curves : std::vector<engine::CurveDraw>{};
    auto ok = (*renderer)->present(frame, uint32_t(fw), uint32_t(fh));
    if (!ok) return fail(ok.error());
    if (*ok) ++presented;
    if (presented % 30 == 0) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      char title[160];
      std::snprintf(title, sizeof title, "Tapeline — %s — %zu faces — %.1f fps — drag: orbit, wheel: zoom, D/W/C",
                    args.mesh.c_str(), mesh.n_faces(), 30.0 / std::max(s, 1e-6));
      glfwSetWindowTitle(window, title);
      t0 = std::chrono::steady_clock::now();
    }
  }
  if (!args.screenshot.empty()) {
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window, &fw, &fh);
    auto img = (*renderer)->render(frame, uint32_t(std::max(fw, 16)), uint32_t(std::max(fh, 16)));
    if (!img) return fail(img.error());
    if (auto ok = engine::write_png(*img, args.screenshot); !ok) return fail(ok.error());
  }
  const auto msgs = (*renderer)->validation_messages();
  std::cout << "presented " << presented << " frames on " << (*renderer)->device().name
            << (args.validation ? ", validation messages: " + std::to_string(msgs.size()) : std::string())
            << "; pen events: " << pen_event_count << "\n";
  if (args.validation && !msgs.empty()) return fail("validation: " + msgs.front());
  return 0;
}

}  // namespace tapeline::app
