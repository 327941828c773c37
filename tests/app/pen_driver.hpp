// A stylus for the app tests: moves the pen to a pixel (tip down or up) and builds the ImGui frame after it, 16 ms
// apart; taps a widget of the last frame by name (App::widget_rect).
#pragma once

#include "review/app.hpp"

#include <gtest/gtest.h>

#include <string>

namespace tapeline::app::test_support {

struct PenDriver {
  App& app;
  double t = 1e5;  // ms, the next event's time
  void at(glm::dvec2 px, bool tip) {
    PenInput p;
    p.px = px;
    p.tip = tip;
    app.pen(p, t);
    app.ui_frame(t);
    t += 16.0;
  }
  void tap(const std::string& widget) {
    auto rect = app.widget_rect(widget);
    ASSERT_TRUE(rect) << widget << " is not shown";
    const glm::dvec2 c = 0.5 * (rect->first + rect->second);
    at(c, false);
    at(c, true);
    at(c, false);
  }
};

}  // namespace tapeline::app::test_support
