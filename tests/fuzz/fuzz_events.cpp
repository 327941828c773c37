// libFuzzer target: the replay's events reader. Whatever it accepts is in time order, names known commands with
// values of the right kind, and pen events with exactly one position.
#include "tapeline/app/events.hpp"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto events = tapeline::app::parse_events(text, "<fuzz>", {.max_events = 10'000});
  if (!events) {
    if (events.error().rfind("<fuzz>:", 0) != 0) __builtin_trap();  // every error names the file and line
    return 0;
  }
  double last = -1e308;
  for (const auto& e : *events) {
    if (!(e.t_ms >= last)) __builtin_trap();
    last = e.t_ms;
    if (const auto* c = std::get_if<tapeline::app::CommandInput>(&e.event))
      if (!tapeline::app::check_command(*c)) __builtin_trap();
    if (const auto* p = std::get_if<tapeline::app::PenInput>(&e.event))
      if (int(p->uv_mm.has_value()) + int(p->px.has_value()) + int(p->tablet.has_value()) != 1 || p->pressure < 0.0 ||
          p->pressure > 1.0)
        __builtin_trap();
  }
  return 0;
}
