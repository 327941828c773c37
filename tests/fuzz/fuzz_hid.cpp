// libFuzzer target: HID report descriptors, pen decoding and hid-recorder text on arbitrary bytes.
// First byte: bit 0: 0 = descriptor + reports, 1 = recording text; both then also go through PenStream (the
// path live devices and replays share) and the protocol IV/V packet decoder.
#include "tapeline/input/hid_descriptor.hpp"
#include "tapeline/input/hid_recording.hpp"
#include "tapeline/input/pen_stream.hpp"
#include "tapeline/input/wacom_protocol4.hpp"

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
    if (auto stream = tapeline::input::PenStream::from_descriptor(
            r->descriptor, 1, {.vendor_id = r->vendor_id, .product_id = r->product_id})) {
      tapeline::input::PenEventQueue q(256);
      std::vector<tapeline::input::PenEvent> out;
      for (const auto& e : r->events) {
        stream->feed(e.bytes, e.time_us, q);
        q.drain(out);
      }
      stream->end_of_device(0, q);
      q.drain(out);
      // Proximity brackets are balanced: every in has its out once the device is gone.
      int depth = 0;
      for (const auto& e : out) {
        if (e.kind == tapeline::input::PenEventKind::proximity_in) ++depth;
        if (e.kind == tapeline::input::PenEventKind::proximity_out) --depth;
        if (depth < 0 || depth > 1) __builtin_trap();
      }
      if (depth != 0) __builtin_trap();
    }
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
  tapeline::input::Protocol4State st;
  const auto model = *tapeline::input::protocol4_model(0x00cc);
  for (size_t at = cut; at + 10 <= rest.size(); at += 10) {
    auto s = tapeline::input::decode_protocol4(model, rest.subspan(at, 10), st, at);
    if (s && (s->x < 0 || s->x > 1 || s->pressure < 0 || s->pressure > 1)) __builtin_trap();
  }
  return 0;
}
