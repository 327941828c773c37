// tapeline::engine — draws what it is handed: spans of positions/normals/indices, polylines, a camera.
//
// Supports: offscreen rendering (colour + depth, MSAA where the device has it) with readback to RGBA8;
// a clay-like studio material with two-sided lighting for open scans; an optional wireframe overlay;
// screen-space-width polylines (feature curves, strokes, candidates). Device choice prefers a real GPU
// and falls back to lavapipe (llvmpipe). The Khronos validation layer can be enabled; every message it
// sends is counted and kept so tests can fail on it.
// and a Dear ImGui frame over it (init_ui, Frame::ui).
// Frames that change only curves and the ImGui frame reuse the meshes' colour and depth of the previous frame
// (RendererOptions::reuse_scene), so a frame while drawing costs the curves, the UI and one image copy.
// Does not support: textures, transparency sorting of meshes.
#pragma once

#include <vulkan/vulkan_core.h>
#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

struct ImDrawData;

namespace tapeline::engine {

struct Image {
  uint32_t width = 0;         // pixels
  uint32_t height = 0;        // pixels
  std::vector<uint8_t> rgba;  // width*height*4 bytes, row-major, top row first
};

struct Camera {
  glm::mat4 view{1.0f};           // world -> eye
  glm::mat4 proj{1.0f};           // eye -> Vulkan clip space (y down, depth 0..1)
  glm::vec3 to_viewer{0, 0, -1};  // unit world direction from the scene towards the eye (lighting)
  glm::vec3 up{0, 1, 0};          // unit world up of the image (lighting)
};

struct Bounds {
  glm::vec3 min{0.0f};  // mm
  glm::vec3 max{0.0f};  // mm
};

// Orthographic view along `forward` (the paper's imaging plane / driver's view), framing `bounds`
// with a margin; `aspect` = width / height of the image.
Camera imaging_plane_camera(const Bounds& bounds, glm::vec3 right, glm::vec3 up, glm::vec3 forward, float aspect,
                            float margin = 0.04f);
// Perspective orbit view around the centre of `bounds`. Azimuth turns about `up` starting from
// looking along `forward`; elevation raises the eye towards `up`. Degrees.
Camera orbit_camera(const Bounds& bounds, float azimuth_deg, float elevation_deg, glm::vec3 up, glm::vec3 forward,
                    float aspect, float fov_y_deg = 30.0f);

using MeshId = uint32_t;

struct MeshDraw {
  MeshId mesh = 0;
  glm::vec3 albedo{0.72f, 0.70f, 0.66f};  // linear RGB of the clay
  glm::vec3 offset{0.0f};                 // mm, added to every position (sub-panel move-out)
  bool wireframe = false;                 // draw the triangle edges over the shading
};

struct CurveDraw {
  std::vector<glm::vec3> points;            // mm, world space
  glm::vec4 color{0.1f, 0.3f, 0.9f, 1.0f};  // sRGB + alpha
  float width_px = 2.0f;                    // screen-space width in pixels
  bool closed = false;                      // join last point to first
};

struct Frame {
  Camera camera;
  std::vector<MeshDraw> meshes;
  std::vector<CurveDraw> curves;
  glm::vec4 background{0.93f, 0.94f, 0.95f, 1.0f};  // sRGB
  const ImDrawData* ui = nullptr;                   // an ImGui frame drawn over the scene (after init_ui)
};

// A window to present to. The windowing library (GLFW, in app/) supplies the instance extensions it needs
// and creates the surface; the engine never sees the window itself.
struct WindowTarget {
  std::vector<const char*> instance_extensions;
  std::function<VkSurfaceKHR(VkInstance)> make_surface;  // returns VK_NULL_HANDLE on failure
};

struct RendererOptions {
  bool validation = false;             // load VK_LAYER_KHRONOS_validation and count its messages
  std::string device_filter;           // substring of the device name to require ("llvmpipe"); empty = prefer a GPU
  uint32_t msaa_samples = 4;           // requested; clamped to what the device supports (1 = off)
  uint32_t msaa_samples_on_cpu = 0;    // requested instead on a CPU device (lavapipe), where multisampling is the
                                       //   largest cost of a frame; 0 = msaa_samples
  std::optional<WindowTarget> window;  // also present to a window surface (swapchain)
  bool reuse_scene = true;             // draw the meshes again only when the camera, the meshes, their placement or
                                       //   the image size changed; a frame that only changes curves and the ImGui
                                       //   frame (drawing) starts from the kept scene images. false = every frame
};

struct RenderStats {
  uint64_t frames = 0;        // render() and present() calls that drew a frame
  uint64_t scene_passes = 0;  // of those, the frames that drew the meshes (the others reused the kept scene)
};

struct DeviceInfo {
  std::string name;     // e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  bool is_cpu = false;  // VK_PHYSICAL_DEVICE_TYPE_CPU
  uint32_t api_version = 0;
  uint32_t msaa_samples = 1;  // in use
  bool validation_enabled = false;
  bool wireframe_supported = false;  // fillModeNonSolid
};

class Renderer {
 public:
  static tl::expected<std::unique_ptr<Renderer>, std::string> create(const RendererOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // positions, normals: 3 floats a vertex (mm, unit); indices: 3 a triangle, each < vertex count.
  tl::expected<MeshId, std::string> upload_mesh(std::span<const float> positions, std::span<const float> normals,
                                                std::span<const uint32_t> indices);
  void release_mesh(MeshId id);

  tl::expected<Image, std::string> render(const Frame& frame, uint32_t width, uint32_t height);
  // Renders `frame` and presents it to the window (RendererOptions::window); the swapchain follows the
  // given framebuffer size. Returns false when the window cannot show a frame now (minimised).
  tl::expected<bool, std::string> present(const Frame& frame, uint32_t width, uint32_t height);

  // Sets up Dear ImGui's Vulkan backend for the current ImGui context (which must outlive this renderer) and uploads
  // its font atlas; after this, Frame::ui is drawn over the scene.
  tl::expected<void, std::string> init_ui();

  [[nodiscard]] const DeviceInfo& device() const;
  [[nodiscard]] const RenderStats& stats() const;
  // Validation messages received so far (warnings and errors), oldest first.
  [[nodiscard]] std::vector<std::string> validation_messages() const;

  struct Impl;

 private:
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

tl::expected<void, std::string> write_png(const Image& image, const std::string& path);
tl::expected<Image, std::string> read_png(const std::string& path);

}  // namespace tapeline::engine
