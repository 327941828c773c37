// Enumerates USB pen tablets (Wacom, vendor 0x056a) through libusb. No Vulkan, no windowing.
// Supports: listing; zero devices (as in CI containers without /dev/bus/usb) is a normal result.
// Does not yet: read HID descriptors or reports (see the pen-input issue).
#pragma once

#include <tl/expected.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tapeline::input {

struct UsbPenDevice {
  uint16_t vendor_id = 0;
  uint16_t product_id = 0;
  uint8_t bus = 0;
  uint8_t address = 0;
  std::string name;  // product string when readable, else "vid:pid"
};

inline constexpr uint16_t kWacomVendorId = 0x056a;

tl::expected<std::vector<UsbPenDevice>, std::string> list_pen_devices();

}  // namespace tapeline::input
