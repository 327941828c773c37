// libFuzzer target: the session reader. Whatever it accepts must write back to text that reads back to the same
// document (bit for bit) and the same text.
#include "tapeline/app/session_io.hpp"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto doc = tapeline::app::parse_session(text, "<fuzz>", {.max_strokes = 64, .max_total_samples = 20'000});
  if (!doc) {
    if (doc.error().rfind("<fuzz>: ", 0) != 0) __builtin_trap();  // every error names the file
    return 0;
  }
  const std::string once = tapeline::app::session_to_json(*doc);
  auto again = tapeline::app::parse_session(once, "<again>");
  if (!again || !(*again == *doc)) __builtin_trap();
  if (tapeline::app::session_to_json(*again) != once) __builtin_trap();
  return 0;
}
