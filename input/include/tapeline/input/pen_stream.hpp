// The one decoding path every pen source goes through — live USB devices and replayed recordings alike:
// raw input reports (bytes + monotonic time) in, PenEvents out (samples, proximity in/out).
//
// Supports: HID pens described by their report descriptor (any vendor; the Wacom vendor page mapped),
// Wacom protocol IV/V fixed packets (devices without a usable descriptor, see wacom_protocol4.hpp), the
// UC-Logic/Huion-class quirk of reports with no in-range bit (in range = any report arrived within
// `proximity_timeout_us`), UC-Logic tablets with in-range inverted (in_range_inverted_quirk), unplug (end_of_device
// ends an open stroke with proximity_out). Does not support: touch and pad (express key) reports — they are ignored,
// not misread as pen data.
#pragma once

#include "tapeline/input/hid_descriptor.hpp"
#include "tapeline/input/pen_events.hpp"
#include "tapeline/input/wacom_protocol4.hpp"

#include <tl/expected.hpp>

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tapeline::input {

struct PenStreamOptions {
  uint64_t proximity_timeout_us = 50'000;  // no in-range usage: out of range after this long without reports
  uint16_t vendor_id = 0, product_id = 0;  // for the device quirk table (in_range_inverted_quirk)
};

// UC-Logic tablets that report in-range inverted against their descriptor (the kernel's hid-uclogic
// patches these): the Yiynova MVP20U+RH (5543:004d). Others are detected on the fly: a tip down while
// "not in range" cannot happen, so the first such report flips the stream's reading of in-range.
bool in_range_inverted_quirk(uint16_t vendor_id, uint16_t product_id);

class PenStream {
 public:
  // From a HID report descriptor. Error: no pen report in it (e.g. a tablet in a vendor mode).
  static tl::expected<PenStream, std::string> from_descriptor(std::span<const uint8_t> descriptor, uint32_t device,
                                                              const PenStreamOptions& options = {});
  // For a protocol IV/V Wacom device (fixed packets, no usable descriptor).
  static PenStream from_protocol4(const Protocol4Model& model, uint32_t device, const PenStreamOptions& options = {});

  // Decodes one report and pushes what it means. Reports that are not pen reports are counted and ignored.
  void feed(std::span<const uint8_t> report, uint64_t time_us, PenEventQueue& queue);
  // The device went away (or the stream stops): an open stroke ends cleanly.
  void end_of_device(uint64_t time_us, PenEventQueue& queue);

  [[nodiscard]] uint64_t decoded() const { return m_decoded; }
  [[nodiscard]] uint64_t ignored() const { return m_ignored; }
  [[nodiscard]] const std::vector<PenLayout>& layouts() const { return m_layouts; }
  [[nodiscard]] bool in_range_inverted() const { return m_invert_in_range; }
  [[nodiscard]] double width_mm() const;  // drawing area, 0 when unknown
  [[nodiscard]] double height_mm() const;

 private:
  PenStream() = default;
  void emit(const PenSample& s, PenEventQueue& queue);
  std::vector<PenLayout> m_layouts;
  bool m_uses_ids = false;
  std::optional<Protocol4Model> m_protocol4;
  Protocol4State m_p4state;
  PenStreamOptions m_options;
  uint32_t m_device = 0;
  bool m_in_range = false;
  bool m_invert_in_range = false;
  bool m_has_in_range_usage = false;
  PenSample m_last;
  uint64_t m_decoded = 0, m_ignored = 0;
};

}  // namespace tapeline::input
