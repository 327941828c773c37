// The engine's ImGui layer: Dear ImGui's own Vulkan backend (imgui_impl_vulkan, in Debian's libimgui.a) drawing the
// app's ImGui frame in the scene's render pass, after the meshes and curves. The ImGui context belongs to the app
// (it must outlive the renderer); the engine only draws its draw data.
//
// Supports: offscreen targets and the window's swapchain (one render pass serves both), MSAA.
// Does not support: several ImGui contexts on one renderer, textures other than the font atlas. The ImGui context
// it was set up with must outlive it (the app owns it).
#include "imgui_layer.hpp"

#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>

namespace tapeline::engine::detail {

namespace {
// Descriptor sets for the font atlas (ImGui needs one; a few spare).
constexpr uint32_t kImGuiDescriptors = 8;
}  // namespace

namespace {
// Makes `context` current for a scope (the backend keeps its state in the context it was set up with; the app may
// have made another one current since).
struct CurrentContext {
  ImGuiContext* previous;
  explicit CurrentContext(ImGuiContext* c) : previous(ImGui::GetCurrentContext()) { ImGui::SetCurrentContext(c); }
  ~CurrentContext() { ImGui::SetCurrentContext(previous); }
  CurrentContext(const CurrentContext&) = delete;
  CurrentContext& operator=(const CurrentContext&) = delete;
};
}  // namespace

ImGuiLayer::~ImGuiLayer() {
  if (!m_initialised) return;
  const CurrentContext scope(m_context);
  ImGui_ImplVulkan_Shutdown();
}

tl::expected<void, std::string> ImGuiLayer::init(Context& ctx, VkRenderPass render_pass,
                                                 VkSampleCountFlagBits samples) {
  if (m_initialised) return {};
  if (!ImGui::GetCurrentContext()) return tl::unexpected(std::string("init_ui: no ImGui context (the app makes it)"));
  const vk::DescriptorPoolSize size{vk::DescriptorType::eCombinedImageSampler, kImGuiDescriptors};
  m_pool = vk::raii::DescriptorPool(
      ctx.device,
      vk::DescriptorPoolCreateInfo{vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet, kImGuiDescriptors, size});
  ImGui_ImplVulkan_InitInfo info{};
  info.Instance = *ctx.instance;
  info.PhysicalDevice = *ctx.physical;
  info.Device = *ctx.device;
  info.QueueFamily = ctx.queue_family;
  info.Queue = *ctx.queue;
  info.DescriptorPool = *m_pool;
  info.Subpass = 0;
  info.MinImageCount = 2;  // the backend asserts >= 2; frames here are waited for one at a time
  info.ImageCount = 2;
  info.MSAASamples = samples;
  if (!ImGui_ImplVulkan_Init(&info, render_pass))
    return tl::unexpected(std::string("ImGui Vulkan backend: init failed"));
  m_initialised = true;
  m_context = ImGui::GetCurrentContext();
  ctx.run_once([](vk::raii::CommandBuffer& cmd) { ImGui_ImplVulkan_CreateFontsTexture(*cmd); });
  ImGui_ImplVulkan_DestroyFontUploadObjects();
  return {};
}

void ImGuiLayer::draw(const ImDrawData* data, VkCommandBuffer cmd) {
  if (!m_initialised || !data || data->CmdListsCount == 0) return;
  const CurrentContext scope(m_context);
  // The backend takes a non-const pointer but only reads the draw data.
  ImGui_ImplVulkan_RenderDrawData(const_cast<ImDrawData*>(data), cmd);
}

}  // namespace tapeline::engine::detail
