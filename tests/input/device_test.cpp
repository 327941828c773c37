// Tests for display_mapping.hpp, glfw_mouse.hpp and wacom_hid.hpp (the latter without devices, as in CI).
#include "tapeline/input/display_mapping.hpp"
#include "tapeline/input/glfw_mouse.hpp"
#include "tapeline/input/wacom_hid.hpp"

#include "test_paths.hpp"

#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace tapeline::input {
namespace {

constexpr double kPx = 1e-9;  // exact arithmetic on pixel coordinates

TEST(DisplayMapping, KeepsAspectCentred) {
  DisplayMapping m{.target = {100, 50, 1920, 1080}, .tablet_width_mm = 400, .tablet_height_mm = 300};
  // 4:3 tablet on 16:9 screen: full height, pillarboxed.
  const auto a = m.map({0, 0}), b = m.map({1, 1});
  EXPECT_NEAR(b.y - a.y, 1080.0, kPx);
  EXPECT_NEAR(b.x - a.x, 1440.0, kPx);
  EXPECT_NEAR(a.x, 100 + 240.0, kPx);
  m.keep_aspect = false;
  EXPECT_NEAR(m.map({1, 1}).x, 100 + 1920.0, kPx);
}

TEST(DisplayMapping, FourTapCalibrationRecoversTheCorrection) {
  const std::array<double, 6> truth{1.01, 0.002, -3.5, -0.001, 0.995, 2.25};
  std::vector<CalibrationTap> taps;
  for (Point2 e : {Point2{50, 50}, Point2{1870, 50}, Point2{1870, 1030}, Point2{50, 1030}}) {
    // Find the measured point whose correction is e (invert the 2x2 part).
    const double det = truth[0] * truth[4] - truth[1] * truth[3];
    const double x = e.x - truth[2], y = e.y - truth[5];
    taps.push_back(
        {.expected = e, .measured = {(truth[4] * x - truth[1] * y) / det, (-truth[3] * x + truth[0] * y) / det}});
  }
  auto r = calibrate(taps);
  ASSERT_TRUE(r) << r.error();
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r->affine[std::size_t(i)], truth[std::size_t(i)], 1e-9) << i;
  EXPECT_LT(r->rms_px, 1e-6);
  EXPECT_FALSE(calibrate(std::span(taps).first(2)));
  std::vector<CalibrationTap> line{{{0, 0}, {0, 0}}, {{1, 1}, {1, 1}}, {{2, 2}, {2, 2}}, {{3, 3}, {3, 3}}};
  auto bad = calibrate(line);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("collinear"), std::string::npos);
}

TEST(DisplayMapping, ConfigRoundTripIsExactAndAtomic) {
  const auto path = (std::filesystem::path(tapeline::test::kOutputDir) / "pen_mapping.json").string();
  DisplayMapping m{.target = {0, 0, 2560, 1440},
                   .tablet_width_mm = 596.7,
                   .tablet_height_mm = 335.6,
                   .keep_aspect = true,
                   .calibration = {1.0 / 3.0, 0, 0.1, 0, 1, -0.7}};
  ASSERT_TRUE(write_mapping(m, path));
  auto back = read_mapping(path);
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->calibration, m.calibration);  // bit-exact doubles
  EXPECT_EQ(back->tablet_width_mm, m.tablet_width_mm);
  for (const auto& e : std::filesystem::directory_iterator(tapeline::test::kOutputDir))
    EXPECT_EQ(e.path().filename().string().find("pen_mapping.json.tmp"), std::string::npos);
  std::ofstream(path) << "{\"target\": {\"x\": 0}}";
  auto broken = read_mapping(path);
  ASSERT_FALSE(broken);
  EXPECT_EQ(broken.error().rfind(path, 0), 0u);
  EXPECT_FALSE(read_mapping(path + ".missing"));
}

TEST(GlfwMouse, MouseActsAsAPen) {
  GlfwMouseSource mouse;
  mouse.set_window_size(800, 600);
  mouse.cursor_moved(400, 150, 1);
  mouse.button(GLFW_MOUSE_BUTTON_LEFT, GLFW_PRESS, 2);
  mouse.cursor_moved(410, 160, 3);
  mouse.button(GLFW_MOUSE_BUTTON_RIGHT, GLFW_PRESS, 4);
  mouse.button(GLFW_MOUSE_BUTTON_LEFT, GLFW_RELEASE, 5);
  mouse.cursor_entered(false, 6);
  std::vector<PenEvent> ev;
  mouse.poll(ev);
  ASSERT_EQ(ev.size(), 7u);
  EXPECT_EQ(ev[0].kind, PenEventKind::proximity_in);
  EXPECT_NEAR(ev[1].sample.x, 0.5, 1e-12);
  EXPECT_NEAR(ev[1].sample.y, 0.25, 1e-12);
  EXPECT_FALSE(ev[1].sample.tip);
  EXPECT_TRUE(ev[2].sample.tip);
  EXPECT_EQ(ev[2].sample.pressure, 1.0);
  EXPECT_TRUE(ev[4].sample.barrel1);  // right button = stylus button
  EXPECT_FALSE(ev[5].sample.tip);
  EXPECT_EQ(ev[6].kind, PenEventKind::proximity_out);
  EXPECT_EQ(mouse.poll(ev), 0u);
}

// In CI there is no USB device at all: initialisation succeeds with zero devices, polling returns at once.
TEST(UsbPens, InitialisesWithoutDevices) {
  auto probed = probe_usb_pens();
  ASSERT_TRUE(probed) << probed.error();
  auto source = UsbPenSource::open();
  ASSERT_TRUE(source) << source.error();
  std::vector<PenEvent> ev;
  (*source)->poll(ev);
  if (probed->empty()) {
    EXPECT_EQ((*source)->device_count(), 0u);
    EXPECT_TRUE(ev.empty());
  }
  EXPECT_EQ((*source)->name(), "usb");
  EXPECT_NE(udev_rule_hint(0x056a).find("ATTRS{idVendor}==\"056a\""), std::string::npos);
}

}  // namespace
}  // namespace tapeline::input
