#include "tapeline/input/wacom_protocol4.hpp"

#include <algorithm>
#include <array>

namespace tapeline::input {

namespace {

// Logical maxima from the Linux driver's feature table; active areas from libwacom
// (../shared/data/hid/derived/libwacom-pen-displays.tsv for the pen displays).
constexpr std::array<Protocol4Model, 11> kModels{{
    {0x00b8, "Wacom Intuos4 4x6", 31496, 19685, 2047, 157.5, 98.4},
    {0x00b9, "Wacom Intuos4 6x9", 44704, 27940, 2047, 223.5, 139.7},
    {0x00ba, "Wacom Intuos4 8x13", 65024, 40640, 2047, 325.1, 203.2},
    {0x00bb, "Wacom Intuos4 12x19", 97536, 60960, 2047, 487.7, 304.8},
    {0x0026, "Wacom Intuos5 touch S", 31496, 19685, 2047, 157.5, 98.4},
    {0x0027, "Wacom Intuos5 touch M", 44704, 27940, 2047, 223.5, 139.7},
    {0x0028, "Wacom Intuos5 touch L", 65024, 40640, 2047, 325.1, 203.2},
    {0x00cc, "Wacom Cintiq 21UX2", 87200, 65600, 2047, 432.0, 330.0},
    {0x00fa, "Wacom Cintiq 22HD", 95440, 53860, 2047, 483.0, 279.0},
    {0x00f4, "Wacom Cintiq 24HD", 104080, 65200, 2047, 533.0, 330.0},
    {0x032a, "Wacom Cintiq 27QHD", 120032, 67868, 2047, 610.0, 305.0},
}};

// Wacom tool ids: the eraser end of a pen has bit 3 set in the low nibble (0x80A, 0x82A, 0x85A, ...).
constexpr uint64_t kEraserBit = 0x008;

}  // namespace

std::optional<Protocol4Model> protocol4_model(uint16_t product_id) {
  for (const auto& m : kModels)
    if (m.product_id == product_id) return m;
  return std::nullopt;
}

std::optional<PenSample> decode_protocol4(const Protocol4Model& model, std::span<const uint8_t> d,
                                          Protocol4State& state, uint64_t time_us) {
  if (d.size() < 10 || d[0] != 2) return std::nullopt;
  PenSample s;
  s.timestamp_us = time_us;
  if ((d[1] & 0xfc) == 0xc0) {  // proximity in: tool id and serial
    state.in_range = true;
    state.serial = (uint64_t(d[3] & 0x0f) << 28) | (uint64_t(d[4]) << 20) | (uint64_t(d[5]) << 12) |
                   (uint64_t(d[6]) << 4) | (uint64_t(d[7]) >> 4);
    state.tool_id =
        (uint64_t(d[2]) << 4) | (uint64_t(d[3]) >> 4) | (uint64_t(d[7] & 0x0f) << 20) | (uint64_t(d[8] & 0xf0) << 12);
    state.eraser = (state.tool_id & kEraserBit) != 0;
    return std::nullopt;
  }
  if ((d[1] & 0xfe) == 0x80) {  // proximity out
    state.in_range = false;
    s.in_range = false;
    s.eraser = state.eraser;
    s.serial = state.serial;
    s.tool_type = state.tool_id;
    return s;
  }
  if ((d[1] & 0xb8) != 0xa0) return std::nullopt;  // airbrush wheel, mouse, lens: not a pen sample
  s.x_raw = (int64_t(d[2]) << 9) | (int64_t(d[3]) << 1) | ((d[9] >> 1) & 1);
  s.y_raw = (int64_t(d[4]) << 9) | (int64_t(d[5]) << 1) | (d[9] & 1);
  s.pressure_raw = ((((int64_t(d[6]) << 2) | (d[7] >> 6)) << 1) | (d[1] & 1));
  s.x = std::clamp(double(s.x_raw) / double(model.max_x), 0.0, 1.0);
  s.y = std::clamp(double(s.y_raw) / double(model.max_y), 0.0, 1.0);
  s.pressure = std::clamp(double(s.pressure_raw) / double(model.max_pressure), 0.0, 1.0);
  s.tilt_x_deg = double(int(((d[7] << 1) & 0x7e) | (d[8] >> 7)) - 64);
  s.tilt_y_deg = double(int(d[8] & 0x7f) - 64);
  s.barrel1 = (d[1] & 2) != 0;
  s.barrel2 = (d[1] & 4) != 0;
  constexpr int64_t kTouchThreshold = 10;  // the driver's: pressure above this is tip down
  s.tip = s.pressure_raw > kTouchThreshold;
  s.in_range = true;
  state.in_range = true;
  s.eraser = state.eraser;
  s.invert = state.eraser;
  s.serial = state.serial;
  s.tool_type = state.tool_id;
  return s;
}

}  // namespace tapeline::input
