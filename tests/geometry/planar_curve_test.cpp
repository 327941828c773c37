// Tests of planar_curve.hpp: exact pieces and chains, and exact offsets (every point at the distance from the
// curve, no self-intersections), on made-up curves and on the bundled panel's ground-truth feature curves.
#include "tapeline/geometry/sketch/planar_curve.hpp"

#include "stroke_corpus.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <set>

using namespace tapeline::geometry;

namespace {

constexpr double kPi = std::numbers::pi;
// The bound on an offset's distance error, mm (the construction is exact to rounding: ~1e-12).
constexpr double kExactMm = 1e-3;
// Samples along an offset for the self-crossing checks, mm.
constexpr double kSampleMm = 0.25;

double cross2(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }

// Segments of a polyline bucketed in square cells (the checks below stay near linear on long curves).
struct SegmentBuckets {
  double cell;
  std::map<std::pair<int64_t, int64_t>, std::vector<std::size_t>> cells;
  void add(std::size_t i, glm::dvec2 lo, glm::dvec2 hi) {
    for (auto x = int64_t(std::floor(lo.x / cell)); x <= int64_t(std::floor(hi.x / cell)); ++x)
      for (auto y = int64_t(std::floor(lo.y / cell)); y <= int64_t(std::floor(hi.y / cell)); ++y)
        cells[{x, y}].push_back(i);
  }
};

// Proper crossings of a sampled polyline with itself (segments not sharing an end).
int self_crossings(const std::vector<glm::dvec2>& p, bool closed) {
  const std::size_t n = p.size(), segs = closed ? n : n - 1;
  SegmentBuckets b{.cell = 2.0, .cells = {}};
  for (std::size_t i = 0; i < segs; ++i) b.add(i, glm::min(p[i], p[(i + 1) % n]), glm::max(p[i], p[(i + 1) % n]));
  std::set<std::pair<std::size_t, std::size_t>> crossing;
  for (const auto& [key, list] : b.cells)
    for (std::size_t u = 0; u < list.size(); ++u)
      for (std::size_t v = u + 1; v < list.size(); ++v) {
        const std::size_t i = std::min(list[u], list[v]), j = std::max(list[u], list[v]);
        if (j == i + 1 || (closed && i == 0 && j == segs - 1)) continue;
        const glm::dvec2 a = p[i], bb = p[(i + 1) % n], c = p[j], d = p[(j + 1) % n];
        const double d1 = cross2(bb - a, c - a), d2 = cross2(bb - a, d - a), d3 = cross2(d - c, a - c),
                     d4 = cross2(d - c, bb - c);
        if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
          crossing.insert({i, j});
      }
  return int(crossing.size());
}

// Largest |distance to target - |d|| over each offset piece's ends and interior quarter points, mm.
double distance_error(const std::vector<PlanarCurve>& offsets, const PlanarCurve& target, double d) {
  const double r = std::abs(d) + 1.0;
  SegmentBuckets b{.cell = r, .cells = {}};
  for (std::size_t i = 0; i < target.pieces.size(); ++i) {
    const auto [lo, hi] = target.pieces[i].bounds();
    b.add(i, lo, hi);
  }
  double worst = 0.0;
  for (const auto& c : offsets)
    for (const auto& piece : c.pieces)
      for (int k = 0; k <= 4; ++k) {
        const glm::dvec2 q = piece.point(piece.length() * k / 4.0);
        double best = std::numeric_limits<double>::infinity();
        for (auto x = int64_t(std::floor((q.x - r) / r)); x <= int64_t(std::floor((q.x + r) / r)); ++x)
          for (auto y = int64_t(std::floor((q.y - r) / r)); y <= int64_t(std::floor((q.y + r) / r)); ++y) {
            const auto it = b.cells.find({x, y});
            if (it == b.cells.end()) continue;
            for (auto i : it->second) best = std::min(best, target.pieces[i].closest(q).distance);
          }
        worst = std::max(worst, std::abs(best - std::abs(d)));
      }
  return worst;
}

PlanarCurve circle_polyline(glm::dvec2 c, double r, int n) {
  std::vector<glm::dvec2> p;
  for (int k = 0; k < n; ++k) p.push_back(c + r * glm::dvec2(std::cos(2 * kPi * k / n), std::sin(2 * kPi * k / n)));
  return polyline_curve(p, true);
}

// A real stroke's samples as a polyline curve, mm.
PlanarCurve stroke_curve(const tapeline::test::CorpusStroke& cs) {
  std::vector<glm::dvec2> pts;
  for (const auto& smp : cs.stroke.samples) pts.push_back(smp.position);
  return polyline_curve(pts, false);
}

// The distances listed for the stroke whose path ends with a key of `cases` (null: not listed).
const std::vector<double>* listed(const std::map<std::string, std::vector<double>>& cases, const std::string& path) {
  for (const auto& [suffix, distances] : cases)
    if (path.size() >= suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0)
      return &distances;
  return nullptr;
}

}  // namespace

TEST(PlanarCurve, PiecesMeasureAndProject) {
  const CurvePiece l = CurvePiece::line({0, 0}, {3, 4});
  EXPECT_DOUBLE_EQ(l.length(), 5.0);
  EXPECT_NEAR(glm::length(l.point(2.5) - glm::dvec2(1.5, 2.0)), 0.0, 1e-12);
  const auto c = l.closest({4, 0});
  EXPECT_NEAR(c.distance, 3.2, 1e-12);
  const CurvePiece a = CurvePiece::arc_of({0, 0}, 10.0, 0.0, kPi / 2);  // counter-clockwise quarter
  EXPECT_NEAR(a.length(), 5 * kPi, 1e-12);
  EXPECT_NEAR(glm::length(a.b - glm::dvec2(0, 10)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(a.tangent(0.0) - glm::dvec2(0, 1)), 0.0, 1e-12);
  EXPECT_NEAR(a.closest({20, 20}).distance, 20 * std::sqrt(2.0) - 10, 1e-12);
  EXPECT_NEAR(a.closest({0, -5}).distance, glm::length(glm::dvec2(10, 5)), 1e-12);  // off the arc: its end
  const CurvePiece r = a.reversed();
  EXPECT_EQ(r.a, a.b);
  EXPECT_EQ(r.b, a.a);
  EXPECT_NEAR(glm::length(r.point(r.length() / 3) - a.point(2 * a.length() / 3)), 0.0, 1e-12);
  const CurvePiece part = a.part(a.length() / 4, a.length() / 2);
  EXPECT_NEAR(part.length(), a.length() / 4, 1e-12);
}

TEST(PlanarCurve, ChainsTrimSampleAndTellTheSide) {
  const std::vector<glm::dvec2> pts{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  const PlanarCurve open = polyline_curve(pts, false), loop = polyline_curve(pts, true);
  EXPECT_DOUBLE_EQ(open.length(), 30.0);
  EXPECT_DOUBLE_EQ(loop.length(), 40.0);
  EXPECT_EQ(loop.closest({5, 1}).side, 1);  // inside a counter-clockwise square: left
  EXPECT_EQ(loop.closest({5, -1}).side, -1);
  const PlanarCurve t = loop.trimmed(35.0, 45.0);  // wraps past the start
  EXPECT_NEAR(t.length(), 10.0, 1e-12);
  EXPECT_NEAR(glm::length(t.pieces.front().a - glm::dvec2(0, 5)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(t.pieces.back().b - glm::dvec2(5, 0)), 0.0, 1e-12);
  const auto s = open.sample(1.0);
  EXPECT_EQ(s.size(), 31u);
  EXPECT_EQ(s.back(), glm::dvec2(0, 10));
  EXPECT_EQ(polyline_curve(std::vector<glm::dvec2>{{1, 1}, {1, 1}}, false).pieces.size(), 0u);
}

TEST(PlanarCurve, OffsetsOfLinesAndArcsStayLinesAndConcentricArcs) {
  PlanarCurve c{.pieces = {CurvePiece::line({0, 0}, {50, 0}), CurvePiece::arc_of({50, 20}, 20.0, -kPi / 2, kPi / 2)},
                .closed = false};
  for (const double d : {5.0, -5.0, 15.0, -19.0}) {
    const auto o = offset_curve(c, d);
    ASSERT_TRUE(o) << o.error();
    ASSERT_EQ(o->size(), 1u) << "d " << d;
    const auto& p = o->front().pieces;
    ASSERT_EQ(p.size(), 2u) << "d " << d;  // a smooth join: no extra piece
    EXPECT_FALSE(p[0].arc);
    EXPECT_NEAR(p[0].a.y, d, 1e-12);
    EXPECT_NEAR(p[0].b.y, d, 1e-12);
    EXPECT_TRUE(p[1].arc);
    EXPECT_EQ(p[1].center, glm::dvec2(50, 20));
    EXPECT_NEAR(p[1].radius, 20.0 - d, 1e-12);
  }
  // Past the arc's centre on the inside the arc is gone and what is left of the line stays exact.
  const auto inner = offset_curve(c, 25.0);
  ASSERT_TRUE(inner);
  EXPECT_LE(distance_error(*inner, c, 25.0), kExactMm);
}

TEST(PlanarCurve, OffsetRoundsConvexCornersAndTrimsConcaveOnes) {
  // An L: offset outwards gets a quarter circle about the corner, inwards the two sides meet at the corner of
  // the inner L.
  const PlanarCurve l = polyline_curve(std::vector<glm::dvec2>{{0, 0}, {40, 0}, {40, 40}}, false);
  const auto out = offset_curve(l, -6.0);  // right of the direction: outside the turn
  ASSERT_TRUE(out && out->size() == 1u);
  ASSERT_EQ(out->front().pieces.size(), 3u);
  EXPECT_TRUE(out->front().pieces[1].arc);
  EXPECT_EQ(out->front().pieces[1].center, glm::dvec2(40, 0));
  EXPECT_NEAR(std::abs(out->front().pieces[1].sweep), kPi / 2, 1e-12);
  const auto in = offset_curve(l, 6.0);
  ASSERT_TRUE(in && in->size() == 1u);
  ASSERT_EQ(in->front().pieces.size(), 2u);
  EXPECT_NEAR(glm::length(in->front().pieces[0].b - glm::dvec2(34, 6)), 0.0, 1e-9);
  EXPECT_EQ(in->front().pieces[0].b, in->front().pieces[1].a);
  for (const auto* o : {&*out, &*in}) {
    EXPECT_LE(distance_error(*o, l, 6.0), kExactMm);
    EXPECT_EQ(self_crossings(o->front().sample(kSampleMm), false), 0);
  }
}

TEST(PlanarCurve, OffsetInsideACircleShrinksAndVanishes) {
  const PlanarCurve circle = circle_polyline({0, 0}, 30.0, 720);
  for (const double d : {2.0, 10.0, 29.0}) {
    const auto o = offset_curve(circle, d);  // counter-clockwise: left is inside
    ASSERT_TRUE(o);
    ASSERT_EQ(o->size(), 1u) << "d " << d;
    EXPECT_TRUE(o->front().closed);
    EXPECT_LE(distance_error(*o, circle, d), kExactMm);
    EXPECT_EQ(self_crossings(o->front().sample(kSampleMm), true), 0);
  }
  const auto outside = offset_curve(circle, -12.0);
  ASSERT_TRUE(outside && outside->size() == 1u);
  EXPECT_TRUE(outside->front().closed);
  EXPECT_NEAR(outside->front().length(), 2 * kPi * 42.0, 0.01);  // round joins: an exact circle of 720 arcs
  const auto gone = offset_curve(circle, 31.0);
  ASSERT_TRUE(gone);
  EXPECT_TRUE(gone->empty());
}

TEST(PlanarCurve, OffsetOfAZigZagWithShortTightSegments) {
  // 1 mm segments turning by 60-120 degrees: the raw offset loops at every concave corner.
  std::vector<glm::dvec2> p;
  for (int k = 0; k <= 80; ++k) p.push_back({0.5 * k, (k % 2) ? 0.8 : 0.0});
  const PlanarCurve zig = polyline_curve(p, false);
  for (const double d : {0.3, 2.0, 15.0, -0.3, -2.0, -15.0}) {
    const auto o = offset_curve(zig, d);
    ASSERT_TRUE(o) << o.error();
    ASSERT_FALSE(o->empty()) << "d " << d;
    EXPECT_LE(distance_error(*o, zig, d), kExactMm) << "d " << d;
    for (const auto& c : *o) EXPECT_EQ(self_crossings(c.sample(kSampleMm), false), 0) << "d " << d;
  }
}

// The bundled panel's ground-truth feature curves on the driver's plane (x right, y up): every offset from
// 0.5 to 30 mm on both sides is exact and simple, towards the inside of the rounded corners too.
TEST(PlanarCurve, OffsetsOfTheBundledPanelsFeatureCurves) {
  std::ifstream in(std::filesystem::path(tapeline::test::kSourceDir) / "assets/panel/ground_truth.json");
  ASSERT_TRUE(in);
  const auto j = nlohmann::json::parse(in);
  int checked = 0;
  for (const auto& c : j["curves"]) {
    const std::string source = c["source"];
    if (source != "cluster_hood:outer_start" && source != "centre_stack:inner_end" && source != "base:crease") continue;
    std::vector<glm::dvec2> uv;
    for (const auto& q : c["points"]) uv.push_back({q[0].get<double>(), q[1].get<double>()});
    const PlanarCurve target = polyline_curve(uv, c["closed"].get<bool>());
    for (const double d : {0.5, 3.0, 15.0, 30.0, -0.5, -3.0, -15.0, -30.0}) {
      const auto o = offset_curve(target, d);
      ASSERT_TRUE(o) << o.error();
      ASSERT_FALSE(o->empty()) << source << " d " << d;
      EXPECT_LE(distance_error(*o, target, d), kExactMm) << source << " d " << d;
      for (const auto& oc : *o) {
        const auto s = oc.sample(1.0);
        EXPECT_EQ(self_crossings(s, oc.closed), 0) << source << " d " << d;
      }
      if (target.closed) {
        EXPECT_EQ(o->size(), 1u) << source << " d " << d;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 24);
}

// Random simple curves with tight turns and short segments, at random distances on both sides: closed star
// polygons (radii 5-40 mm at sorted random angles: sharp concave and convex corners) and open x-monotone
// polylines (steps 0.5-5 mm, turns up to ~80 degrees). Every offset is exact, its chains continuous and simple
// (the construction is generic; this is the check that it is; chaining parts in the curve's order instead of by
// their end points left loops around narrow notches open, 4 of these 80 crossed themselves).
TEST(PlanarCurve, OffsetsOfRandomSimpleCurvesAreExactAndSimple) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0), dist(0.2, 20.0);
  int checked = 0;
  for (int k = 0; k < 40; ++k) {
    std::vector<glm::dvec2> p;
    const bool closed = k % 2 == 0;
    const int n = 20 + 4 * k;
    if (closed) {
      std::vector<double> angles;
      for (int i = 0; i < n; ++i) angles.push_back(2 * kPi * unit(rng));
      std::sort(angles.begin(), angles.end());
      for (const double a : angles) p.push_back((5.0 + 35.0 * unit(rng)) * glm::dvec2(std::cos(a), std::sin(a)));
    } else {
      glm::dvec2 q(0.0);
      for (int i = 0; i <= n; ++i) {
        p.push_back(q);
        const double dx = 0.5 + 4.5 * unit(rng);
        q += glm::dvec2(dx, (unit(rng) - 0.5) * 10.0 * dx);
      }
    }
    const PlanarCurve c = polyline_curve(p, closed);
    ASSERT_EQ(self_crossings(c.sample(1e3), closed), 0) << "curve " << k;  // (samples: the polyline's vertices)
    for (const double sign : {1.0, -1.0}) {
      const double d = sign * dist(rng);
      const auto o = offset_curve(c, d);
      ASSERT_TRUE(o) << o.error();
      EXPECT_LE(distance_error(*o, c, d), kExactMm) << "curve " << k << " d " << d;
      for (const auto& oc : *o) {
        EXPECT_EQ(self_crossings(oc.sample(kSampleMm), oc.closed), 0) << "curve " << k << " d " << d;
        for (std::size_t i = 0; i + 1 < oc.pieces.size(); ++i)
          EXPECT_LE(glm::length(oc.pieces[i].b - oc.pieces[i + 1].a), 1e-6) << "curve " << k << " d " << d;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 80);
}

// Offsets of real hand-drawn strokes ($1 every tenth, Quick, Draw! 20 per class: wobbly, with tight hooks and
// near-duplicate points): exact everywhere, continuous, simple where the stroke is.
TEST(PlanarCurve, OffsetsOfRealStrokes) {
  const std::filesystem::path root = std::filesystem::path(tapeline::test::kSharedDataDir) / "strokes";
  auto corpus = tapeline::test::load_dollar1(root, [](const std::string&) { return true; });
  ASSERT_FALSE(corpus.empty()) << "no $1 strokes under " << root;
  std::vector<tapeline::test::CorpusStroke> picked;
  for (std::size_t i = 0; i < corpus.size(); i += 10) picked.push_back(corpus[i]);
  std::map<std::string, int> per_class;
  for (auto& c :
       tapeline::test::load_quickdraw(root, {"line", "circle", "square", "triangle", "squiggle", "hurricane"}))
    if (per_class[c.cls]++ < 20) picked.push_back(std::move(c));
  int offsets = 0, simple_strokes = 0;
  double worst = 0.0;
  for (const auto& cs : picked) {
    const PlanarCurve c = stroke_curve(cs);
    if (c.pieces.empty()) continue;
    const bool simple = self_crossings(c.sample(1e3), false) == 0;  // (samples: the polyline's own vertices)
    simple_strokes += simple;
    for (const double d : {1.0, -1.0, 5.0, -5.0, 15.0, -15.0}) {
      const auto o = offset_curve(c, d);
      ASSERT_TRUE(o) << cs.path << ": " << o.error();
      const double err = distance_error(*o, c, d);
      worst = std::max(worst, err);
      EXPECT_LE(err, kExactMm) << cs.path << " d " << d;
      for (const auto& oc : *o) {
        if (simple) {
          EXPECT_EQ(self_crossings(oc.sample(kSampleMm), oc.closed), 0) << cs.path << " d " << d;
        }
        for (std::size_t i = 0; i + 1 < oc.pieces.size(); ++i)
          EXPECT_LE(glm::length(oc.pieces[i].b - oc.pieces[i + 1].a), 1e-6) << cs.path << " d " << d;
      }
      ++offsets;
    }
  }
  std::printf("real strokes: %zu strokes (%d not crossing themselves), %d offsets, worst distance error %.2e mm\n",
              picked.size(), simple_strokes, offsets, worst);
  EXPECT_GE(offsets, 6 * 300);
}

// $1 strokes with integer pixel coordinates: exactly collinear pieces and repeated vertices make boundary pieces of
// the neighbourhood lie on one line or circle with a raw piece. Before the crossings knew that (their end points
// cut the raw piece), these offsets kept parts inside the neighbourhood (up to 12.8 mm off); on the whole $1 set
// at 12 distances that was 55 of 31,896 offsets, then 4 (OffsetsCutWhereTheNeighbourhoodsPiecesMeet), now none.
// Each of these strokes and distances failed.
TEST(PlanarCurve, OffsetsWhereBoundaryPiecesShareALineOrCircle) {
  const std::filesystem::path root = std::filesystem::path(tapeline::test::kSharedDataDir) / "strokes";
  const std::map<std::string, std::vector<double>> failed{
      {"s05/medium/left_curly_brace05.xml", {0.5, 1.0, 2.5, 15.0}},
      {"s06/medium/left_sq_bracket07.xml", {-1.0, -5.0, -15.0, -40.0}},
      {"s04/fast/caret06.xml", {1.0, 2.5}},
      {"s10/fast/circle04.xml", {-1.0, -2.5, -40.0}}};
  int checked = 0;
  for (const auto& cs : tapeline::test::load_dollar1(root, [](const std::string&) { return true; })) {
    const auto* distances = listed(failed, cs.path);
    if (!distances) continue;
    const PlanarCurve c = stroke_curve(cs);
    for (const double d : *distances) {
      const auto o = offset_curve(c, d);
      ASSERT_TRUE(o) << cs.path << ": " << o.error();
      EXPECT_LE(distance_error(*o, c, d), kExactMm) << cs.path << " d " << d;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 13) << "the strokes were not all found under " << root;
}

// Straight runs become one segment; bends, turn-backs and the ends stay; nothing moves by more than the tolerance.
TEST(PlanarCurve, DropCollinearPointsKeepsTheShape) {
  std::vector<glm::dvec2> pts;
  for (int i = 0; i <= 100; ++i) pts.push_back({0.1 * i, 0.0});  // a straight run, 0.1 mm apart
  for (int i = 1; i <= 90; ++i)                                  // a quarter circle of radius 5 up to (15, 5)
    pts.push_back({10.0 + 5.0 * std::sin(i * kPi / 180.0), 5.0 - 5.0 * std::cos(i * kPi / 180.0)});
  pts.push_back({15.0, 7.0});  // on along the arc's end tangent ...
  pts.push_back({15.0, 9.0});
  pts.push_back({15.0, 6.0});  // ... and back along it: a turn-back is kept
  const auto kept = drop_collinear_points(pts, 1e-9);
  ASSERT_GE(kept.size(), 2u);
  EXPECT_EQ(kept.front(), pts.front());
  EXPECT_EQ(kept.back(), pts.back());
  EXPECT_EQ(kept[1], glm::dvec2(10.0, 0.0)) << "the straight run is one segment";
  // (0, 0), (10, 0), the 90 arc points (each bends the polyline far more than 1e-9 mm), the turn-back, the end.
  EXPECT_EQ(kept.size(), 2u + 90u + 2u);
  EXPECT_NE(std::find(kept.begin(), kept.end(), glm::dvec2(15.0, 9.0)), kept.end()) << "the turn-back";
  EXPECT_EQ(std::find(kept.begin(), kept.end(), glm::dvec2(15.0, 7.0)), kept.end()) << "on the line to the turn-back";
  // Within the tolerance both ways: every dropped point lies on the kept polyline.
  const PlanarCurve simplified = polyline_curve(kept, false), original = polyline_curve(pts, false);
  for (const auto& q : pts) EXPECT_LE(simplified.closest(q).distance, 1e-9);
  for (const auto& q : kept) EXPECT_LE(original.closest(q).distance, 1e-12);
  EXPECT_NEAR(simplified.length(), original.length(), 1e-9);
  EXPECT_EQ(drop_collinear_points(std::vector<glm::dvec2>{{0, 0}, {1, 1}}, 1e-9).size(), 2u);
}

TEST(PlanarCurve, OffsetRefusesBadInput) {
  EXPECT_FALSE(offset_curve(PlanarCurve{}, 1.0));
  const PlanarCurve l = polyline_curve(std::vector<glm::dvec2>{{0, 0}, {1, 0}}, false);
  EXPECT_FALSE(offset_curve(l, std::nan("")));
  const auto zero = offset_curve(l, 0.0);
  ASSERT_TRUE(zero && zero->size() == 1u);
  EXPECT_EQ(zero->front().pieces.size(), 1u);
}

// The whole real corpus ($1 and every Quick, Draw! stroke) at twelve distances, for hunting failures:
// TAPELINE_FULL_STROKE_CORPUS=1 ./geometry_tests --gtest_filter='*WholeCorpus*' (half a minute; the tests above run
// every tenth $1 stroke and 20 Quick, Draw! strokes per class at six distances).
TEST(PlanarCurve, OffsetsOfTheWholeCorpus) {
  if (!std::getenv("TAPELINE_FULL_STROKE_CORPUS")) GTEST_SKIP() << "set TAPELINE_FULL_STROKE_CORPUS=1";
  const std::filesystem::path root = std::filesystem::path(tapeline::test::kSharedDataDir) / "strokes";
  auto corpus = tapeline::test::load_dollar1(root, [](const std::string&) { return true; });
  for (auto& c :
       tapeline::test::load_quickdraw(root, {"circle", "diamond", "donut", "hexagon", "hurricane", "lightning", "line",
                                             "moon", "octagon", "rainbow", "square", "squiggle", "triangle", "zigzag"}))
    corpus.push_back(std::move(c));
  int offsets = 0, failures = 0;
  for (const auto& cs : corpus) {
    const PlanarCurve c = stroke_curve(cs);
    if (c.pieces.empty()) continue;
    const bool simple = self_crossings(c.sample(1e3), false) == 0;
    for (const double d : {0.5, -0.5, 1.0, -1.0, 2.5, -2.5, 5.0, -5.0, 15.0, -15.0, 40.0, -40.0}) {
      const auto o = offset_curve(c, d);
      ++offsets;
      if (!o) {
        ++failures;
        std::printf("FAIL %s d %g: %s\n", cs.path.c_str(), d, o.error().c_str());
        continue;
      }
      const double err = distance_error(*o, c, d);
      int crossings = 0;
      if (simple)
        for (const auto& oc : *o) crossings += self_crossings(oc.sample(kSampleMm), oc.closed);
      if (err > kExactMm || crossings > 0) {
        ++failures;
        std::printf("FAIL %s d %g: distance error %.3g mm, %d self-crossings\n", cs.path.c_str(), d, err, crossings);
      }
    }
  }
  std::printf("whole corpus: %d offsets, %d failures\n", offsets, failures);
  EXPECT_EQ(failures, 0);
}

// Where the raw offset runs on the circle about a piece's end (a stroke through its own start or a vertex it passed
// before: the round join there) it meets that piece's parallel where the parallel meets the circle, a tangency whose
// double root rounding lost: the join went on inside the neighbourhood (0.55 and 4.7 mm off on the $1 triangle,
// 0.01-0.02 mm on the brace) or crossed the offset's other parts (Quick, Draw!). Found by OffsetsOfTheWholeCorpus; each
// of these strokes and distances failed before a boundary piece's end on the raw offset cut it.
TEST(PlanarCurve, OffsetsCutWhereTheNeighbourhoodsPiecesMeet) {
  const std::filesystem::path root = std::filesystem::path(tapeline::test::kSharedDataDir) / "strokes";
  const std::map<std::string, std::vector<double>> failed{{"s02/fast/triangle09.xml", {-1.0, -40.0}},
                                                          {"s10/fast/left_curly_brace10.xml", {-0.5, -1.0}},
                                                          {"diamond.ndjson:6", {2.5, 5.0, 15.0}},
                                                          {"triangle.ndjson:48", {-15.0}}};
  auto corpus = tapeline::test::load_dollar1(root, [](const std::string&) { return true; });
  for (auto& c : tapeline::test::load_quickdraw(root, {"diamond", "triangle"})) corpus.push_back(std::move(c));
  int checked = 0;
  for (const auto& cs : corpus) {
    const auto* distances = listed(failed, cs.path);
    if (!distances) continue;
    const PlanarCurve c = stroke_curve(cs);
    const bool simple = self_crossings(c.sample(1e3), false) == 0;  // (the brace crosses itself)
    for (const double d : *distances) {
      const auto o = offset_curve(c, d);
      ASSERT_TRUE(o) << cs.path << ": " << o.error();
      EXPECT_LE(distance_error(*o, c, d), kExactMm) << cs.path << " d " << d;
      if (simple) {
        for (const auto& oc : *o) {
          EXPECT_EQ(self_crossings(oc.sample(kSampleMm), oc.closed), 0) << cs.path << " d " << d;
        }
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 8);
}
