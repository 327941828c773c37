// The small interface every pen source implements (USB tablets, the mouse, replayed recordings), in the
// shape of a Dear ImGui backend: the UI polls it once a frame; polling never blocks.
#pragma once

#include "tapeline/input/pen_events.hpp"

#include <string>
#include <vector>

namespace tapeline::input {

class PenSource {
 public:
  virtual ~PenSource() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  // Appends everything that arrived since the last call to `out`; returns how many events.
  virtual std::size_t poll(std::vector<PenEvent>& out) = 0;
};

}  // namespace tapeline::input
