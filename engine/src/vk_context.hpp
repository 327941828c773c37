// Internal: Vulkan instance/device selection and buffer helpers shared by the offscreen renderer.
#pragma once

#include <vulkan/vulkan_raii.hpp>

#include <tl/expected.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace tapeline::engine::detail {

struct ValidationLog {
  mutable std::mutex mutex;
  std::vector<std::string> messages;
};

struct Buffer {
  vk::raii::Buffer buffer{nullptr};
  vk::raii::DeviceMemory memory{nullptr};
  vk::DeviceSize size = 0;
  bool host_visible = false;
};

struct Context {
  vk::raii::Context context;
  vk::raii::Instance instance{nullptr};
  vk::raii::DebugUtilsMessengerEXT messenger{nullptr};
  vk::raii::SurfaceKHR surface{nullptr};  // only when a window surface was asked for
  vk::raii::PhysicalDevice physical{nullptr};
  vk::raii::Device device{nullptr};
  vk::raii::Queue queue{nullptr};
  uint32_t queue_family = 0;
  vk::raii::CommandPool pool{nullptr};
  vk::PhysicalDeviceProperties properties;
  vk::PhysicalDeviceMemoryProperties memory_properties;
  bool fill_mode_non_solid = false;
  std::unique_ptr<ValidationLog> log = std::make_unique<ValidationLog>();

  // Finds a memory type with all of `required` (and `preferred` too when one exists).
  [[nodiscard]] std::optional<uint32_t> find_memory(uint32_t type_bits, vk::MemoryPropertyFlags required,
                                                    vk::MemoryPropertyFlags preferred = {}) const;
  // A buffer the GPU reads (vertex/index): device-local; host-visible where such memory exists (lavapipe,
  // UMA), else filled through a staging buffer.
  tl::expected<Buffer, std::string> make_device_buffer(const void* data, vk::DeviceSize size,
                                                       vk::BufferUsageFlags usage);
  // A host-visible, host-coherent buffer (readback, per-frame curve vertices).
  tl::expected<Buffer, std::string> make_host_buffer(vk::DeviceSize size, vk::BufferUsageFlags usage);
  // Records and runs `record` on a one-time command buffer, then waits for the queue.
  template <class F>
  void run_once(F&& record);
};

struct ContextOptions {
  bool validation = false;
  std::string device_filter;
  std::vector<const char*> instance_extensions;  // extra (e.g. surface extensions from GLFW)
  std::vector<const char*> device_extensions;    // extra (e.g. VK_KHR_swapchain)
  // Creates a window surface for the instance (the app's windowing library does this); the device chosen
  // must then be able to present to it. Returns VK_NULL_HANDLE on failure.
  std::function<VkSurfaceKHR(VkInstance)> make_surface;
};

tl::expected<std::unique_ptr<Context>, std::string> create_context(const ContextOptions& options);

template <class F>
void Context::run_once(F&& record) {
  vk::raii::CommandBuffers cmds(device, vk::CommandBufferAllocateInfo{*pool, vk::CommandBufferLevel::ePrimary, 1});
  vk::raii::CommandBuffer& cmd = cmds.front();
  cmd.begin(vk::CommandBufferBeginInfo{vk::CommandBufferUsageFlagBits::eOneTimeSubmit});
  record(cmd);
  cmd.end();
  vk::raii::Fence fence(device, vk::FenceCreateInfo{});
  vk::CommandBuffer raw = *cmd;
  queue.submit(vk::SubmitInfo{{}, {}, raw}, *fence);
  [[maybe_unused]] vk::Result r = device.waitForFences({*fence}, VK_TRUE, UINT64_MAX);
}

}  // namespace tapeline::engine::detail
