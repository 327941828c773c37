// HID report descriptors: the full short/long item grammar (main, global, local items; push/pop; report
// IDs; usage pages with extended 32-bit usages; usage ranges; arrays and variables; logical and physical
// ranges; unit and unit exponent; report size and count) turned into per-report field layouts, and the pen
// fields of the digitizer page found in them. The Wacom vendor page 0xFF0D is mapped onto the standard
// usages as the Linux driver does (0xFF0D00xx -> 0x000D00xx, 0xFF0D01xx -> 0x000100xx).
// Limits: at most kMaxHidFields fields and kMaxHidCollectionDepth nested collections (a descriptor that
// needs more is refused, so no input can make the parser allocate without bound).
#pragma once

#include <tl/expected.hpp>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tapeline::input {

inline constexpr size_t kMaxHidFields = 65536;
inline constexpr size_t kMaxHidCollectionDepth = 64;

enum class ReportKind : uint8_t { input, output, feature };

struct HidField {
  uint8_t report_id = 0;  // 0 when the descriptor uses no report IDs
  ReportKind kind = ReportKind::input;
  uint32_t usage = 0;       // page << 16 | id, after vendor-page mapping (0 for padding)
  uint32_t raw_usage = 0;   // as declared
  uint32_t usage_max = 0;   // arrays: last usage of the range (usage is the first)
  uint32_t bit_offset = 0;  // from the first bit after the report ID byte
  uint32_t bit_size = 0;
  int32_t logical_min = 0, logical_max = 0;
  int32_t physical_min = 0, physical_max = 0;  // equal to logical when the descriptor gives none
  uint32_t unit = 0;  // HID unit code (0x11: SI length, cm; 0x13: English length, inch; 0x14: degrees)
  int8_t unit_exponent = 0;
  bool constant = false, variable = false, relative = false;
  uint32_t application = 0;          // usage of the enclosing application collection
  uint32_t physical_collection = 0;  // usage of the innermost physical/logical collection, if any
};

struct HidReport {
  uint8_t id = 0;
  ReportKind kind = ReportKind::input;
  uint32_t bit_length = 0;  // payload bits, without the report ID byte
  std::vector<HidField> fields;
};

struct HidDescriptor {
  bool uses_report_ids = false;
  std::vector<HidReport> reports;
  [[nodiscard]] const HidReport* find(uint8_t id, ReportKind kind) const;
};

tl::expected<HidDescriptor, std::string> parse_hid_descriptor(std::span<const uint8_t> bytes);

// Standard usages the pen decoder looks for (after vendor mapping).
namespace usage {
inline constexpr uint32_t kX = 0x00010030, kY = 0x00010031;
inline constexpr uint32_t kDigitizer = 0x000D0001, kPen = 0x000D0002, kStylus = 0x000D0020;
inline constexpr uint32_t kTipPressure = 0x000D0030, kInRange = 0x000D0032, kInvert = 0x000D003C;
inline constexpr uint32_t kXTilt = 0x000D003D, kYTilt = 0x000D003E, kTipSwitch = 0x000D0042;
inline constexpr uint32_t kBarrelSwitch = 0x000D0044, kEraser = 0x000D0045, kSecondaryBarrel = 0x000D005A;
inline constexpr uint32_t kSerial = 0x000D005B, kToolType = 0x000D0077;  // transducer serial, Wacom tool type
}  // namespace usage

// Maps a Wacom vendor usage (page 0xFF0D) onto the standard one, as the Linux wacom driver does.
uint32_t map_vendor_usage(uint32_t usage);

// The pen fields of one input report. A report is a pen report when it has X, Y and a tip switch or tip
// pressure.
struct PenLayout {
  uint8_t report_id = 0;
  uint32_t report_bytes = 0;  // including the report ID byte when the descriptor uses IDs
  std::optional<HidField> x, y, pressure, tilt_x, tilt_y, tip, barrel1, barrel2, eraser, invert, in_range, serial,
      tool_type;
  // Drawing-area size from the physical ranges, mm (0 when the descriptor has no length unit).
  [[nodiscard]] double width_mm() const;
  [[nodiscard]] double height_mm() const;
};
std::vector<PenLayout> pen_layouts(const HidDescriptor& descriptor);

struct PenSample {
  uint64_t timestamp_us = 0;  // monotonic
  int64_t x_raw = 0, y_raw = 0;
  double x = 0.0, y = 0.0;  // normalised 0..1 over the logical range
  int64_t pressure_raw = 0;
  double pressure = 0.0;  // 0..1
  std::optional<double> tilt_x_deg, tilt_y_deg;
  bool in_range = false, tip = false, barrel1 = false, barrel2 = false, eraser = false, invert = false;
  std::optional<uint64_t> serial, tool_type;
};

// Decodes one input report (first byte = report ID when the descriptor uses IDs). Errors: wrong report ID
// or a report shorter than the layout.
tl::expected<PenSample, std::string> decode_pen_report(const PenLayout& layout, std::span<const uint8_t> report,
                                                       uint64_t timestamp_us = 0);

// Reads a field's value from a report payload (bits little-endian, sign-extended when logical_min < 0).
int64_t read_field(const HidField& field, std::span<const uint8_t> payload);

}  // namespace tapeline::input
