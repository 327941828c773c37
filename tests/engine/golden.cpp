#include "golden.hpp"

#include "test_paths.hpp"

#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace tapeline::test {
namespace fs = std::filesystem;

GoldenResult compare_golden(const engine::Image& actual, const std::string& name, const GoldenTolerance& tol) {
  const fs::path golden = fs::path(kSourceDir) / "tests" / "golden" / (name + ".png");
  const char* bless = std::getenv("TAPELINE_BLESS");
  if (bless && std::string(bless) == "1") {
    auto ok = engine::write_png(actual, golden.string());
    return {ok.has_value(), ok ? "blessed " + golden.string() : ok.error()};
  }
  auto expected = engine::read_png(golden.string());
  const fs::path out_dir = fs::path(kOutputDir) / "golden";
  fs::create_directories(out_dir);
  auto dump = [&](const engine::Image* exp, const engine::Image* diff) {
    (void)engine::write_png(actual, (out_dir / (name + ".actual.png")).string());
    if (exp) (void)engine::write_png(*exp, (out_dir / (name + ".expected.png")).string());
    if (diff) (void)engine::write_png(*diff, (out_dir / (name + ".diff.png")).string());
  };
  if (!expected) {
    dump(nullptr, nullptr);
    return {false, expected.error() + " (run with TAPELINE_BLESS=1 to create it)"};
  }
  if (expected->width != actual.width || expected->height != actual.height) {
    dump(&*expected, nullptr);
    return {false, "size " + std::to_string(actual.width) + "x" + std::to_string(actual.height) + " != golden " +
                       std::to_string(expected->width) + "x" + std::to_string(expected->height)};
  }
  engine::Image diff{actual.width, actual.height, std::vector<uint8_t>(actual.rgba.size(), 255)};
  size_t differing = 0;
  int worst = 0;
  const size_t n = size_t(actual.width) * actual.height;
  for (size_t i = 0; i < n; ++i) {
    int d = 0;
    for (int c = 0; c < 3; ++c)
      d = std::max(d, std::abs(int(actual.rgba[i * 4 + size_t(c)]) - int(expected->rgba[i * 4 + size_t(c)])));
    worst = std::max(worst, d);
    const uint8_t v = uint8_t(std::min(255, d * 8));
    diff.rgba[i * 4 + 0] = v;
    diff.rgba[i * 4 + 1] = uint8_t(d > tol.max_channel_diff ? 0 : v);
    diff.rgba[i * 4 + 2] = uint8_t(d > tol.max_channel_diff ? 0 : v);
    if (d > tol.max_channel_diff) ++differing;
  }
  const double fraction = double(differing) / double(n);
  std::ostringstream os;
  os << name << ": " << differing << " of " << n << " pixels (" << fraction * 100 << "%) differ by more than "
     << tol.max_channel_diff << " (allowed " << tol.max_differing_fraction * 100 << "%), worst channel difference "
     << worst;
  const bool ok = fraction <= tol.max_differing_fraction;
  if (!ok) {
    dump(&*expected, &diff);
    os << "; wrote actual/expected/diff PNGs to " << out_dir.string();
  }
  return {ok, os.str()};
}

}  // namespace tapeline::test
