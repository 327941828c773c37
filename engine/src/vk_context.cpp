#include "vk_context.hpp"

#include <algorithm>
#include <cstring>

namespace tapeline::engine::detail {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

// Never throws: called from inside the Vulkan loader.
VKAPI_ATTR VkBool32 VKAPI_CALL on_validation_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                                     const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                     void* user) noexcept {
  if (severity < VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) return VK_FALSE;
  try {
    auto* log = static_cast<ValidationLog*>(user);
    std::lock_guard lock(log->mutex);
    log->messages.emplace_back(data && data->pMessage ? data->pMessage : "(no message)");
  } catch (...) {}
  return VK_FALSE;
}

int device_rank(vk::PhysicalDeviceType type) {
  switch (type) {
    case vk::PhysicalDeviceType::eDiscreteGpu: return 0;
    case vk::PhysicalDeviceType::eIntegratedGpu: return 1;
    case vk::PhysicalDeviceType::eVirtualGpu: return 2;
    case vk::PhysicalDeviceType::eCpu: return 3;
    default: return 4;
  }
}

}  // namespace

std::optional<uint32_t> Context::find_memory(uint32_t type_bits, vk::MemoryPropertyFlags required,
                                             vk::MemoryPropertyFlags preferred) const {
  std::optional<uint32_t> fallback;
  for (uint32_t i = 0; i < memory_properties.memoryTypeCount; ++i) {
    if (!(type_bits & (1u << i))) continue;
    auto flags = memory_properties.memoryTypes[i].propertyFlags;
    if ((flags & required) != required) continue;
    if ((flags & preferred) == preferred) return i;
    if (!fallback) fallback = i;
  }
  return fallback;
}

tl::expected<Buffer, std::string> Context::make_host_buffer(vk::DeviceSize size, vk::BufferUsageFlags usage) {
  Buffer b;
  b.size = std::max<vk::DeviceSize>(size, 16);
  b.buffer = vk::raii::Buffer(device, vk::BufferCreateInfo{{}, b.size, usage, vk::SharingMode::eExclusive});
  auto req = b.buffer.getMemoryRequirements();
  auto type = find_memory(req.memoryTypeBits,
                          vk::MemoryPropertyFlagBits::eHostVisible | vk::MemoryPropertyFlagBits::eHostCoherent,
                          vk::MemoryPropertyFlagBits::eHostCached);
  if (!type) return tl::unexpected(std::string("Vulkan device has no host-visible coherent memory"));
  b.memory = vk::raii::DeviceMemory(device, vk::MemoryAllocateInfo{req.size, *type});
  b.buffer.bindMemory(*b.memory, 0);
  b.host_visible = true;
  return b;
}

tl::expected<Buffer, std::string> Context::make_device_buffer(const void* data, vk::DeviceSize size,
                                                              vk::BufferUsageFlags usage) {
  Buffer b;
  b.size = std::max<vk::DeviceSize>(size, 16);
  b.buffer = vk::raii::Buffer(
      device,
      vk::BufferCreateInfo{{}, b.size, usage | vk::BufferUsageFlagBits::eTransferDst, vk::SharingMode::eExclusive});
  auto req = b.buffer.getMemoryRequirements();
  // Unified memory (lavapipe, integrated GPUs): write straight into device-local, host-visible memory.
  auto direct = find_memory(req.memoryTypeBits, vk::MemoryPropertyFlagBits::eDeviceLocal |
                                                    vk::MemoryPropertyFlagBits::eHostVisible |
                                                    vk::MemoryPropertyFlagBits::eHostCoherent);
  if (direct) {
    b.memory = vk::raii::DeviceMemory(device, vk::MemoryAllocateInfo{req.size, *direct});
    b.buffer.bindMemory(*b.memory, 0);
    b.host_visible = true;
    if (data && size) {
      void* p = b.memory.mapMemory(0, size);
      std::memcpy(p, data, size);
      b.memory.unmapMemory();
    }
    return b;
  }
  // Discrete GPU: device-local memory filled from a staging buffer.
  auto local = find_memory(req.memoryTypeBits, vk::MemoryPropertyFlagBits::eDeviceLocal);
  if (!local) return tl::unexpected(std::string("Vulkan device has no device-local memory for a buffer"));
  b.memory = vk::raii::DeviceMemory(device, vk::MemoryAllocateInfo{req.size, *local});
  b.buffer.bindMemory(*b.memory, 0);
  if (data && size) {
    auto staging = make_host_buffer(size, vk::BufferUsageFlagBits::eTransferSrc);
    if (!staging) return tl::unexpected(staging.error());
    void* p = staging->memory.mapMemory(0, size);
    std::memcpy(p, data, size);
    staging->memory.unmapMemory();
    run_once([&](vk::raii::CommandBuffer& cmd) {
      cmd.copyBuffer(*staging->buffer, *b.buffer, vk::BufferCopy{0, 0, size});
    });
  }
  return b;
}

tl::expected<std::unique_ptr<Context>, std::string> create_context(const ContextOptions& options) try {
  auto ctx = std::make_unique<Context>();
  vk::ApplicationInfo app{"tapeline", 1, "tapeline", 1, VK_API_VERSION_1_1};

  std::vector<const char*> layers;
  std::vector<const char*> extensions = options.instance_extensions;
  if (options.validation) {
    auto available = ctx->context.enumerateInstanceLayerProperties();
    bool found = std::any_of(available.begin(), available.end(), [](const vk::LayerProperties& p) {
      return std::strcmp(p.layerName, kValidationLayer) == 0;
    });
    if (!found)
      return tl::unexpected(std::string("Vulkan: validation requested but ") + kValidationLayer +
                            " is not installed (Debian package vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }

  using Sev = vk::DebugUtilsMessageSeverityFlagBitsEXT;
  using Type = vk::DebugUtilsMessageTypeFlagBitsEXT;
  vk::DebugUtilsMessengerCreateInfoEXT messenger_info{{},
                                                      Sev::eWarning | Sev::eError,
                                                      Type::eGeneral | Type::eValidation | Type::ePerformance,
                                                      &on_validation_message,
                                                      ctx->log.get()};
  vk::InstanceCreateInfo instance_info{{}, &app, layers, extensions};
  if (options.validation) instance_info.pNext = &messenger_info;  // also catches instance create/destroy
  ctx->instance = vk::raii::Instance(ctx->context, instance_info);
  if (options.validation) ctx->messenger = vk::raii::DebugUtilsMessengerEXT(ctx->instance, messenger_info);

  if (options.make_surface) {
    VkSurfaceKHR raw = options.make_surface(*ctx->instance);
    if (raw == VK_NULL_HANDLE) return tl::unexpected(std::string("Vulkan: could not create a window surface"));
    ctx->surface = vk::raii::SurfaceKHR(ctx->instance, raw);
  }
  vk::raii::PhysicalDevices devices(ctx->instance);
  if (devices.empty())
    return tl::unexpected(std::string("Vulkan: no physical device (install mesa-vulkan-drivers for lavapipe)"));
  std::vector<size_t> order(devices.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return device_rank(devices[a].getProperties().deviceType) < device_rank(devices[b].getProperties().deviceType);
  });
  std::string names;
  for (size_t i : order) {
    auto props = devices[i].getProperties();
    std::string name = props.deviceName.data();
    names += (names.empty() ? "" : ", ") + name;
    if (!options.device_filter.empty() && name.find(options.device_filter) == std::string::npos) continue;
    auto families = devices[i].getQueueFamilyProperties();
    for (uint32_t f = 0; f < families.size(); ++f) {
      const bool can_present = !*ctx->surface || devices[i].getSurfaceSupportKHR(f, *ctx->surface);
      if ((families[f].queueFlags & vk::QueueFlagBits::eGraphics) && can_present) {
        ctx->physical = std::move(devices[i]);
        ctx->queue_family = f;
        break;
      }
    }
    if (*ctx->physical) break;
  }
  if (!*ctx->physical) {
    return tl::unexpected(
        "Vulkan: no device with a graphics queue" +
        (options.device_filter.empty() ? std::string() : " matching '" + options.device_filter + "'") +
        " (found: " + (names.empty() ? std::string("none") : names) + ")");
  }
  ctx->properties = ctx->physical.getProperties();
  ctx->memory_properties = ctx->physical.getMemoryProperties();
  auto features = ctx->physical.getFeatures();
  ctx->fill_mode_non_solid = features.fillModeNonSolid == VK_TRUE;

  float priority = 1.0f;
  vk::DeviceQueueCreateInfo queue_info{{}, ctx->queue_family, 1, &priority};
  vk::PhysicalDeviceFeatures enabled{};
  enabled.fillModeNonSolid = features.fillModeNonSolid;
  vk::DeviceCreateInfo device_info{{}, queue_info, {}, options.device_extensions, &enabled};
  ctx->device = vk::raii::Device(ctx->physical, device_info);
  ctx->queue = vk::raii::Queue(ctx->device, ctx->queue_family, 0);
  ctx->pool = vk::raii::CommandPool(
      ctx->device, vk::CommandPoolCreateInfo{vk::CommandPoolCreateFlagBits::eResetCommandBuffer, ctx->queue_family});
  return ctx;
} catch (const vk::SystemError& e) {
  return tl::unexpected(std::string("Vulkan: ") + e.what());
}

}  // namespace tapeline::engine::detail
