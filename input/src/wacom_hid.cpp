// libusb implementation of the pen tablet layer. Nothing here throws through libusb's C callbacks.
#include "tapeline/input/wacom_hid.hpp"

#include "tapeline/input/hid_descriptor.hpp"
#include "tapeline/input/pen_stream.hpp"
#include "tapeline/input/usb_devices.hpp"
#include "tapeline/input/wacom_protocol4.hpp"

#include <libusb.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>

namespace tapeline::input {

namespace {

constexpr uint32_t kDataModeUsage = 0xFF0D1002;  // Wacom vendor page: the device's reporting mode
constexpr uint8_t kDataModeCustom = 2;           // full-resolution custom mode (../shared/data/hid/README.md)
constexpr int kTransfers = 4;                    // interrupt transfers kept in flight per device
constexpr unsigned kControlTimeoutMs = 1000;
// bmRequestType values (USB 2.0 §9.3): device-to-host standard to interface; host-to-device class to interface.
constexpr uint8_t kRequestInInterface = 0x81;
constexpr uint8_t kRequestOutClassInterface = 0x21;
constexpr auto kRescanPeriod = std::chrono::seconds(1);  // without hotplug support

std::string hex4(uint16_t v) {
  char b[8];
  std::snprintf(b, sizeof b, "%04x", v);
  return b;
}

struct Candidate {
  int interface_number = -1;
  uint8_t endpoint = 0;
  uint16_t max_packet = 0;
  uint16_t report_length = 0;  // from the HID class descriptor
};

// The first HID interface with an interrupt IN endpoint.
Candidate find_hid_interface(libusb_device* dev) {
  Candidate c;
  libusb_config_descriptor* cfg = nullptr;
  if (libusb_get_active_config_descriptor(dev, &cfg) != 0 || !cfg) return c;
  for (int i = 0; i < cfg->bNumInterfaces && c.interface_number < 0; ++i) {
    const auto& itf = cfg->interface[i];
    if (itf.num_altsetting < 1) continue;
    const auto& alt = itf.altsetting[0];
    if (alt.bInterfaceClass != LIBUSB_CLASS_HID) continue;
    for (int e = 0; e < alt.bNumEndpoints; ++e) {
      const auto& ep = alt.endpoint[e];
      if ((ep.bmAttributes & 3) == LIBUSB_TRANSFER_TYPE_INTERRUPT && (ep.bEndpointAddress & LIBUSB_ENDPOINT_IN)) {
        c.interface_number = alt.bInterfaceNumber;
        c.endpoint = ep.bEndpointAddress;
        c.max_packet = ep.wMaxPacketSize;
        // HID class descriptor (0x21) in the interface's extra bytes: report descriptor length at 7..8.
        for (int k = 0; k + 9 <= alt.extra_length; k += alt.extra[k] ? alt.extra[k] : 1)
          if (alt.extra[k + 1] == 0x21 && alt.extra[k + 6] == 0x22)
            c.report_length = uint16_t(alt.extra[k + 7] | (alt.extra[k + 8] << 8));
        break;
      }
    }
  }
  libusb_free_config_descriptor(cfg);
  return c;
}

// Reads descriptor, decides mode and size. `h` is open.
void describe(libusb_device_handle* h, const Candidate& c, UsbPenInfo& info) {
  std::vector<uint8_t> d(c.report_length ? c.report_length : 4096);
  const int n =
      libusb_control_transfer(h, kRequestInInterface, LIBUSB_REQUEST_GET_DESCRIPTOR, uint16_t(LIBUSB_DT_REPORT << 8),
                              uint16_t(c.interface_number), d.data(), uint16_t(d.size()), kControlTimeoutMs);
  if (n > 0)
    d.resize(std::size_t(n));
  else
    d.clear();
  info.descriptor = d;
  if (auto parsed = parse_hid_descriptor(d)) {
    const auto layouts = pen_layouts(*parsed);
    if (!layouts.empty()) {
      info.mode = "hid";
      info.width_mm = layouts.front().width_mm();
      info.height_mm = layouts.front().height_mm();
    }
    for (const auto& r : parsed->reports)
      if (r.kind == ReportKind::feature)
        for (const auto& f : r.fields)
          if (f.raw_usage == kDataModeUsage) info.data_mode_report = r.id;
    if (info.vendor_id == kWacomVendorId && info.data_mode_report >= 0 && !layouts.empty())
      info.mode = "wacom custom mode (DataMode 2)";
  }
  if (info.mode.empty()) {
    if (auto m = protocol4_model(info.product_id); m && info.vendor_id == kWacomVendorId) {
      info.mode = "protocol IV/V fixed packets";
      info.width_mm = m->width_mm;
      info.height_mm = m->height_mm;
    } else {
      info.problem = "no pen collection in its HID report descriptor (a vendor mode, or not a pen tablet)";
    }
  }
}

UsbPenInfo basic_info(libusb_device* dev, const libusb_device_descriptor& desc) {
  UsbPenInfo info;
  info.vendor_id = desc.idVendor;
  info.product_id = desc.idProduct;
  info.bus = libusb_get_bus_number(dev);
  info.address = libusb_get_device_address(dev);
  info.name = hex4(desc.idVendor) + ":" + hex4(desc.idProduct);
  return info;
}

}  // namespace

std::string udev_rule_hint(uint16_t vendor_id) {
  return "add the udev rule  SUBSYSTEM==\"usb\", ATTRS{idVendor}==\"" + hex4(vendor_id) +
         "\", TAG+=\"uaccess\"  to /etc/udev/rules.d/60-tapeline-tablets.rules, then run "
         "'sudo udevadm control --reload && sudo udevadm trigger' and replug the tablet";
}

uint64_t monotonic_us() {
  return uint64_t(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
          .count());
}

// Enumerates candidates; `open_each` gets each usable device's info with its open handle (or nullptr).
template <typename F>
tl::expected<std::vector<UsbPenInfo>, std::string> enumerate(libusb_context* ctx, F&& open_each) {
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  if (n < 0) return tl::unexpected(std::string("libusb: cannot list devices: ") + libusb_error_name(int(n)));
  std::vector<UsbPenInfo> out;
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor desc{};
    if (libusb_get_device_descriptor(list[i], &desc) != 0) continue;
    const Candidate c = find_hid_interface(list[i]);
    const bool wacom = desc.idVendor == kWacomVendorId;
    if (c.interface_number < 0 && !wacom) continue;
    UsbPenInfo info = basic_info(list[i], desc);
    info.interface_number = c.interface_number;
    info.endpoint = c.endpoint;
    info.max_packet = c.max_packet;
    libusb_device_handle* h = nullptr;
    const int rc = libusb_open(list[i], &h);
    if (rc != 0) {
      if (!wacom) continue;  // other HID devices we may not open: not ours to report
      info.problem = rc == LIBUSB_ERROR_ACCESS ? "permission denied; " + udev_rule_hint(desc.idVendor)
                                               : std::string("cannot open: ") + libusb_error_name(rc);
      out.push_back(info);
      continue;
    }
    unsigned char name[128] = {};
    if (desc.iProduct && libusb_get_string_descriptor_ascii(h, desc.iProduct, name, sizeof name) > 0)
      info.name = reinterpret_cast<const char*>(name);
    if (c.interface_number < 0) {
      info.problem = "no HID interface with an interrupt endpoint";
    } else {
      describe(h, c, info);
    }
    if (!wacom && !info.problem.empty()) {  // a keyboard or mouse: not a pen
      libusb_close(h);
      continue;
    }
    out.push_back(info);
    open_each(list[i], h, out.back());  // takes ownership of h (may close it)
  }
  libusb_free_device_list(list, 1);
  return out;
}

tl::expected<std::vector<UsbPenInfo>, std::string> probe_usb_pens() {
  libusb_context* ctx = nullptr;
  if (int rc = libusb_init(&ctx); rc != 0) {
    // No USB subsystem at all (containers): nothing to find.
    if (rc == LIBUSB_ERROR_OTHER || rc == LIBUSB_ERROR_IO || rc == LIBUSB_ERROR_NOT_FOUND)
      return std::vector<UsbPenInfo>{};
    return tl::unexpected(std::string("libusb: init failed: ") + libusb_error_name(rc));
  }
  auto r = enumerate(ctx, [](libusb_device*, libusb_device_handle* h, UsbPenInfo&) { libusb_close(h); });
  libusb_exit(ctx);
  return r;
}

// ---- streaming -----------------------------------------------------------------------------------------

struct Device;

struct UsbPenSource::Impl {
  libusb_context* ctx = nullptr;
  UsbPenOptions options;
  PenEventQueue queue{1 << 14};
  std::thread thread;
  std::atomic<bool> stop{false}, rescan{false};
  mutable std::mutex mutex;  // guards devices/problems (names only; the USB thread owns the handles)
  std::vector<std::unique_ptr<Device>> devices;
  std::vector<std::string> problems;
  libusb_hotplug_callback_handle hotplug = 0;
  bool has_hotplug = false;
  uint32_t next_id = 1;
  void run();
  void scan();
  void close_device(Device& d);
};

struct Device {
  UsbPenSource::Impl* owner = nullptr;
  UsbPenInfo info;
  libusb_device* dev = nullptr;
  libusb_device_handle* handle = nullptr;
  uint32_t id = 0;
  std::optional<PenStream> stream;
  std::vector<libusb_transfer*> transfers;
  std::vector<std::vector<uint8_t>> buffers;
  std::atomic<int> in_flight{0};
  bool gone = false;
};

namespace {

void LIBUSB_CALL on_transfer(libusb_transfer* t) {
  auto* d = static_cast<Device*>(t->user_data);
  try {
    const uint64_t now = monotonic_us();
    if (t->status == LIBUSB_TRANSFER_COMPLETED && t->actual_length > 0) {
      const std::vector<uint8_t> report(t->buffer, t->buffer + t->actual_length);
      if (d->owner->options.raw_report) d->owner->options.raw_report(d->info, report, now);
      d->stream->feed(report, now, d->owner->queue);
    }
    if (t->status == LIBUSB_TRANSFER_NO_DEVICE || t->status == LIBUSB_TRANSFER_ERROR) d->gone = true;
    if (!d->gone && !d->owner->stop.load() && t->status != LIBUSB_TRANSFER_CANCELLED && libusb_submit_transfer(t) == 0)
      return;
  } catch (...) {
    d->gone = true;  // never let an exception cross into libusb
  }
  d->in_flight.fetch_sub(1);
}

int LIBUSB_CALL on_hotplug(libusb_context*, libusb_device*, libusb_hotplug_event, void* user) {
  static_cast<UsbPenSource::Impl*>(user)->rescan.store(true);
  return 0;  // stay registered
}

}  // namespace

void UsbPenSource::Impl::close_device(Device& d) {
  for (auto* t : d.transfers) libusb_cancel_transfer(t);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (d.in_flight.load() > 0 && std::chrono::steady_clock::now() < deadline) {
    timeval tv{0, 20'000};
    libusb_handle_events_timeout_completed(ctx, &tv, nullptr);
  }
  for (auto* t : d.transfers) libusb_free_transfer(t);
  d.transfers.clear();
  if (d.stream) d.stream->end_of_device(monotonic_us(), queue);
  queue.push({.kind = PenEventKind::device_removed, .device = d.id, .sample = {}});
  if (d.handle) {
    libusb_release_interface(d.handle, d.info.interface_number);  // auto-detach: the kernel driver returns
    libusb_close(d.handle);
  }
  if (d.dev) libusb_unref_device(d.dev);
  d.handle = nullptr;
  d.dev = nullptr;
}

void UsbPenSource::Impl::scan() {
  std::vector<std::string> new_problems;
  auto found = enumerate(ctx, [&](libusb_device* dev, libusb_device_handle* h, UsbPenInfo& info) {
    {
      std::lock_guard lock(mutex);
      for (const auto& d : devices)
        if (d->info.bus == info.bus && d->info.address == info.address) {
          libusb_close(h);  // already streaming
          return;
        }
    }
    if (!info.problem.empty()) {
      libusb_close(h);
      return;
    }
    auto d = std::make_unique<Device>();
    d->owner = this;
    d->info = info;
    d->handle = h;
    d->dev = libusb_ref_device(dev);
    d->id = next_id++;
    libusb_set_auto_detach_kernel_driver(h, 1);
    if (int rc = libusb_claim_interface(h, info.interface_number); rc != 0) {
      new_problems.push_back(info.name + ": cannot claim the pen interface (" + libusb_error_name(rc) + ")" +
                             (rc == LIBUSB_ERROR_ACCESS ? "; " + udev_rule_hint(info.vendor_id) : ""));
      libusb_close(h);
      libusb_unref_device(d->dev);
      return;
    }
    if (info.mode == "protocol IV/V fixed packets") {
      d->stream = PenStream::from_protocol4(*protocol4_model(info.product_id), d->id);
    } else {
      auto s = PenStream::from_descriptor(info.descriptor, d->id,
                                          {.vendor_id = info.vendor_id, .product_id = info.product_id});
      if (!s) {
        new_problems.push_back(info.name + ": " + s.error());
        libusb_release_interface(h, info.interface_number);
        libusb_close(h);
        libusb_unref_device(d->dev);
        return;
      }
      d->stream = std::move(*s);
    }
    if (options.custom_mode && info.data_mode_report >= 0) {
      uint8_t report[2] = {uint8_t(info.data_mode_report), kDataModeCustom};
      const int rc = libusb_control_transfer(h, kRequestOutClassInterface, 0x09 /* SET_REPORT */,
                                             uint16_t((3 << 8) | info.data_mode_report),
                                             uint16_t(info.interface_number), report, sizeof report, kControlTimeoutMs);
      if (rc < 0)
        new_problems.push_back(info.name + ": could not switch to custom mode (" + libusb_error_name(rc) + ")");
    }
    const std::size_t size = std::max<std::size_t>(info.max_packet, 64);
    for (int i = 0; i < kTransfers; ++i) {
      d->buffers.emplace_back(size);
      libusb_transfer* t = libusb_alloc_transfer(0);
      libusb_fill_interrupt_transfer(t, h, info.endpoint, d->buffers.back().data(), int(size), on_transfer, d.get(), 0);
      d->transfers.push_back(t);
    }
    for (auto* t : d->transfers)
      if (libusb_submit_transfer(t) == 0) d->in_flight.fetch_add(1);
    queue.push({.kind = PenEventKind::device_added, .device = d->id, .sample = {}});
    std::lock_guard lock(mutex);
    devices.push_back(std::move(d));
  });
  std::lock_guard lock(mutex);
  problems = std::move(new_problems);
  if (found)
    for (const auto& i : *found)
      if (!i.problem.empty()) problems.push_back(i.name + ": " + i.problem);
}

void UsbPenSource::Impl::run() {
  auto last_scan = std::chrono::steady_clock::now();
  while (!stop.load()) {
    timeval tv{0, 100'000};
    libusb_handle_events_timeout_completed(ctx, &tv, nullptr);
    // Unplugged devices: close them (ends their strokes).
    std::vector<std::unique_ptr<Device>> gone;
    {
      std::lock_guard lock(mutex);
      for (auto it = devices.begin(); it != devices.end();)
        if ((*it)->gone || (*it)->in_flight.load() == 0) {
          gone.push_back(std::move(*it));
          it = devices.erase(it);
        } else {
          ++it;
        }
    }
    for (auto& d : gone) close_device(*d);
    const auto now = std::chrono::steady_clock::now();
    if (rescan.exchange(false) || (!has_hotplug && now - last_scan > kRescanPeriod)) {
      scan();
      last_scan = now;
    }
  }
  std::vector<std::unique_ptr<Device>> all;
  {
    std::lock_guard lock(mutex);
    all.swap(devices);
  }
  for (auto& d : all) close_device(*d);
}

UsbPenSource::UsbPenSource(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}

tl::expected<std::unique_ptr<UsbPenSource>, std::string> UsbPenSource::open(const UsbPenOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  if (int rc = libusb_init(&impl->ctx); rc != 0) {
    if (rc == LIBUSB_ERROR_OTHER || rc == LIBUSB_ERROR_IO || rc == LIBUSB_ERROR_NOT_FOUND) {
      // No USB here: a source with no devices.
      impl->ctx = nullptr;
      return std::unique_ptr<UsbPenSource>(new UsbPenSource(std::move(impl)));
    }
    return tl::unexpected(std::string("libusb: init failed: ") + libusb_error_name(rc));
  }
  impl->scan();
  if (libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) {
    impl->has_hotplug = libusb_hotplug_register_callback(
                            impl->ctx, LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED | LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT,
                            LIBUSB_HOTPLUG_NO_FLAGS, LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY,
                            LIBUSB_HOTPLUG_MATCH_ANY, on_hotplug, impl.get(), &impl->hotplug) == 0;
  }
  Impl* p = impl.get();
  impl->thread = std::thread([p] { p->run(); });
  return std::unique_ptr<UsbPenSource>(new UsbPenSource(std::move(impl)));
}

UsbPenSource::~UsbPenSource() {
  if (!m_impl) return;
  m_impl->stop.store(true);
  if (m_impl->thread.joinable()) m_impl->thread.join();
  if (m_impl->ctx) {
    if (m_impl->has_hotplug) libusb_hotplug_deregister_callback(m_impl->ctx, m_impl->hotplug);
    libusb_exit(m_impl->ctx);
  }
}

std::string UsbPenSource::name() const { return "usb"; }

std::size_t UsbPenSource::poll(std::vector<PenEvent>& out) { return m_impl->queue.drain(out); }

std::size_t UsbPenSource::device_count() const {
  std::lock_guard lock(m_impl->mutex);
  return m_impl->devices.size();
}

std::vector<std::string> UsbPenSource::problems() const {
  std::lock_guard lock(m_impl->mutex);
  return m_impl->problems;
}

}  // namespace tapeline::input
