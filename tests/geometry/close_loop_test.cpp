// Tests of close_loop.hpp: crossings trimmed, gaps extended, bridged and moved, any order and direction, exact
// areas, and the errors that name curves.
#include "tapeline/geometry/sketch/close_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

using namespace tapeline::geometry;

namespace {

constexpr double kPi = std::numbers::pi;
// Exact joins keep exact geometry: areas to rounding, mm².
constexpr double kAreaMm2 = 1e-6;

PlanarCurve line(glm::dvec2 a, glm::dvec2 b) { return polyline_curve(std::vector<glm::dvec2>{a, b}, false); }
PlanarCurve arc(glm::dvec2 c, double r, double start, double sweep, bool closed = false) {
  PlanarCurve out;
  out.pieces.push_back(CurvePiece::arc_of(c, r, start, sweep));
  out.closed = closed;
  return out;
}
LoopCurve exact(PlanarCurve c, std::string name) { return {.curve = std::move(c), .exact = true, .name = name}; }

void expect_closed_chain(const PlanarCurve& c) {
  ASSERT_TRUE(c.closed);
  for (std::size_t i = 0; i < c.pieces.size(); ++i)
    EXPECT_EQ(c.pieces[i].b, c.pieces[(i + 1) % c.pieces.size()].a) << "piece " << i;
}

}  // namespace

// Fig. 6: a rectangle's four sides drawn short of the corners (gaps) and past them (crossings), shuffled and
// reversed at random: always the exact 120 x 80 rectangle.
TEST(CloseLoop, RectangleFromSidesInAnyOrderAndDirection) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> end(-6.0, 6.0);  // + overshoot (crossing), - short (gap)
  for (int trial = 0; trial < 200; ++trial) {
    const double e[8] = {end(rng), end(rng), end(rng), end(rng), end(rng), end(rng), end(rng), end(rng)};
    std::vector<LoopCurve> sides{
        exact(line({-e[0], 0}, {120 + e[1], 0}), "curve 1"), exact(line({120, -e[2]}, {120, 80 + e[3]}), "curve 2"),
        exact(line({120 + e[4], 80}, {-e[5], 80}), "curve 3"), exact(line({0, 80 + e[6]}, {0, -e[7]}), "curve 4")};
    std::shuffle(sides.begin(), sides.end(), rng);
    for (auto& s : sides)
      if (rng() % 2) s.curve = s.curve.reversed();
    const auto loop = close_loop(sides);
    ASSERT_TRUE(loop) << loop.error();
    EXPECT_NEAR(loop->area_mm2, 120.0 * 80.0, kAreaMm2) << "trial " << trial;
    expect_closed_chain(loop->curve);
    for (const auto& j : loop->junctions)
      EXPECT_TRUE(j.kind == JunctionKind::trimmed || j.kind == JunctionKind::extended ||
                  j.kind == JunctionKind::touching)
          << to_string(j.kind);
    for (const auto& p : loop->curve.pieces) EXPECT_FALSE(p.arc);
  }
}

// A slot: two parallel lines and two half circles (offsets of a centre line), with gaps the arcs close along
// their circles.
TEST(CloseLoop, ArcsExtendAlongTheirCircles) {
  const double r = 20.0;
  std::vector<LoopCurve> parts{exact(line({0, -r}, {100, -r}), "bottom"), exact(line({100, r}, {0, r}), "top"),
                               exact(arc({100, 0}, r, -kPi / 2 + 0.1, kPi - 0.2), "right"),
                               exact(arc({0, 0}, r, kPi / 2 + 0.15, kPi - 0.3), "left")};
  const auto loop = close_loop(parts);
  ASSERT_TRUE(loop) << loop.error();
  EXPECT_NEAR(loop->area_mm2, 100.0 * 2 * r + kPi * r * r, kAreaMm2);
  expect_closed_chain(loop->curve);
}

// Antiparallel ends side by side (no common point of their lines): a tangent biarc, here a half circle; an end
// in line with the next curve's carrier is extended along it instead.
TEST(CloseLoop, ParallelEndsAreBridged) {
  std::vector<LoopCurve> parts{exact(line({0, 0}, {100, 0}), "a"), exact(line({100, 8}, {0, 8}), "c"),
                               exact(line({0, 8}, {0, 0}), "d")};
  const auto loop = close_loop(parts);
  ASSERT_TRUE(loop) << loop.error();
  int bridged = 0;
  for (const auto& j : loop->junctions) bridged += j.kind == JunctionKind::bridged;
  EXPECT_EQ(bridged, 1);
  EXPECT_NEAR(loop->area_mm2, 800.0 + kPi * 16.0 / 2.0, kAreaMm2);
  expect_closed_chain(loop->curve);
  // A line 4 mm short of a half circle's end, on its tangent: extended to it.
  std::vector<LoopCurve> slot{exact(line({0, 0}, {100, 0}), "a"), exact(arc({100, 30}, 30, -kPi / 2, kPi), "b"),
                              exact(line({96, 60}, {0, 60}), "c"), exact(line({0, 60}, {0, 0}), "d")};
  const auto s2 = close_loop(slot);
  ASSERT_TRUE(s2) << s2.error();
  EXPECT_NEAR(s2->area_mm2, 6000.0 + kPi * 900.0 / 2.0, kAreaMm2);
}

// A T: one curve runs 12 mm past the corner, the next stops 0.5 mm short of it (a stroke ended just before the
// curve it meets, as on fandisk's step face: the arc's offset ran past the top's). The short end is extended along
// itself onto the other, which is trimmed there: the exact triangle. Before, the ends were 12 mm apart (over the
// gap tolerance) and the loop did not close. Also an arc stopping short, and with the ends swapped.
TEST(CloseLoop, AnEndShortOfACurveRunningPastItIsExtendedOntoIt) {
  for (const bool reversed : {false, true}) {
    std::vector<LoopCurve> parts{exact(line({100, 80}, {100, -12}), "x"), exact(line({99.5, 0}, {0, 0}), "y"),
                                 exact(line({0, 0}, {100, 80}), "z")};
    if (reversed)  // y runs past, x stops short
      parts = {exact(line({100, 80}, {100, 0.5}), "x"), exact(line({112, 0}, {0, 0}), "y"),
               exact(line({0, 0}, {100, 80}), "z")};
    const auto loop = close_loop(parts);
    ASSERT_TRUE(loop) << loop.error();
    int extended = 0;
    for (const auto& j : loop->junctions)
      if (j.kind == JunctionKind::extended) {
        ++extended;
        EXPECT_NEAR(j.added_mm, 0.5, 1e-9);
        EXPECT_NEAR(j.trimmed_mm, 12.0, 1e-9);
        EXPECT_LE(glm::length(j.point - glm::dvec2(100, 0)), 1e-9);
      }
    EXPECT_EQ(extended, 1) << (reversed ? "reversed" : "");
    EXPECT_NEAR(loop->area_mm2, 4000.0, kAreaMm2);
    expect_closed_chain(loop->curve);
  }
  // An arc stopping 0.5 mm (along its circle) short of a line that runs past it: extended along its circle.
  const double r = 50.0, short_by = 0.5 / r;
  std::vector<LoopCurve> slot{exact(line({-60, 0}, {60, 0}), "base"),
                              exact(arc({0, 0}, r, 0.0, kPi - short_by), "dome")};
  const auto s = close_loop(slot);
  ASSERT_TRUE(s) << s.error();
  EXPECT_NEAR(s->area_mm2, kPi * r * r / 2.0, kAreaMm2);
  expect_closed_chain(s->curve);
}

// Free-form curves are rotated and scaled onto their neighbours' ends (Eqn. 3.4); exact neighbours stay put.
TEST(CloseLoop, FreeFormEndsMoveOntoExactOnes) {
  std::vector<glm::dvec2> wave;
  for (int i = 0; i <= 100; ++i) wave.push_back({100.0 - i, 60.0 + 5.0 * std::sin(i * kPi / 25.0) + 0.03 * i});
  std::vector<LoopCurve> parts{exact(line({0, 0}, {100, 0}), "a"),
                               exact(line({100, 0}, {100, 60}), "b"),
                               {.curve = polyline_curve(wave, false), .exact = false, .name = "c"},
                               exact(line({0, 62}, {0, 0}), "d")};
  const auto loop = close_loop(parts);
  ASSERT_TRUE(loop) << loop.error();
  int moved = 0;
  for (const auto& j : loop->junctions) moved += j.kind == JunctionKind::moved;
  EXPECT_EQ(moved, 1);  // only the free-form's end at (0, 63) moved onto (0, 62)
  expect_closed_chain(loop->curve);
  // The exact sides are unchanged: the loop still runs through (0, 0), (100, 0), (100, 60), (0, 62).
  for (const glm::dvec2 q : {glm::dvec2(0, 0), glm::dvec2(100, 0), glm::dvec2(100, 60), glm::dvec2(0, 62)})
    EXPECT_LE(loop->curve.closest(q).distance, 1e-9);
}

TEST(CloseLoop, OneCurve) {
  const PlanarCurve circle = arc({0, 0}, 10, 0, 2 * kPi, true);
  const auto a = close_loop(std::vector<LoopCurve>{exact(circle, "circle")});
  ASSERT_TRUE(a);
  EXPECT_NEAR(a->area_mm2, kPi * 100, kAreaMm2);
  // An open arc whose ends almost meet: extended along its circle into the whole circle.
  const PlanarCurve open = arc({0, 0}, 10, 0.1, 2 * kPi - 0.3);
  const auto b = close_loop(std::vector<LoopCurve>{exact(open, "arc")});
  ASSERT_TRUE(b) << b.error();
  EXPECT_NEAR(b->area_mm2, kPi * 100, 1e-6);
}

TEST(CloseLoop, ErrorsNameTheCurves) {
  // A 12.5 mm gap.
  std::vector<LoopCurve> gap{exact(line({0, 0}, {100, 0}), "curve 1"), exact(line({100, 0}, {100, 60}), "curve 2"),
                             exact(line({100, 60}, {0, 60}), "curve 3"), exact(line({0, 47.5}, {0, 0}), "curve 4")};
  const auto g = close_loop(gap);
  ASSERT_FALSE(g);
  EXPECT_NE(g.error().find("gap of 12.5 mm between curve 3's end and curve 4's start"), std::string::npos) << g.error();
  // A curve far from the rest.
  auto extra = gap;
  extra[3] = exact(line({0, 60}, {0, 0}), "curve 4");
  extra.push_back(exact(line({300, 300}, {400, 300}), "curve 5"));
  const auto d = close_loop(extra);
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().find("curve 5 dangles"), std::string::npos) << d.error();
  // A figure eight: closes, but crosses itself.
  std::vector<LoopCurve> eight{exact(line({0, 0}, {100, 60}), "curve 1"), exact(line({100, 60}, {100, 0}), "curve 2"),
                               exact(line({100, 0}, {0, 60}), "curve 3"), exact(line({0, 60}, {0, 0}), "curve 4")};
  const auto e = close_loop(eight);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().find("crosses itself at (50.0, 30.0)"), std::string::npos) << e.error();
  EXPECT_FALSE(close_loop(std::vector<LoopCurve>{}));
  EXPECT_FALSE(close_loop(std::vector<LoopCurve>{exact(PlanarCurve{}, "empty")}));
}

TEST(CloseLoop, SignedAreaOfArcs) {
  const PlanarCurve ccw = arc({3, 4}, 10, 0.5, 2 * kPi, true);
  EXPECT_NEAR(signed_area(ccw), kPi * 100, 1e-9);
  EXPECT_NEAR(signed_area(ccw.reversed()), -kPi * 100, 1e-9);
}
