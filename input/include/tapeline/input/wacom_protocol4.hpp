// Wacom protocol IV/V fixed pen packets (Intuos4/5, Cintiq 21UX2/22HD/24HD/27QHD): devices whose HID
// descriptor does not describe the pen data. Layout as decoded by the Linux wacom driver
// (wacom_wac.c: wacom_intuos_inout / wacom_intuos_general / wacom_intuos_irq), report ID 2, 10 bytes:
//   byte 1 & 0xfc == 0xc0: proximity in, tool id and serial in bytes 2..8
//   byte 1 & 0xfe == 0x80: proximity out
//   byte 1 & 0xb8 == 0xa0: pen packet: X = b2<<9 | b3<<1 | (b9>>1)&1, Y = b4<<9 | b5<<1 | b9&1,
//     pressure = (b6<<2 | b7>>6) << 1 | b1&1 (11 bits), tilt x = ((b7<<1)&0x7e | b8>>7) - 64,
//     tilt y = (b8&0x7f) - 64 (about 1 degree a unit), barrel 1 = b1&2, barrel 2 = b1&4, distance = b9>>2
// Supports: pen and eraser tools (eraser from the tool id), serial numbers.
// Does not support: airbrush wheel, 4D mouse and lens cursor packets (ignored), touch.
// Not yet tested against a live device: none was available; the model table's maxima are the driver's.
#pragma once

#include "tapeline/input/hid_descriptor.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace tapeline::input {

struct Protocol4Model {
  uint16_t product_id = 0;
  const char* name = "";
  int64_t max_x = 0, max_y = 0;  // logical maxima (device units, 200 per mm)
  int64_t max_pressure = 2047;
  double width_mm = 0.0, height_mm = 0.0;  // active area (libwacom)
};

// The Wacom protocol IV/V model with this product id, if we know it.
std::optional<Protocol4Model> protocol4_model(uint16_t product_id);

struct Protocol4State {
  bool in_range = false;
  bool eraser = false;
  uint64_t serial = 0, tool_id = 0;
};

// Decodes one packet; nullopt for packets that carry no pen sample (proximity-out is a sample with
// in_range = false). Updates `state` (proximity, tool).
std::optional<PenSample> decode_protocol4(const Protocol4Model& model, std::span<const uint8_t> packet,
                                          Protocol4State& state, uint64_t time_us);

}  // namespace tapeline::input
