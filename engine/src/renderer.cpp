#include "tapeline/engine/renderer.hpp"

#include "imgui_layer.hpp"
#include "vk_context.hpp"

#include <cstdint>  // the generated SPIR-V headers use uint32_t without including it
#include "tapeline/shaders/curve_frag.h"
#include "tapeline/shaders/curve_vert.h"
#include "tapeline/shaders/mesh_frag.h"
#include "tapeline/shaders/mesh_vert.h"

#include <algorithm>
#include <cstring>
#include <map>

namespace tapeline::engine {

namespace {
constexpr vk::Format kColorFormat = vk::Format::eR8G8B8A8Unorm;
constexpr vk::Format kDepthFormat = vk::Format::eD32Sfloat;
// Pulls curves towards the eye in NDC depth so a curve lying on the surface wins the depth test.
constexpr float kCurveDepthPull = 2e-4f;
// Pushes filled triangles back when the wireframe overlay is drawn, so the lines win.
constexpr float kWireDepthBiasConstant = 1.0f;
constexpr float kWireDepthBiasSlope = 1.0f;

struct MeshPush {
  glm::mat4 mvp;
  glm::vec4 albedo;
  glm::vec4 offset;
  glm::vec4 key_dir;
  glm::vec4 to_viewer;
};
static_assert(sizeof(MeshPush) == 128);

struct CurvePush {
  glm::mat4 mvp;
  glm::vec4 viewport;
};

struct CurveVertex {
  glm::vec3 a;
  glm::vec3 b;
  glm::vec4 corner;
  glm::vec4 color;
};

struct GpuMesh {
  detail::Buffer positions;
  detail::Buffer normals;
  detail::Buffer indices;
  uint32_t index_count = 0;
};

// What the scene pass drew: a frame with the same key reuses the scene images.
struct SceneKey {
  glm::mat4 view{1.0f}, proj{1.0f};
  glm::vec3 to_viewer{0.0f}, up{0.0f};
  glm::vec4 background{0.0f};
  std::vector<MeshDraw> meshes;
  uint64_t mesh_generation = 0;
};
bool same_draw(const MeshDraw& a, const MeshDraw& b) {
  return a.mesh == b.mesh && a.albedo == b.albedo && a.offset == b.offset && a.wireframe == b.wireframe;
}
bool same_scene(const SceneKey& a, const SceneKey& b) {
  return a.view == b.view && a.proj == b.proj && a.to_viewer == b.to_viewer && a.up == b.up &&
         a.background == b.background && a.mesh_generation == b.mesh_generation &&
         std::equal(a.meshes.begin(), a.meshes.end(), b.meshes.begin(), b.meshes.end(), same_draw);
}

struct Target {
  uint32_t width = 0, height = 0;
  // The scene images (kept between frames) and the frame's own colour (and its resolve when multisampled).
  vk::raii::Image scene_color{nullptr}, scene_depth{nullptr}, color{nullptr}, resolve{nullptr};
  vk::raii::DeviceMemory scene_color_mem{nullptr}, scene_depth_mem{nullptr}, color_mem{nullptr}, resolve_mem{nullptr};
  vk::raii::ImageView scene_color_view{nullptr}, scene_depth_view{nullptr}, color_view{nullptr}, resolve_view{nullptr};
  vk::raii::Framebuffer scene_framebuffer{nullptr}, framebuffer{nullptr};
  detail::Buffer readback;
  std::optional<SceneKey> scene;  // what the scene images hold; empty = nothing yet
};
}  // namespace

struct Renderer::Impl {
  std::unique_ptr<detail::Context> ctx;
  DeviceInfo info;
  vk::SampleCountFlagBits samples = vk::SampleCountFlagBits::e1;
  vk::raii::RenderPass scene_pass{nullptr}, render_pass{nullptr};  // render_pass: the overlay (curves, ImGui)
  bool reuse_scene = true;
  uint64_t mesh_generation = 0;  // bumped by every upload and release
  RenderStats stats;
  vk::raii::PipelineLayout mesh_layout{nullptr}, curve_layout{nullptr};
  vk::raii::Pipeline mesh_fill{nullptr}, mesh_fill_biased{nullptr}, mesh_wire{nullptr}, curve{nullptr};
  std::map<MeshId, GpuMesh> meshes;
  MeshId next_id = 1;
  Target target;
  vk::raii::CommandBuffer cmd{nullptr};
  vk::raii::Fence fence{nullptr};
  // Window presentation.
  vk::raii::SwapchainKHR swapchain{nullptr};
  std::vector<vk::Image> swap_images;
  vk::Extent2D swap_extent{0, 0};
  vk::raii::Semaphore acquired{nullptr}, finished{nullptr};
  detail::Buffer curve_buffer;
  std::unique_ptr<detail::ImGuiLayer> ui;  // destroyed before the device (declared after ctx)

  tl::expected<void, std::string> ensure_swapchain(uint32_t w, uint32_t h);
  tl::expected<uint32_t, std::string> record_scene(const Frame& frame, uint32_t width, uint32_t height);
  void record_scene_pass(const Frame& frame, uint32_t width, uint32_t height, glm::vec3 key);

  void create_render_pass();
  void create_pipelines();
  tl::expected<void, std::string> ensure_target(uint32_t w, uint32_t h);
  vk::raii::DeviceMemory bind_image_memory(vk::raii::Image& image);
};

namespace {

// A layout transition of `image` (no queue family transfer).
vk::ImageMemoryBarrier layout_barrier(vk::AccessFlags src, vk::AccessFlags dst, vk::ImageLayout from,
                                      vk::ImageLayout to, vk::Image image, const vk::ImageSubresourceRange& range) {
  return {src, dst, from, to, VK_QUEUE_FAMILY_IGNORED, VK_QUEUE_FAMILY_IGNORED, image, range};
}
vk::raii::ShaderModule make_module(const vk::raii::Device& device, const uint32_t* code, size_t bytes) {
  return vk::raii::ShaderModule(device, vk::ShaderModuleCreateInfo{{}, bytes, code});
}
}  // namespace

// Two passes a frame. The scene pass clears and draws the meshes into the scene images (colour, depth), which are
// kept: a frame whose camera and meshes are those of the previous one skips it. The overlay pass starts from a copy
// of the scene colour, tests curves against the kept scene depth (it never writes depth) and draws curves and the
// ImGui frame; its colour (resolved when multisampled) ends in TRANSFER_SRC for the readback or the blit.
void Renderer::Impl::create_render_pass() {
  const bool msaa = samples != vk::SampleCountFlagBits::e1;
  const auto store = vk::AttachmentStoreOp::eStore;
  const auto dont = vk::AttachmentStoreOp::eDontCare;
  const auto clear = vk::AttachmentLoadOp::eClear;
  const auto load = vk::AttachmentLoadOp::eLoad;
  const auto any = vk::AttachmentLoadOp::eDontCare;
  const auto depth_layout = vk::ImageLayout::eDepthStencilAttachmentOptimal;
  vk::AttachmentReference color_ref{0, vk::ImageLayout::eColorAttachmentOptimal};
  vk::AttachmentReference depth_ref{1, depth_layout};
  vk::AttachmentReference resolve_ref{2, vk::ImageLayout::eColorAttachmentOptimal};
  const auto fragment_tests =
      vk::PipelineStageFlagBits::eEarlyFragmentTests | vk::PipelineStageFlagBits::eLateFragmentTests;
  const auto color_out = vk::PipelineStageFlagBits::eColorAttachmentOutput;
  const auto transfer = vk::PipelineStageFlagBits::eTransfer;
  using A = vk::AccessFlagBits;

  // VkAttachmentDescription fields in their declared order, one attachment per statement
  // clang-format off
  std::vector<vk::AttachmentDescription> scene{
      {{}, kColorFormat, samples, clear, store, any, dont, vk::ImageLayout::eUndefined, vk::ImageLayout::eTransferSrcOptimal},
      {{}, kDepthFormat, samples, clear, store, any, dont, vk::ImageLayout::eUndefined, depth_layout}};
  std::vector<vk::AttachmentDescription> overlay{
      {{}, kColorFormat, samples, load, msaa ? dont : store, any, dont, vk::ImageLayout::eTransferDstOptimal,
       msaa ? vk::ImageLayout::eColorAttachmentOptimal : vk::ImageLayout::eTransferSrcOptimal},
      {{}, kDepthFormat, samples, load, store, any, dont, depth_layout, depth_layout}};
  if (msaa)
    overlay.push_back({{}, kColorFormat, vk::SampleCountFlagBits::e1, any, store, any, dont,
                       vk::ImageLayout::eUndefined, vk::ImageLayout::eTransferSrcOptimal});
  // clang-format on
  vk::SubpassDescription scene_subpass{{}, vk::PipelineBindPoint::eGraphics, {}, color_ref, {}, &depth_ref};
  vk::SubpassDescription overlay_subpass{
      {},
      vk::PipelineBindPoint::eGraphics,
      {},
      color_ref,
      msaa ? resolve_ref : vk::ArrayProxyNoTemporaries<const vk::AttachmentReference>{},
      &depth_ref};
  // Scene: after the last frame's copy and depth tests; before this frame's copy and depth tests.
  std::array<vk::SubpassDependency, 2> scene_deps{
      vk::SubpassDependency{
          VK_SUBPASS_EXTERNAL,
          0,
          transfer | fragment_tests,
          color_out | fragment_tests,
          {},
          A::eColorAttachmentWrite | A::eDepthStencilAttachmentWrite | A::eDepthStencilAttachmentRead},
      vk::SubpassDependency{0, VK_SUBPASS_EXTERNAL, color_out | fragment_tests, transfer | fragment_tests,
                            A::eColorAttachmentWrite | A::eDepthStencilAttachmentWrite,
                            A::eTransferRead | A::eDepthStencilAttachmentRead}};
  // Overlay: after the copy of the scene colour and the scene's depth writes; before the readback or blit.
  std::array<vk::SubpassDependency, 2> overlay_deps{
      vk::SubpassDependency{VK_SUBPASS_EXTERNAL, 0, transfer | fragment_tests, color_out | fragment_tests,
                            A::eTransferWrite | A::eDepthStencilAttachmentWrite,
                            A::eColorAttachmentRead | A::eColorAttachmentWrite | A::eDepthStencilAttachmentRead},
      vk::SubpassDependency{0, VK_SUBPASS_EXTERNAL, color_out, transfer, A::eColorAttachmentWrite, A::eTransferRead}};
  scene_pass = vk::raii::RenderPass(ctx->device, vk::RenderPassCreateInfo{{}, scene, scene_subpass, scene_deps});
  render_pass = vk::raii::RenderPass(ctx->device, vk::RenderPassCreateInfo{{}, overlay, overlay_subpass, overlay_deps});
}

void Renderer::Impl::create_pipelines() {
  auto& device = ctx->device;
  vk::PushConstantRange mesh_range{vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment, 0,
                                   sizeof(MeshPush)};
  mesh_layout = vk::raii::PipelineLayout(device, vk::PipelineLayoutCreateInfo{{}, {}, mesh_range});
  vk::PushConstantRange curve_range{vk::ShaderStageFlagBits::eVertex, 0, sizeof(CurvePush)};
  curve_layout = vk::raii::PipelineLayout(device, vk::PipelineLayoutCreateInfo{{}, {}, curve_range});

  auto mesh_vs = make_module(device, spv_mesh_vert, sizeof(spv_mesh_vert));
  auto mesh_fs = make_module(device, spv_mesh_frag, sizeof(spv_mesh_frag));
  auto curve_vs = make_module(device, spv_curve_vert, sizeof(spv_curve_vert));
  auto curve_fs = make_module(device, spv_curve_frag, sizeof(spv_curve_frag));

  vk::PipelineInputAssemblyStateCreateInfo assembly{{}, vk::PrimitiveTopology::eTriangleList};
  vk::PipelineViewportStateCreateInfo viewport{{}, 1, nullptr, 1, nullptr};
  std::array<vk::DynamicState, 2> dyn{vk::DynamicState::eViewport, vk::DynamicState::eScissor};
  vk::PipelineDynamicStateCreateInfo dynamic{{}, dyn};
  vk::PipelineMultisampleStateCreateInfo multisample{{}, samples};
  vk::PipelineColorBlendAttachmentState opaque{};
  opaque.colorWriteMask = vk::ColorComponentFlagBits::eR | vk::ColorComponentFlagBits::eG |
                          vk::ColorComponentFlagBits::eB | vk::ColorComponentFlagBits::eA;
  vk::PipelineColorBlendStateCreateInfo blend_opaque{{}, VK_FALSE, vk::LogicOp::eCopy, opaque};
  vk::PipelineColorBlendAttachmentState alpha = opaque;
  alpha.blendEnable = VK_TRUE;
  alpha.srcColorBlendFactor = vk::BlendFactor::eSrcAlpha;
  alpha.dstColorBlendFactor = vk::BlendFactor::eOneMinusSrcAlpha;
  alpha.colorBlendOp = vk::BlendOp::eAdd;
  alpha.srcAlphaBlendFactor = vk::BlendFactor::eOne;
  alpha.dstAlphaBlendFactor = vk::BlendFactor::eOneMinusSrcAlpha;
  alpha.alphaBlendOp = vk::BlendOp::eAdd;
  vk::PipelineColorBlendStateCreateInfo blend_alpha{{}, VK_FALSE, vk::LogicOp::eCopy, alpha};

  // Mesh pipelines: two vertex bindings (positions, normals).
  std::array<vk::VertexInputBindingDescription, 2> mesh_bindings{
      vk::VertexInputBindingDescription{0, sizeof(float) * 3, vk::VertexInputRate::eVertex},
      vk::VertexInputBindingDescription{1, sizeof(float) * 3, vk::VertexInputRate::eVertex}};
  std::array<vk::VertexInputAttributeDescription, 2> mesh_attrs{
      vk::VertexInputAttributeDescription{0, 0, vk::Format::eR32G32B32Sfloat, 0},
      vk::VertexInputAttributeDescription{1, 1, vk::Format::eR32G32B32Sfloat, 0}};
  vk::PipelineVertexInputStateCreateInfo mesh_input{{}, mesh_bindings, mesh_attrs};
  std::array<vk::PipelineShaderStageCreateInfo, 2> mesh_stages{
      vk::PipelineShaderStageCreateInfo{{}, vk::ShaderStageFlagBits::eVertex, *mesh_vs, "main"},
      vk::PipelineShaderStageCreateInfo{{}, vk::ShaderStageFlagBits::eFragment, *mesh_fs, "main"}};
  vk::PipelineDepthStencilStateCreateInfo depth_less{{}, VK_TRUE, VK_TRUE, vk::CompareOp::eLess};
  vk::PipelineDepthStencilStateCreateInfo depth_lequal{{}, VK_TRUE, VK_FALSE, vk::CompareOp::eLessOrEqual};

  auto make_mesh = [&](vk::PolygonMode mode, bool bias) {
    vk::PipelineRasterizationStateCreateInfo raster{{},
                                                    VK_FALSE,
                                                    VK_FALSE,
                                                    mode,
                                                    vk::CullModeFlagBits::eNone,
                                                    vk::FrontFace::eCounterClockwise,
                                                    bias ? VK_TRUE : VK_FALSE,
                                                    bias ? kWireDepthBiasConstant : 0.0f,
                                                    0.0f,
                                                    bias ? kWireDepthBiasSlope : 0.0f,
                                                    1.0f};
    vk::GraphicsPipelineCreateInfo pipeline_info{{},
                                                 mesh_stages,
                                                 &mesh_input,
                                                 &assembly,
                                                 nullptr,
                                                 &viewport,
                                                 &raster,
                                                 &multisample,
                                                 mode == vk::PolygonMode::eFill ? &depth_less : &depth_lequal,
                                                 &blend_opaque,
                                                 &dynamic,
                                                 *mesh_layout,
                                                 *scene_pass,
                                                 0};
    return vk::raii::Pipeline(device, nullptr, pipeline_info);
  };
  mesh_fill = make_mesh(vk::PolygonMode::eFill, false);
  mesh_fill_biased = make_mesh(vk::PolygonMode::eFill, true);
  if (ctx->fill_mode_non_solid) mesh_wire = make_mesh(vk::PolygonMode::eLine, false);

  vk::VertexInputBindingDescription curve_binding{0, sizeof(CurveVertex), vk::VertexInputRate::eVertex};
  std::array<vk::VertexInputAttributeDescription, 4> curve_attrs{
      vk::VertexInputAttributeDescription{0, 0, vk::Format::eR32G32B32Sfloat, offsetof(CurveVertex, a)},
      vk::VertexInputAttributeDescription{1, 0, vk::Format::eR32G32B32Sfloat, offsetof(CurveVertex, b)},
      vk::VertexInputAttributeDescription{2, 0, vk::Format::eR32G32B32A32Sfloat, offsetof(CurveVertex, corner)},
      vk::VertexInputAttributeDescription{3, 0, vk::Format::eR32G32B32A32Sfloat, offsetof(CurveVertex, color)}};
  vk::PipelineVertexInputStateCreateInfo curve_input{{}, curve_binding, curve_attrs};
  std::array<vk::PipelineShaderStageCreateInfo, 2> curve_stages{
      vk::PipelineShaderStageCreateInfo{{}, vk::ShaderStageFlagBits::eVertex, *curve_vs, "main"},
      vk::PipelineShaderStageCreateInfo{{}, vk::ShaderStageFlagBits::eFragment, *curve_fs, "main"}};
  vk::PipelineRasterizationStateCreateInfo curve_raster{{},
                                                        VK_FALSE,
                                                        VK_FALSE,
                                                        vk::PolygonMode::eFill,
                                                        vk::CullModeFlagBits::eNone,
                                                        vk::FrontFace::eCounterClockwise,
                                                        VK_FALSE,
                                                        0.0f,
                                                        0.0f,
                                                        0.0f,
                                                        1.0f};
  vk::GraphicsPipelineCreateInfo curve_info{
      {},           curve_stages,  &curve_input, &assembly, nullptr,       &viewport,    &curve_raster,
      &multisample, &depth_lequal, &blend_alpha, &dynamic,  *curve_layout, *render_pass, 0};
  curve = vk::raii::Pipeline(device, nullptr, curve_info);
}

vk::raii::DeviceMemory Renderer::Impl::bind_image_memory(vk::raii::Image& image) {
  auto req = image.getMemoryRequirements();
  auto type = ctx->find_memory(req.memoryTypeBits, vk::MemoryPropertyFlagBits::eDeviceLocal);
  if (!type) type = ctx->find_memory(req.memoryTypeBits, {});
  vk::raii::DeviceMemory mem(ctx->device, vk::MemoryAllocateInfo{req.size, type.value_or(0)});
  image.bindMemory(*mem, 0);
  return mem;
}

tl::expected<void, std::string> Renderer::Impl::ensure_target(uint32_t w, uint32_t h) {
  if (target.width == w && target.height == h && *target.framebuffer) return {};
  const auto& limits = ctx->properties.limits;
  if (w == 0 || h == 0 || w > limits.maxFramebufferWidth || h > limits.maxFramebufferHeight)
    return tl::unexpected("image size " + std::to_string(w) + "x" + std::to_string(h) + " is outside what " +
                          info.name + " supports (max " + std::to_string(limits.maxFramebufferWidth) + "x" +
                          std::to_string(limits.maxFramebufferHeight) + ")");
  target = Target{};
  const bool msaa = samples != vk::SampleCountFlagBits::e1;
  auto make_image = [&](vk::Format format, vk::SampleCountFlagBits s, vk::ImageUsageFlags usage) {
    return vk::raii::Image(
        ctx->device,
        vk::ImageCreateInfo{
            {}, vk::ImageType::e2D, format, vk::Extent3D{w, h, 1}, 1, 1, s, vk::ImageTiling::eOptimal, usage});
  };
  auto make_view = [&](vk::raii::Image& img, vk::Format format, vk::ImageAspectFlags aspect) {
    return vk::raii::ImageView(
        ctx->device, vk::ImageViewCreateInfo{
                         {}, *img, vk::ImageViewType::e2D, format, {}, vk::ImageSubresourceRange{aspect, 0, 1, 0, 1}});
  };
  using U = vk::ImageUsageFlagBits;
  target.scene_color = make_image(kColorFormat, samples, U::eColorAttachment | U::eTransferSrc);
  target.scene_color_mem = bind_image_memory(target.scene_color);
  target.scene_color_view = make_view(target.scene_color, kColorFormat, vk::ImageAspectFlagBits::eColor);
  target.scene_depth = make_image(kDepthFormat, samples, U::eDepthStencilAttachment);
  target.scene_depth_mem = bind_image_memory(target.scene_depth);
  target.scene_depth_view = make_view(target.scene_depth, kDepthFormat, vk::ImageAspectFlagBits::eDepth);
  std::array<vk::ImageView, 2> scene_views{*target.scene_color_view, *target.scene_depth_view};
  target.scene_framebuffer =
      vk::raii::Framebuffer(ctx->device, vk::FramebufferCreateInfo{{}, *scene_pass, scene_views, w, h, 1});
  target.color = make_image(
      kColorFormat, samples,
      msaa ? U::eColorAttachment | U::eTransferDst : U::eColorAttachment | U::eTransferDst | U::eTransferSrc);
  target.color_mem = bind_image_memory(target.color);
  target.color_view = make_view(target.color, kColorFormat, vk::ImageAspectFlagBits::eColor);
  std::vector<vk::ImageView> views{*target.color_view, *target.scene_depth_view};
  if (msaa) {
    target.resolve = make_image(kColorFormat, vk::SampleCountFlagBits::e1,
                                vk::ImageUsageFlagBits::eColorAttachment | vk::ImageUsageFlagBits::eTransferSrc);
    target.resolve_mem = bind_image_memory(target.resolve);
    target.resolve_view = make_view(target.resolve, kColorFormat, vk::ImageAspectFlagBits::eColor);
    views.push_back(*target.resolve_view);
  }
  target.framebuffer = vk::raii::Framebuffer(ctx->device, vk::FramebufferCreateInfo{{}, *render_pass, views, w, h, 1});
  auto rb = ctx->make_host_buffer(vk::DeviceSize(w) * h * 4, vk::BufferUsageFlagBits::eTransferDst);
  if (!rb) return tl::unexpected(rb.error());
  target.readback = std::move(*rb);
  target.width = w;
  target.height = h;
  return {};
}

Renderer::Renderer(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
Renderer::~Renderer() {
  if (m_impl && m_impl->ctx && *m_impl->ctx->device) m_impl->ctx->device.waitIdle();
}

tl::expected<std::unique_ptr<Renderer>, std::string> Renderer::create(const RendererOptions& options) try {
  detail::ContextOptions co{.validation = options.validation, .device_filter = options.device_filter};
  if (options.window) {
    co.instance_extensions = options.window->instance_extensions;
    co.device_extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    co.make_surface = options.window->make_surface;
  }
  auto ctx = detail::create_context(co);
  if (!ctx) return tl::unexpected(ctx.error());
  auto impl = std::make_unique<Impl>();
  impl->ctx = std::move(*ctx);
  const auto& props = impl->ctx->properties;
  impl->info.name = props.deviceName.data();
  impl->info.is_cpu = props.deviceType == vk::PhysicalDeviceType::eCpu;
  impl->info.api_version = props.apiVersion;
  impl->info.validation_enabled = options.validation;
  impl->reuse_scene = options.reuse_scene;
  impl->info.wireframe_supported = impl->ctx->fill_mode_non_solid;
  auto counts = props.limits.framebufferColorSampleCounts & props.limits.framebufferDepthSampleCounts;
  uint32_t s = 1;
  for (uint32_t want : {8u, 4u, 2u}) {
    const uint32_t asked =
        impl->info.is_cpu && options.msaa_samples_on_cpu > 0 ? options.msaa_samples_on_cpu : options.msaa_samples;
    if (want <= asked && (counts & static_cast<vk::SampleCountFlagBits>(want))) {
      s = want;
      break;
    }
  }
  impl->samples = static_cast<vk::SampleCountFlagBits>(s);
  impl->info.msaa_samples = s;
  impl->create_render_pass();
  impl->create_pipelines();
  vk::raii::CommandBuffers cmds(impl->ctx->device,
                                vk::CommandBufferAllocateInfo{*impl->ctx->pool, vk::CommandBufferLevel::ePrimary, 1});
  impl->cmd = std::move(cmds.front());
  impl->fence = vk::raii::Fence(impl->ctx->device, vk::FenceCreateInfo{});
  if (options.window) {
    impl->acquired = vk::raii::Semaphore(impl->ctx->device, vk::SemaphoreCreateInfo{});
    impl->finished = vk::raii::Semaphore(impl->ctx->device, vk::SemaphoreCreateInfo{});
  }
  return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
} catch (const vk::SystemError& e) {
  return tl::unexpected(std::string("Vulkan: ") + e.what());
}

const DeviceInfo& Renderer::device() const { return m_impl->info; }
const RenderStats& Renderer::stats() const { return m_impl->stats; }

tl::expected<void, std::string> Renderer::init_ui() try {
  auto& I = *m_impl;
  if (!I.ui) I.ui = std::make_unique<detail::ImGuiLayer>();
  return I.ui->init(*I.ctx, *I.render_pass, static_cast<VkSampleCountFlagBits>(I.samples));
} catch (const vk::SystemError& e) {
  return tl::unexpected(std::string("Vulkan: init_ui: ") + e.what());
}

std::vector<std::string> Renderer::validation_messages() const {
  std::lock_guard lock(m_impl->ctx->log->mutex);
  return m_impl->ctx->log->messages;
}

tl::expected<MeshId, std::string> Renderer::upload_mesh(std::span<const float> positions,
                                                        std::span<const float> normals,
                                                        std::span<const uint32_t> indices) try {
  if (positions.size() % 3 != 0 || normals.size() != positions.size() || indices.size() % 3 != 0)
    return tl::unexpected(
        std::string("upload_mesh: positions/normals must be 3 floats a vertex and match; indices 3 a triangle"));
  const auto vertex_count = positions.size() / 3;
  for (uint32_t i : indices)
    if (i >= vertex_count)
      return tl::unexpected("upload_mesh: index " + std::to_string(i) + " >= vertex count " +
                            std::to_string(vertex_count));
  GpuMesh m;
  auto p =
      m_impl->ctx->make_device_buffer(positions.data(), positions.size_bytes(), vk::BufferUsageFlagBits::eVertexBuffer);
  if (!p) return tl::unexpected(p.error());
  auto n =
      m_impl->ctx->make_device_buffer(normals.data(), normals.size_bytes(), vk::BufferUsageFlagBits::eVertexBuffer);
  if (!n) return tl::unexpected(n.error());
  auto ix =
      m_impl->ctx->make_device_buffer(indices.data(), indices.size_bytes(), vk::BufferUsageFlagBits::eIndexBuffer);
  if (!ix) return tl::unexpected(ix.error());
  m.positions = std::move(*p);
  m.normals = std::move(*n);
  m.indices = std::move(*ix);
  m.index_count = static_cast<uint32_t>(indices.size());
  MeshId id = m_impl->next_id++;
  ++m_impl->mesh_generation;
  m_impl->meshes.emplace(id, std::move(m));
  return id;
} catch (const vk::SystemError& e) {
  return tl::unexpected(std::string("Vulkan: upload_mesh: ") + e.what());
}

void Renderer::release_mesh(MeshId id) {
  m_impl->ctx->device.waitIdle();
  m_impl->meshes.erase(id);
  ++m_impl->mesh_generation;
}

// Key light: above and to the left of the eye, as in a design studio (unit, world).
static glm::vec3 key_light(const Camera& camera) {
  const glm::vec3 v = glm::normalize(camera.to_viewer);
  const glm::vec3 up = glm::normalize(camera.up);
  const glm::vec3 side = glm::normalize(glm::cross(up, v));
  return glm::normalize(0.55f * v + 0.70f * up - 0.45f * side);
}

// Records the scene pass (clear, every mesh) into `cmd`: the scene images hold the result afterwards.
void Renderer::Impl::record_scene_pass(const Frame& frame, uint32_t width, uint32_t height, glm::vec3 key) {
  std::array<vk::ClearValue, 2> clears;
  clears[0].color = vk::ClearColorValue(
      std::array<float, 4>{frame.background.r, frame.background.g, frame.background.b, frame.background.a});
  clears[1].depthStencil = vk::ClearDepthStencilValue{1.0f, 0};
  cmd.beginRenderPass(
      vk::RenderPassBeginInfo{*scene_pass, *target.scene_framebuffer, vk::Rect2D{{0, 0}, {width, height}}, clears},
      vk::SubpassContents::eInline);
  cmd.setViewport(0, vk::Viewport{0, 0, float(width), float(height), 0, 1});
  cmd.setScissor(0, vk::Rect2D{{0, 0}, {width, height}});
  const glm::mat4 vp = frame.camera.proj * frame.camera.view;
  const glm::vec3 v = glm::normalize(frame.camera.to_viewer);
  for (const auto& d : frame.meshes) {
    const auto& m = meshes.at(d.mesh);
    const bool wire = d.wireframe && *mesh_wire;
    MeshPush push{vp, glm::vec4(d.albedo, 0), glm::vec4(d.offset, 0), glm::vec4(key, 0), glm::vec4(v, 0)};
    cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, wire ? *mesh_fill_biased : *mesh_fill);
    cmd.bindVertexBuffers(0, {*m.positions.buffer, *m.normals.buffer}, {vk::DeviceSize{0}, vk::DeviceSize{0}});
    cmd.bindIndexBuffer(*m.indices.buffer, 0, vk::IndexType::eUint32);
    cmd.pushConstants<MeshPush>(*mesh_layout, vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment, 0,
                                push);
    cmd.drawIndexed(m.index_count, 1, 0, 0, 0);
    if (wire) {
      push.to_viewer.w = 1.0f;
      cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *mesh_wire);
      cmd.pushConstants<MeshPush>(*mesh_layout, vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment,
                                  0, push);
      cmd.drawIndexed(m.index_count, 1, 0, 0, 0);
    }
  }
  cmd.endRenderPass();
}

// Records the frame into `cmd` (begun, not ended): the scene pass where the camera or the meshes changed, the copy
// of the scene colour, the overlay pass; the colour result is left in the resolve (or
// colour) image in TRANSFER_SRC layout. Returns the number of curve vertices drawn.
tl::expected<uint32_t, std::string> Renderer::Impl::record_scene(const Frame& frame, uint32_t width, uint32_t height) {
  auto& I = *this;
  if (auto ok = I.ensure_target(width, height); !ok) return tl::unexpected(ok.error());
  for (const auto& d : frame.meshes)
    if (!I.meshes.count(d.mesh)) return tl::unexpected("render: unknown mesh id " + std::to_string(d.mesh));

  // Curves: 6 vertices a segment, built on the CPU each frame (they are small).
  std::vector<CurveVertex> curve_vertices;
  for (const auto& c : frame.curves) {
    const size_t n = c.points.size();
    if (n < 2) continue;
    const size_t segments = c.closed ? n : n - 1;
    for (size_t i = 0; i < segments; ++i) {
      const glm::vec3 a = c.points[i], b = c.points[(i + 1) % n];
      const glm::vec2 corners[6] = {{-1, 0}, {1, 0}, {1, 1}, {-1, 0}, {1, 1}, {-1, 1}};
      for (const auto& k : corners) curve_vertices.push_back({a, b, glm::vec4(k.x, k.y, c.width_px, 0), c.color});
    }
  }
  // The curve vertices go into one host buffer kept between frames (grown when a frame needs more).
  if (!curve_vertices.empty()) {
    if (I.curve_buffer.size < curve_vertices.size() * sizeof(CurveVertex)) {
      auto cb = I.ctx->make_host_buffer(2 * curve_vertices.size() * sizeof(CurveVertex),
                                        vk::BufferUsageFlagBits::eVertexBuffer);
      if (!cb) return tl::unexpected(cb.error());
      curve_buffer = std::move(*cb);
    }
    void* p = curve_buffer.memory.mapMemory(0, curve_vertices.size() * sizeof(CurveVertex));
    std::memcpy(p, curve_vertices.data(), curve_vertices.size() * sizeof(CurveVertex));
    curve_buffer.memory.unmapMemory();
  }

  SceneKey key{frame.camera.view, frame.camera.proj, frame.camera.to_viewer, frame.camera.up,
               frame.background,  frame.meshes,      I.mesh_generation};
  cmd.reset();
  cmd.begin(vk::CommandBufferBeginInfo{vk::CommandBufferUsageFlagBits::eOneTimeSubmit});
  ++I.stats.frames;
  if (!I.reuse_scene || !I.target.scene || !same_scene(*I.target.scene, key)) {
    I.record_scene_pass(frame, width, height, key_light(frame.camera));
    I.target.scene = std::move(key);
    ++I.stats.scene_passes;
  }
  // The frame's colour starts as the scene's.
  const vk::ImageSubresourceRange range{vk::ImageAspectFlagBits::eColor, 0, 1, 0, 1};
  cmd.pipelineBarrier(vk::PipelineStageFlagBits::eTransfer | vk::PipelineStageFlagBits::eColorAttachmentOutput,
                      vk::PipelineStageFlagBits::eTransfer, {}, {}, {},
                      layout_barrier({}, vk::AccessFlagBits::eTransferWrite, vk::ImageLayout::eUndefined,
                                     vk::ImageLayout::eTransferDstOptimal, *I.target.color, range));
  const vk::ImageSubresourceLayers layers{vk::ImageAspectFlagBits::eColor, 0, 0, 1};
  cmd.copyImage(*I.target.scene_color, vk::ImageLayout::eTransferSrcOptimal, *I.target.color,
                vk::ImageLayout::eTransferDstOptimal,
                vk::ImageCopy{layers, {0, 0, 0}, layers, {0, 0, 0}, vk::Extent3D{width, height, 1}});

  cmd.beginRenderPass(
      vk::RenderPassBeginInfo{*I.render_pass, *I.target.framebuffer, vk::Rect2D{{0, 0}, {width, height}}},
      vk::SubpassContents::eInline);
  cmd.setViewport(0, vk::Viewport{0, 0, float(width), float(height), 0, 1});
  cmd.setScissor(0, vk::Rect2D{{0, 0}, {width, height}});
  if (!curve_vertices.empty()) {
    const glm::mat4 vp = frame.camera.proj * frame.camera.view;
    CurvePush push{vp, glm::vec4(float(width), float(height), kCurveDepthPull, 0)};
    cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *I.curve);
    cmd.bindVertexBuffers(0, {*curve_buffer.buffer}, {vk::DeviceSize{0}});
    cmd.pushConstants<CurvePush>(*I.curve_layout, vk::ShaderStageFlagBits::eVertex, 0, push);
    cmd.draw(static_cast<uint32_t>(curve_vertices.size()), 1, 0, 0);
  }
  if (I.ui) I.ui->draw(frame.ui, *cmd);
  cmd.endRenderPass();

  return static_cast<uint32_t>(curve_vertices.size());
}

tl::expected<Image, std::string> Renderer::render(const Frame& frame, uint32_t width, uint32_t height) try {
  auto& I = *m_impl;
  auto& cmd = I.cmd;
  if (auto rec = I.record_scene(frame, width, height); !rec) return tl::unexpected(rec.error());
  const vk::Image src = I.samples == vk::SampleCountFlagBits::e1 ? *I.target.color : *I.target.resolve;
  cmd.copyImageToBuffer(
      src, vk::ImageLayout::eTransferSrcOptimal, *I.target.readback.buffer,
      vk::BufferImageCopy{0, 0, 0, vk::ImageSubresourceLayers{vk::ImageAspectFlagBits::eColor, 0, 0, 1},
                          vk::Offset3D{0, 0, 0}, vk::Extent3D{width, height, 1}});
  vk::BufferMemoryBarrier to_host{vk::AccessFlagBits::eTransferWrite,
                                  vk::AccessFlagBits::eHostRead,
                                  VK_QUEUE_FAMILY_IGNORED,
                                  VK_QUEUE_FAMILY_IGNORED,
                                  *I.target.readback.buffer,
                                  0,
                                  VK_WHOLE_SIZE};
  cmd.pipelineBarrier(vk::PipelineStageFlagBits::eTransfer, vk::PipelineStageFlagBits::eHost, {}, {}, to_host, {});
  cmd.end();

  I.ctx->device.resetFences({*I.fence});
  vk::CommandBuffer raw = *cmd;
  I.ctx->queue.submit(vk::SubmitInfo{{}, {}, raw}, *I.fence);
  if (I.ctx->device.waitForFences({*I.fence}, VK_TRUE, UINT64_MAX) != vk::Result::eSuccess)
    return tl::unexpected(std::string("Vulkan: render did not finish"));

  Image image;
  image.width = width;
  image.height = height;
  image.rgba.resize(size_t(width) * height * 4);
  const void* p = I.target.readback.memory.mapMemory(0, image.rgba.size());
  std::memcpy(image.rgba.data(), p, image.rgba.size());
  I.target.readback.memory.unmapMemory();
  return image;
} catch (const vk::SystemError& e) {
  return tl::unexpected(std::string("Vulkan: render: ") + e.what());
}

}  // namespace tapeline::engine

namespace tapeline::engine {

tl::expected<void, std::string> Renderer::Impl::ensure_swapchain(uint32_t w, uint32_t h) {
  auto& c = *ctx;
  if (!*c.surface) return tl::unexpected(std::string("present: the renderer was created without a window"));
  const auto caps = c.physical.getSurfaceCapabilitiesKHR(*c.surface);
  vk::Extent2D extent = caps.currentExtent;
  if (extent.width == UINT32_MAX) {
    extent.width = std::clamp(w, caps.minImageExtent.width, caps.maxImageExtent.width);
    extent.height = std::clamp(h, caps.minImageExtent.height, caps.maxImageExtent.height);
  }
  if (*swapchain && extent == swap_extent) return {};
  if (extent.width == 0 || extent.height == 0) return {};  // minimised: nothing to present to
  if (!(caps.supportedUsageFlags & vk::ImageUsageFlagBits::eTransferDst))
    return tl::unexpected(std::string("present: the window surface cannot be a blit destination"));
  const auto formats = c.physical.getSurfaceFormatsKHR(*c.surface);
  if (formats.empty())
    return tl::unexpected(
        std::string("present: the window surface offers no formats (an X server at depth 16? use 24)"));
  vk::SurfaceFormatKHR format = formats[0];
  for (const auto& f : formats)
    if (f.format == vk::Format::eB8G8R8A8Unorm || f.format == vk::Format::eR8G8B8A8Unorm) {
      format = f;
      break;
    }
  uint32_t count = std::max(caps.minImageCount + 1, 2u);
  if (caps.maxImageCount > 0) count = std::min(count, caps.maxImageCount);
  c.device.waitIdle();
  vk::SwapchainCreateInfoKHR sc_info{{},
                                     *c.surface,
                                     count,
                                     format.format,
                                     format.colorSpace,
                                     extent,
                                     1,
                                     vk::ImageUsageFlagBits::eTransferDst,
                                     vk::SharingMode::eExclusive,
                                     {},
                                     caps.currentTransform,
                                     vk::CompositeAlphaFlagBitsKHR::eOpaque,
                                     vk::PresentModeKHR::eFifo,
                                     VK_TRUE,
                                     *swapchain};
  swapchain = vk::raii::SwapchainKHR(c.device, sc_info);
  swap_images = swapchain.getImages();
  swap_extent = extent;
  return {};
}

tl::expected<bool, std::string> Renderer::present(const Frame& frame, uint32_t width, uint32_t height) try {
  auto& I = *m_impl;
  if (auto ok = I.ensure_swapchain(width, height); !ok) return tl::unexpected(ok.error());
  if (!*I.swapchain || I.swap_extent.width == 0) return false;
  const uint32_t w = I.swap_extent.width, h = I.swap_extent.height;
  uint32_t index = 0;
  try {
    auto [result, i] = I.swapchain.acquireNextImage(UINT64_MAX, *I.acquired);
    if (result == vk::Result::eSuboptimalKHR) I.swap_extent = vk::Extent2D{0, 0};  // recreate next frame
    index = i;
  } catch (const vk::OutOfDateKHRError&) {
    I.swap_extent = vk::Extent2D{0, 0};
    return false;
  }
  if (auto rec = I.record_scene(frame, w, h); !rec) return tl::unexpected(rec.error());
  auto& cmd = I.cmd;
  const vk::Image src = I.samples == vk::SampleCountFlagBits::e1 ? *I.target.color : *I.target.resolve;
  const vk::Image dst = I.swap_images[index];
  const vk::ImageSubresourceRange range{vk::ImageAspectFlagBits::eColor, 0, 1, 0, 1};
  const vk::ImageMemoryBarrier to_dst =
      layout_barrier({}, vk::AccessFlagBits::eTransferWrite, vk::ImageLayout::eUndefined,
                     vk::ImageLayout::eTransferDstOptimal, dst, range);
  cmd.pipelineBarrier(vk::PipelineStageFlagBits::eTransfer, vk::PipelineStageFlagBits::eTransfer, {}, {}, {}, to_dst);
  const vk::ImageSubresourceLayers layers{vk::ImageAspectFlagBits::eColor, 0, 0, 1};
  const std::array<vk::Offset3D, 2> box{vk::Offset3D{0, 0, 0}, vk::Offset3D{int32_t(w), int32_t(h), 1}};
  cmd.blitImage(src, vk::ImageLayout::eTransferSrcOptimal, dst, vk::ImageLayout::eTransferDstOptimal,
                vk::ImageBlit{layers, box, layers, box}, vk::Filter::eNearest);
  const vk::ImageMemoryBarrier to_present =
      layout_barrier(vk::AccessFlagBits::eTransferWrite, {}, vk::ImageLayout::eTransferDstOptimal,
                     vk::ImageLayout::ePresentSrcKHR, dst, range);
  cmd.pipelineBarrier(vk::PipelineStageFlagBits::eTransfer, vk::PipelineStageFlagBits::eBottomOfPipe, {}, {}, {},
                      to_present);
  cmd.end();
  I.ctx->device.resetFences({*I.fence});
  const vk::PipelineStageFlags wait_stage = vk::PipelineStageFlagBits::eTransfer;
  vk::CommandBuffer raw = *cmd;
  vk::Semaphore wait = *I.acquired, signal = *I.finished;
  I.ctx->queue.submit(vk::SubmitInfo{wait, wait_stage, raw, signal}, *I.fence);
  vk::SwapchainKHR sc = *I.swapchain;
  try {
    const vk::Result r = I.ctx->queue.presentKHR(vk::PresentInfoKHR{signal, sc, index});
    if (r == vk::Result::eSuboptimalKHR) I.swap_extent = vk::Extent2D{0, 0};
  } catch (const vk::OutOfDateKHRError&) {
    I.swap_extent = vk::Extent2D{0, 0};
  }
  if (I.ctx->device.waitForFences({*I.fence}, VK_TRUE, UINT64_MAX) != vk::Result::eSuccess)
    return tl::unexpected(std::string("Vulkan: frame did not finish"));
  return true;
} catch (const vk::SystemError& e) {
  return tl::unexpected(std::string("Vulkan: present: ") + e.what());
}

}  // namespace tapeline::engine
