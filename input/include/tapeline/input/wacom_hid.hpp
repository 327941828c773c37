// Pen tablets over libusb/HID: Wacom (vendor 0x056a) and any USB HID device whose report descriptor has a
// digitizer pen collection.
//
// Supports: reading the HID report descriptor of the pen interface; switching Wacom devices into their
// full-resolution custom mode when the descriptor offers the DataMode feature usage 0xFF0D1002 (feature
// report set to 2, as the Linux driver does); protocol IV/V devices without a usable descriptor (fixed
// packets, see wacom_protocol4.hpp); detaching the kernel driver while in use and reattaching it on close;
// asynchronous interrupt transfers on a background thread feeding a lock-free queue; hotplug (libusb's
// callbacks where the platform has them, else a rescan every second); unplug ends an open stroke;
// permission problems reported with the udev rule that fixes them. Zero devices (CI) is a normal result.
// Does not support: Bluetooth/I2C tablets (not USB), touch and express keys (ignored), more than one pen
// interface per device (the first is used). Tested here only without devices: none was attached.
// Crash safety: the kernel releases claimed interfaces when the process dies but does not rebind its
// driver; the app closes sources on SIGINT/SIGTERM and normal exit, and `tapeline pen list` says how to
// rebind after a crash (unplug/replug).
#pragma once

#include "tapeline/input/pen_source.hpp"

#include <tl/expected.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace tapeline::input {

struct UsbPenInfo {
  uint16_t vendor_id = 0, product_id = 0;
  uint8_t bus = 0, address = 0;
  std::string name;           // product string when readable, else "vid:pid"
  int interface_number = -1;  // the pen's HID interface
  uint8_t endpoint = 0;       // its interrupt IN endpoint
  uint16_t max_packet = 0;
  std::string mode;  // "hid", "wacom custom mode (DataMode 2)", "protocol IV/V fixed packets"
  double width_mm = 0.0, height_mm = 0.0;
  std::string problem;  // why it cannot be used (permissions, no pen interface); empty when usable
  std::vector<uint8_t> descriptor;
  int data_mode_report = -1;  // feature report id carrying DataMode, -1 if none
};

// The udev rule that gives the logged-in user access to a vendor's tablets, with where to put it.
std::string udev_rule_hint(uint16_t vendor_id);

// Finds pen tablets. Succeeds with an empty list where there is no USB at all (containers).
tl::expected<std::vector<UsbPenInfo>, std::string> probe_usb_pens();

struct UsbPenOptions {
  bool custom_mode = true;  // switch Wacom devices into DataMode 2 where offered
  // Called on the USB thread with every raw input report (for recording); must not throw.
  std::function<void(const UsbPenInfo& device, const std::vector<uint8_t>& report, uint64_t time_us)> raw_report;
};

class UsbPenSource final : public PenSource {
 public:
  // Opens every usable pen tablet and keeps watching for new ones. Zero devices is success.
  static tl::expected<std::unique_ptr<UsbPenSource>, std::string> open(const UsbPenOptions& options = {});
  ~UsbPenSource() override;
  [[nodiscard]] std::string name() const override;
  std::size_t poll(std::vector<PenEvent>& out) override;
  [[nodiscard]] std::size_t device_count() const;
  [[nodiscard]] std::vector<std::string> problems() const;  // devices found but not usable, and why

  struct Impl;

 private:
  explicit UsbPenSource(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

// Monotonic clock in microseconds (the time base of all pen events).
uint64_t monotonic_us();

}  // namespace tapeline::input
