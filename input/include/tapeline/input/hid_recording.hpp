// hid-tools' hid-recorder text format: "#" comments, "R: <len> <hex>" report descriptor, "N: <name>",
// "I: <bus> <vid> <pid>" (hex), "E: <sec>.<usec> <len> <hex>" one input report a line.
#pragma once

#include <tl/expected.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tapeline::input {

struct HidRecording {
  std::string name;
  uint16_t bus = 0, vendor_id = 0, product_id = 0;
  std::vector<uint8_t> descriptor;
  struct Event {
    uint64_t time_us = 0;
    std::vector<uint8_t> bytes;  // byte 0 = report ID when the descriptor uses IDs
  };
  std::vector<Event> events;
};

// Errors name the file and line.
tl::expected<HidRecording, std::string> parse_hid_recording(const std::string& text,
                                                            const std::string& name = "<recording>");
tl::expected<HidRecording, std::string> read_hid_recording(const std::string& path);
std::string format_hid_recording(const HidRecording& recording);

// A descriptor from a file: raw bytes (.bin), hex text ("05 0d 09 02 ..."), or a .hid recording.
tl::expected<std::vector<uint8_t>, std::string> read_descriptor_file(const std::string& path);

}  // namespace tapeline::input
