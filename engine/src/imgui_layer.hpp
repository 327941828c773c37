// Internal: the ImGui draw layer of the renderer (imgui_layer.cpp).
#pragma once

#include "vk_context.hpp"

#include <tl/expected.hpp>

#include <string>

struct ImDrawData;
struct ImGuiContext;

namespace tapeline::engine::detail {

class ImGuiLayer {
 public:
  ImGuiLayer() = default;
  ~ImGuiLayer();
  ImGuiLayer(const ImGuiLayer&) = delete;
  ImGuiLayer& operator=(const ImGuiLayer&) = delete;

  // Initialises the backend for the current ImGui context and uploads its font atlas.
  tl::expected<void, std::string> init(Context& ctx, VkRenderPass render_pass, VkSampleCountFlagBits samples);
  // Records the draw data into the render pass being recorded (no-op before init or without data).
  void draw(const ImDrawData* data, VkCommandBuffer cmd);
  [[nodiscard]] bool ready() const { return m_initialised; }

 private:
  vk::raii::DescriptorPool m_pool{nullptr};
  ImGuiContext* m_context = nullptr;
  bool m_initialised = false;
};

}  // namespace tapeline::engine::detail
