#include "tapeline/input/usb_devices.hpp"

#include <libusb.h>

#include <cstdio>
#include <memory>

namespace tapeline::input {

tl::expected<std::vector<UsbPenDevice>, std::string> list_pen_devices() {
  libusb_context* ctx = nullptr;
  if (int rc = libusb_init(&ctx); rc != 0)
    return tl::unexpected(std::string("libusb: init failed: ") + libusb_error_name(rc));
  std::unique_ptr<libusb_context, decltype(&libusb_exit)> guard(ctx, &libusb_exit);
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  if (n < 0) return tl::unexpected(std::string("libusb: cannot list devices: ") + libusb_error_name(int(n)));
  std::vector<UsbPenDevice> out;
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor desc{};
    if (libusb_get_device_descriptor(list[i], &desc) != 0) continue;
    if (desc.idVendor != kWacomVendorId) continue;
    UsbPenDevice d;
    d.vendor_id = desc.idVendor;
    d.product_id = desc.idProduct;
    d.bus = libusb_get_bus_number(list[i]);
    d.address = libusb_get_device_address(list[i]);
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04x:%04x", d.vendor_id, d.product_id);
    d.name = buf;
    out.push_back(d);
  }
  libusb_free_device_list(list, 1);
  return out;
}

}  // namespace tapeline::input
