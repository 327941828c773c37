// Tests of offset_candidates.hpp: synthetic strokes with a hand's slow drift and wobble drawn beside the bundled
// panel's ground-truth feature curves at known offsets, both sides, both directions; set_offset; bad input.
#include "tapeline/geometry/sketch/offset_candidates.hpp"
#include "tapeline/geometry/sketch/sketch.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <random>

using namespace tapeline::geometry;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;
// The bounds: the measured distance within 0.2 mm of the stroke's own mean distance; an overlap within
// 0.01 mm (Hausdorff) of the feature.
constexpr double kMeasuredMm = 0.2;
constexpr double kOverlapMm = 0.01;
// A hand's error beside a guide (cf. the real strokes of ../shared/data/strokes: slow drift and wobble, not
// white noise): a drift of 0.6 mm over ~90 mm and a wobble of 0.15 mm over ~9 mm, across the stroke.
constexpr double kDriftMm = 0.6, kDriftWavelengthMm = 90.0, kWobbleMm = 0.15, kWobbleWavelengthMm = 9.0;
// Strokes are this long, mm (a designer's stroke beside a feature on a 27-inch pen display).
constexpr double kStrokeMm = 120.0;

struct Target {
  std::string source;
  PlanarCurve curve;
};

std::vector<Target> bundled_targets() {
  std::ifstream in(fs::path(tapeline::test::kSourceDir) / "assets/panel/ground_truth.json");
  const auto j = nlohmann::json::parse(in);
  std::vector<Target> out;
  for (const auto& c : j["curves"]) {
    if (c["type"] == "outline") continue;
    std::vector<glm::dvec2> uv;
    for (const auto& q : c["points"]) uv.push_back({q[0].get<double>(), q[1].get<double>()});
    out.push_back({c["source"], polyline_curve(uv, c["closed"].get<bool>())});
  }
  return out;
}

// A hand-drawn stroke beside target t: the exact offset at `d` (signed, left +) from beside arc length s0 for
// kStrokeMm, drifting and wobbling across it, sampled every 1 mm, drawn along or against the target. Empty where
// the offset there is shorter than a stroke (inside a tight rounded corner).
std::vector<glm::dvec2> hand_stroke(const PlanarCurve& t, const std::vector<PlanarCurve>& offset, double d, double s0,
                                    bool against, std::mt19937& rng) {
  std::uniform_real_distribution<double> phase(0.0, 2 * kPi);
  const double p1 = phase(rng), p2 = phase(rng);
  const auto* chains = &offset;
  if (chains->empty()) return {};
  const glm::dvec2 tan0 = t.tangent(s0), start = t.point(s0) + d * glm::dvec2(-tan0.y, tan0.x);
  const PlanarCurve* best = nullptr;
  for (const auto& c : *chains)
    if (!best || c.closest(start).distance < best->closest(start).distance) best = &c;
  const double from = best->closest(start).s;
  if (!best->closed && from + kStrokeMm > best->length()) return {};
  std::vector<glm::dvec2> out;
  for (double s = 0.0; s <= kStrokeMm; s += 1.0) {
    const glm::dvec2 tan = best->tangent(from + s), n(-tan.y, tan.x);
    const double wiggle = kDriftMm * std::sin(2 * kPi * s / kDriftWavelengthMm + p1) +
                          kWobbleMm * std::sin(2 * kPi * s / kWobbleWavelengthMm + p2);
    out.push_back(best->point(from + s) + wiggle * n);
  }
  if (against) std::reverse(out.begin(), out.end());
  return out;
}

// Mean distance of the stroke's points to t, or infinity where a point has none within kNearMm (no offset of
// t at up to 30 mm can be nearer than its own feature then).
constexpr double kNearMm = 45.0;
double mean_distance(const std::vector<glm::dvec2>& stroke, const PlanarCurveIndex& index) {
  double sum = 0.0;
  for (const auto& p : stroke) {
    const auto c = index.closest(p, kNearMm);
    if (!c) return std::numeric_limits<double>::infinity();
    sum += c->distance;
  }
  return sum / double(stroke.size());
}

// One reading of a stroke, as the sweep below compares them: which target, overlap or which side, the measured
// distance, the geometry.
struct Reading {
  std::size_t target = 0;
  bool overlap = false;
  int side = 0;
  double mean_mm = 0.0;
  PlanarCurve curve;
  std::vector<std::size_t> also;  // other targets whose offset is this same curve
};
using Reader = std::function<std::vector<Reading>(const std::vector<glm::dvec2>&)>;

struct Band {
  int strokes = 0, top1 = 0, top3 = 0, own_top3 = 0, nearest = 0, nearest_top1 = 0, nearest_top3 = 0,
      as_alternative = 0;
  double worst_measured = 0.0, worst_overlap = 0.0;
};

// Every target, offsets 0.3-30 mm, both sides and directions, read by `read`: per band, how often the intended
// reading (right curve, right side) comes first and among the first three, its measured distance against the
// stroke's own mean, the overlaps' Hausdorff distance.
std::map<double, Band> sweep(const std::vector<Target>& targets, const Reader& read, std::size_t stride) {
  std::vector<PlanarCurve> curves;
  for (const auto& t : targets) curves.push_back(t.curve);
  std::vector<PlanarCurveIndex> indices;
  for (const auto& c : curves) indices.emplace_back(c, 20.0);
  std::mt19937 rng(7);
  std::map<double, Band> bands;
  for (std::size_t ti = 0; ti < targets.size(); ti += stride) {
    const PlanarCurve& t = targets[ti].curve;
    const double len = t.length();
    for (const double d : {0.3, 0.7, 2.0, 5.0, 10.0, 15.0, 20.0, 30.0})
      for (const int side : {1, -1}) {
        const auto offset = offset_curve(t, side * d);
        EXPECT_TRUE(offset);
        if (!offset) continue;
        for (const bool against : {false, true}) {
          const double s0 = std::fmod(97.0 * double(ti) + 13.0 * d, std::max(1.0, len - kStrokeMm - 1.0));
          const auto stroke = hand_stroke(t, *offset, side * d, s0, against, rng);
          if (stroke.empty()) continue;
          const auto list = read(stroke);
          Band& b = bands[d];
          ++b.strokes;
          // Is the intended target the nearest to this stroke?
          const double own_mm = mean_distance(stroke, indices[ti]);
          bool nearest = true;
          for (std::size_t k = 0; k < curves.size(); ++k)
            if (k != ti && mean_distance(stroke, indices[k]) < own_mm) nearest = false;
          b.nearest += nearest;
          const bool overlap = d < 1.0;
          auto intended = [&](const Reading& c) {
            return c.target == ti && (overlap ? c.overlap : (!c.overlap && c.side == side));
          };
          // The same curve read against the intended feature as an alternative reference (a parallel feature's
          // offset nearer to the stroke).
          auto named = [&](const Reading& c) {
            return !overlap && std::find(c.also.begin(), c.also.end(), ti) != c.also.end();
          };
          if (std::getenv("SHOW_MISSES") && nearest && !list.empty() && !intended(list.front()))
            for (std::size_t r = 0; r < list.size() && r < 3; ++r)
              std::printf("  miss %s d %.1f side %d: #%zu target %zu overlap %d side %d mean %.2f\n",
                          targets[ti].source.c_str(), d, side, r, list[r].target, int(list[r].overlap), list[r].side,
                          list[r].mean_mm);
          // The intended reading as a candidate of its own among the first three, else named by one of them.
          std::size_t own = 3, by_name = 3;
          for (std::size_t r = 0; r < list.size() && r < 3 && own == 3; ++r) {
            if (intended(list[r])) own = r;
            if (by_name == 3 && named(list[r])) by_name = r;
          }
          if (own < 3) {
            b.top3 += 1;
            b.own_top3 += 1;
            b.nearest_top3 += nearest;
            if (own == 0) {
              b.top1 += 1;
              b.nearest_top1 += nearest;
            }
            const auto& c = list[own];
            b.worst_measured = std::max(b.worst_measured, std::abs(c.mean_mm - own_mm));
            if (c.overlap)
              for (const auto& q : c.curve.sample(0.5))
                b.worst_overlap = std::max(b.worst_overlap, t.closest(q).distance);
          } else if (by_name < 3) {
            b.top3 += 1;
            b.nearest_top3 += nearest;
            b.as_alternative += 1;
          }
        }
      }
  }
  return bands;
}

void check_bands(const std::map<double, Band>& bands, const char* what) {
  for (const auto& [d, b] : bands) {
    std::printf(
        "%s, offset %4.1f mm: %d strokes, intended first %d (%.1f%%), in top 3 %d (%.1f%%: %d as a reading of its "
        "own, %d only named by a nearer feature's same offset); nearest to its own feature %d, of those first %d, "
        "in top 3 %d; worst |measured - mean| %.4f mm, worst overlap %.4f mm\n",
        what, d, b.strokes, b.top1, 100.0 * b.top1 / b.strokes, b.top3, 100.0 * b.top3 / b.strokes, b.own_top3,
        b.as_alternative, b.nearest, b.nearest_top1, b.nearest_top3, b.worst_measured, b.worst_overlap);
    EXPECT_LE(b.worst_measured, kMeasuredMm) << what << " offset " << d;
    EXPECT_LE(b.worst_overlap, kOverlapMm) << what << " offset " << d;
    EXPECT_GE(double(b.nearest_top1), 0.95 * b.nearest) << what << " offset " << d;
    EXPECT_GE(double(b.nearest_top3), 0.99 * b.nearest) << what << " offset " << d;
  }
}

#ifdef TAPELINE_SANITIZED
constexpr std::size_t kTargetStride = 5;  // the same code on every fifth feature (the full sweep takes minutes)
#else
constexpr std::size_t kTargetStride = 1;
#endif

}  // namespace

// The offset search alone. Where another feature lies nearer to the stroke than the intended one (a fillet's
// other boundary between them), the stroke is that one's offset too: those count separately.
TEST(OffsetCandidates, StrokesBesideTheBundledPanelsFeatures) {
  const auto targets = bundled_targets();
  ASSERT_EQ(targets.size(), 15u);
  std::vector<PlanarCurve> curves;
  for (const auto& t : targets) curves.push_back(t.curve);
  const OffsetTargets indexed(curves);
  const Reader read = [&](const std::vector<glm::dvec2>& stroke) {
    std::vector<Reading> out;
    const auto list = offset_candidates(stroke, indexed);
    EXPECT_TRUE(list) << list.error();
    if (list)
      for (const auto& c : *list) out.push_back({c.target, c.overlap, c.side, c.mean_distance_mm, c.curve, c.same_as});
    return out;
  };
  check_bands(sweep(targets, read, kTargetStride), "offset search");
}

// The same strokes through the sketch's one ranked list (template readings, offsets, overlaps, connections):
// the intended offset still comes first.
TEST(OffsetCandidates, StrokesBesideTheFeaturesInTheRankedList) {
  const auto targets = bundled_targets();
  std::vector<TargetCurve> tc;
  for (std::size_t i = 0; i < targets.size(); ++i) tc.push_back({.feature_id = int(i), .curve = targets[i].curve});
  const SketchState state(ImagingPlane{}, tc);
  const Reader read = [&](const std::vector<glm::dvec2>& stroke) {
    std::vector<Reading> out;
    const auto list = state.beautify(stroke_from_points(stroke));
    EXPECT_TRUE(list) << list.error();
    if (!list) return out;
    for (const auto& c : list->candidates) {
      const bool constrained = c.kind == CandidateKind::offset || c.kind == CandidateKind::overlap;
      std::vector<std::size_t> also;
      for (const auto& a : c.alternatives) also.push_back(std::size_t(a.id));
      out.push_back({constrained ? std::size_t(c.target.id) : targets.size(), c.kind == CandidateKind::overlap,
                     int(c.param("side")), constrained ? c.param("mean_distance_mm") : 0.0,
                     c.exact ? *c.exact : PlanarCurve{}, also});
    }
    return out;
  };
  check_bands(sweep(targets, read, kTargetStride), "ranked list");
}

TEST(OffsetCandidates, AStrokeAcrossAFeatureIsNoOffset) {
  const PlanarCurve line = polyline_curve(std::vector<glm::dvec2>{{0, 0}, {200, 0}}, false);
  std::vector<glm::dvec2> across;
  for (int k = 0; k <= 60; ++k) across.push_back({100.0 + 0.2 * k, -30.0 + k});  // crossing at ~80 degrees
  const auto list = offset_candidates(across, std::vector<PlanarCurve>{line});
  ASSERT_TRUE(list);
  EXPECT_TRUE(list->empty());
  std::vector<glm::dvec2> far;
  for (int k = 0; k <= 60; ++k) far.push_back({50.0 + k, 60.0});  // beside it, beyond T_p (40 mm)
  const auto none = offset_candidates(far, std::vector<PlanarCurve>{line});
  ASSERT_TRUE(none);
  EXPECT_TRUE(none->empty());
}

// A stroke beside two parallel curves (the two boundaries of a fillet, 6 mm apart) reads first as the offset of the
// nearer one and then as the same curve measured from the farther one (paper Fig. 4): a typed distance on that
// second reading is a distance from the farther curve. Beside an overlap the other curve is only named.
// A stroke within T_o of a feature, on its right and then on its left, never beyond T_o (so no side is counted):
// the overlap's fit to the drawing is judged against the feature's offset where the stroke runs, at the distances'
// signed mean, and a distance typed on it goes to that side (it went to the left). (It was the unsigned mean on the
// left side, the wrong side for a stroke on the right: on the bundled panel three of the 60 strokes at 0.3 mm then
// ranked a far parallel feature's 30 mm offset first.)
TEST(OffsetCandidates, AnOverlapIsJudgedWhereTheStrokeRuns) {
  const std::vector<PlanarCurve> targets{polyline_curve(std::vector<glm::dvec2>{{0, 0}, {200, 0}}, false)};
  for (const double side : {-1.0, 1.0}) {
    std::vector<glm::dvec2> stroke;
    double mean_y = 0.0;
    for (int k = 0; k <= 120; ++k) {
      stroke.push_back({40.0 + k, side * (0.3 + 0.5 * std::sin(2 * kPi * k / kDriftWavelengthMm))});
      mean_y += stroke.back().y / 121.0;
    }
    const auto list = offset_candidates(stroke, targets);
    ASSERT_TRUE(list) << list.error();
    ASSERT_EQ(list->size(), 1u);
    const OffsetCandidate& c = list->front();
    EXPECT_TRUE(c.overlap);
    ASSERT_FALSE(c.beside.empty());
    double beside_y = 0.0;
    for (const auto& q : c.beside) beside_y += q.y / double(c.beside.size());
    EXPECT_NEAR(beside_y, mean_y, 0.05) << "side " << side << ": the stroke runs at " << mean_y;
    // A distance typed on the overlap goes to the side the stroke leans to.
    EXPECT_EQ(c.lean, int(side));
    const auto typed = set_offset(c, targets[0], 5.0);
    ASSERT_TRUE(typed) << typed.error();
    EXPECT_EQ(typed->side, int(side));
    for (const auto& q : typed->curve.sample(1.0)) EXPECT_NEAR(q.y, 5.0 * side, 1e-9) << "side " << side;
  }
}

TEST(OffsetCandidates, AParallelCurveIsOfferedAsTheAlternativeReference) {
  const PlanarCurve near_line = polyline_curve(std::vector<glm::dvec2>{{0, 6}, {200, 6}}, false);
  const PlanarCurve far_line = polyline_curve(std::vector<glm::dvec2>{{0, 0}, {200, 0}}, false);
  const std::vector<PlanarCurve> targets{far_line, near_line};
  std::vector<glm::dvec2> stroke;
  for (int k = 0; k <= 100; ++k) stroke.push_back({50.0 + k, 16.0 + 0.2 * std::sin(k / 10.0)});
  const auto list = offset_candidates(stroke, targets);
  ASSERT_TRUE(list);
  ASSERT_EQ(list->size(), 2u);
  const OffsetCandidate &first = (*list)[0], &second = (*list)[1];
  EXPECT_EQ(first.target, 1u) << "the nearer curve first";
  EXPECT_NEAR(first.offset_mm, 10.0, kMeasuredMm);
  EXPECT_FALSE(first.same_curve_as);
  EXPECT_EQ(first.same_as, std::vector<std::size_t>{0});
  EXPECT_EQ(second.target, 0u);
  ASSERT_TRUE(second.same_curve_as);
  EXPECT_EQ(*second.same_curve_as, 0u);
  EXPECT_NEAR(second.offset_mm, 16.0, kMeasuredMm);
  for (const auto& q : second.curve.sample(1.0)) EXPECT_NEAR(first.curve.closest(q).distance, 0.0, kMeasuredMm);
  const auto typed = set_offset(second, far_line, 20.0);
  ASSERT_TRUE(typed);
  for (const auto& q : typed->curve.sample(1.0)) EXPECT_NEAR(q.y, 20.0, 1e-9) << "20 mm from the farther curve";
  // Drawn on the nearer curve: its overlap, the farther curve named only.
  for (auto& q : stroke) q.y -= 10.0;
  const auto on = offset_candidates(stroke, targets);
  ASSERT_TRUE(on && !on->empty());
  EXPECT_TRUE(on->front().overlap);
  EXPECT_EQ(on->size(), 1u);
}

TEST(OffsetCandidates, SetOffsetTypesAnExactDistanceAndSwitchesSides) {
  const PlanarCurve line = polyline_curve(std::vector<glm::dvec2>{{0, 0}, {200, 0}}, false);
  std::vector<glm::dvec2> stroke;
  for (int k = 0; k <= 100; ++k) stroke.push_back({150.0 - k, 12.3 + 0.2 * std::sin(k / 10.0)});  // drawn leftwards
  const std::vector<PlanarCurve> targets{line};
  const auto list = offset_candidates(stroke, targets);
  ASSERT_TRUE(list && !list->empty());
  const OffsetCandidate& c = list->front();
  EXPECT_EQ(c.side, 1);
  EXPECT_TRUE(c.against);
  EXPECT_NEAR(c.offset_mm, 12.3, kMeasuredMm);
  EXPECT_NEAR(c.curve.length(), c.length_mm, 1e-9);
  EXPECT_NEAR(c.curve.pieces.front().a.x, 150.0, 1e-9);  // starts at the stroke's first point's foot
  const auto typed = set_offset(c, line, 15.0);
  ASSERT_TRUE(typed);
  for (const auto& q : typed->curve.sample(1.0)) EXPECT_NEAR(q.y, 15.0, 1e-9);
  const auto flipped = set_offset(c, line, -15.0);
  ASSERT_TRUE(flipped);
  EXPECT_EQ(flipped->side, -1);
  for (const auto& q : flipped->curve.sample(1.0)) EXPECT_NEAR(q.y, -15.0, 1e-9);
  const auto zero = set_offset(c, line, 0.0);
  ASSERT_TRUE(zero);
  EXPECT_TRUE(zero->overlap);
  EXPECT_FALSE(set_offset(c, line, std::nan("")));
  // Inside a small circle nothing is left at a large distance.
  std::vector<glm::dvec2> ring;
  for (int k = 0; k < 360; ++k) ring.push_back(10.0 * glm::dvec2(std::cos(k * kPi / 180), std::sin(k * kPi / 180)));
  const PlanarCurve circle = polyline_curve(ring, true);
  OffsetCandidate inside = c;
  inside.side = 1;
  inside.against = false;
  inside.anchor = {10, 0};
  EXPECT_FALSE(set_offset(inside, circle, 12.0));
}

TEST(OffsetCandidates, RefusesBadStrokes) {
  const std::vector<PlanarCurve> targets{polyline_curve(std::vector<glm::dvec2>{{0, 0}, {1, 0}}, false)};
  EXPECT_FALSE(offset_candidates(std::vector<glm::dvec2>{}, targets));
  EXPECT_FALSE(offset_candidates(std::vector<glm::dvec2>{{1, 1}, {1, 1}}, targets));
  EXPECT_FALSE(offset_candidates(std::vector<glm::dvec2>{{0, 0}, {std::nan(""), 1}}, targets));
}
