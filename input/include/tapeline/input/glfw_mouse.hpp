// The mouse as a pen: the fallback when no tablet is attached. The window's GLFW callbacks forward to
// it (it installs none itself, so the app keeps one set of callbacks): pressure 1.0 while the left button
// is down, the right button acts as the stylus barrel button (beautify / cycle), in range while the cursor
// is over the window. GLFW 3.3 (Debian 12) reports no tablet pressure or tilt, so there is none here.
#pragma once

#include "tapeline/input/pen_source.hpp"

namespace tapeline::input {

class GlfwMouseSource final : public PenSource {
 public:
  // Window size in pixels, for the normalised coordinates.
  void set_window_size(int width, int height);
  // From glfwSetCursorPosCallback / glfwSetMouseButtonCallback / glfwSetCursorEnterCallback (GLFW codes).
  void cursor_moved(double x, double y, uint64_t time_us);
  void button(int glfw_button, int glfw_action, uint64_t time_us);
  void cursor_entered(bool entered, uint64_t time_us);
  [[nodiscard]] std::string name() const override { return "mouse"; }
  std::size_t poll(std::vector<PenEvent>& out) override;

 private:
  void push_sample(uint64_t time_us);
  PenEventQueue m_queue{4096};
  PenSample m_state;
  int m_width = 1, m_height = 1;
  bool m_inside = false;
  static constexpr uint32_t kDevice = 0;
};

}  // namespace tapeline::input
