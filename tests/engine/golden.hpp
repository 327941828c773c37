// Golden-image comparison for render tests.
// Set TAPELINE_BLESS=1 to (re)write the goldens from the current renders instead of comparing.
// On a mismatch the test writes <name>.actual.png, <name>.expected.png and <name>.diff.png into
// <build>/test-output/golden/.
#pragma once

#include "tapeline/engine/renderer.hpp"

#include <string>

namespace tapeline::test {

struct GoldenTolerance {
  int max_channel_diff = 0;           // a pixel differs when any channel differs by more than this (0..255)
  double max_differing_fraction = 0;  // fraction of pixels allowed to differ
};

struct GoldenResult {
  bool ok = false;
  std::string message;
};

GoldenResult compare_golden(const engine::Image& actual, const std::string& name, const GoldenTolerance& tol);

}  // namespace tapeline::test
