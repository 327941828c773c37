#include "tapeline/input/glfw_mouse.hpp"

#include <GLFW/glfw3.h>

#include <algorithm>

namespace tapeline::input {

void GlfwMouseSource::set_window_size(int width, int height) {
  m_width = std::max(1, width);
  m_height = std::max(1, height);
}

void GlfwMouseSource::push_sample(uint64_t time_us) {
  m_state.timestamp_us = time_us;
  m_queue.push({.kind = PenEventKind::sample, .device = kDevice, .sample = m_state});
}

void GlfwMouseSource::cursor_moved(double x, double y, uint64_t time_us) {
  m_state.x_raw = int64_t(x);
  m_state.y_raw = int64_t(y);
  m_state.x = std::clamp(x / m_width, 0.0, 1.0);
  m_state.y = std::clamp(y / m_height, 0.0, 1.0);
  if (!m_inside) cursor_entered(true, time_us);
  push_sample(time_us);
}

void GlfwMouseSource::button(int b, int action, uint64_t time_us) {
  const bool down = action == GLFW_PRESS;
  if (b == GLFW_MOUSE_BUTTON_LEFT) {
    m_state.tip = down;
    m_state.pressure = down ? 1.0 : 0.0;
    m_state.pressure_raw = down ? 1 : 0;
  } else if (b == GLFW_MOUSE_BUTTON_RIGHT) {
    m_state.barrel1 = down;
  } else if (b == GLFW_MOUSE_BUTTON_MIDDLE) {
    m_state.barrel2 = down;
  } else {
    return;
  }
  push_sample(time_us);
}

void GlfwMouseSource::cursor_entered(bool entered, uint64_t time_us) {
  if (entered == m_inside) return;
  m_inside = entered;
  m_state.in_range = entered;
  m_state.timestamp_us = time_us;
  if (!entered) m_state.tip = false;
  m_queue.push({.kind = entered ? PenEventKind::proximity_in : PenEventKind::proximity_out,
                .device = kDevice,
                .sample = m_state});
}

std::size_t GlfwMouseSource::poll(std::vector<PenEvent>& out) { return m_queue.drain(out); }

}  // namespace tapeline::input
