// libFuzzer target: HID report descriptors, pen decoding and hid-recorder text on arbitrary bytes.
// First byte: 0 = descriptor + reports, 1 = recording text.
#include "tapeline/input/hid_descriptor.hpp"
#include "tapeline/input/hid_recording.hpp"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  std::span<const uint8_t> rest(data + 1, size - 1);
  if (data[0] & 1) {
    auto r = tapeline::input::parse_hid_recording(std::string(rest.begin(), rest.end()));
    if (!r) return 0;
    auto d = tapeline::input::parse_hid_descriptor(r->descriptor);
    if (!d) return 0;
    for (const auto& l : tapeline::input::pen_layouts(*d))
      for (const auto& e : r->events) (void)tapeline::input::decode_pen_report(l, e.bytes);
    return 0;
  }
  // The first half is a descriptor, the rest a stream of reports decoded with every pen layout.
  const size_t cut = rest.size() / 2;
  auto d = tapeline::input::parse_hid_descriptor(rest.first(cut));
  if (!d) return 0;
  for (const auto& layout : tapeline::input::pen_layouts(*d)) {
    auto s = tapeline::input::decode_pen_report(layout, rest.subspan(cut));
    if (s && (s->x < 0 || s->x > 1 || s->pressure < 0 || s->pressure > 1)) __builtin_trap();
  }
  return 0;
}
