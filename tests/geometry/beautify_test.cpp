// Tests for tapeline/geometry/sketch/beautify.hpp: synthetic shapes with exact answers, invariants of every
// candidate list, cycling, bad input, and the figures on real hand-drawn strokes (../shared/data/strokes).
#include "tapeline/geometry/sketch/beautify.hpp"
#include "tapeline/geometry/sketch/stroke_io.hpp"

#include "stroke_corpus.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

namespace tapeline::geometry {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<glm::dvec2> jitter(std::vector<glm::dvec2> pts, double sigma, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  for (auto& p : pts) p += glm::dvec2(n(rng), n(rng));
  return pts;
}

std::vector<glm::dvec2> rounded_rectangle(double w, double h, double r, double step) {
  std::vector<glm::dvec2> out;
  auto line = [&](glm::dvec2 a, glm::dvec2 b) {
    const int n = std::max(1, int(glm::length(b - a) / step));
    for (int i = 0; i < n; ++i) out.push_back(glm::mix(a, b, double(i) / n));
  };
  auto arc = [&](glm::dvec2 c, double a0) {
    const int n = std::max(2, int(r * kPi / 2 / step));
    for (int i = 0; i < n; ++i)
      out.push_back(c + r * glm::dvec2(std::cos(a0 + kPi / 2 * i / n), std::sin(a0 + kPi / 2 * i / n)));
  };
  line({r, 0}, {w - r, 0});
  arc({w - r, r}, -kPi / 2);
  line({w, r}, {w, h - r});
  arc({w - r, h - r}, 0);
  line({w - r, h}, {r, h});
  arc({r, h - r}, kPi / 2);
  line({0, h - r}, {0, r});
  arc({r, r}, kPi);
  out.push_back({r, 0});
  return out;
}

// Invariants every successful result must satisfy.
void expect_well_formed(const CandidateList& list) {
  ASSERT_FALSE(list.candidates.empty());
  EXPECT_EQ(list.current, 0u);
  int freeform = 0;
  for (const auto& c : list.candidates) {
    EXPECT_TRUE(std::isfinite(c.score)) << c.label;
    EXPECT_FALSE(c.label.empty());
    EXPECT_GE(c.points.size(), 2u) << c.label;
    EXPECT_GE(c.quality.coverage, 0.0);
    EXPECT_LE(c.quality.coverage, 1.0);
    EXPECT_LE(c.quality.rms_mm, c.quality.max_mm + 1e-12);
    freeform += c.kind == CandidateKind::freeform ? 1 : 0;
    if (c.kind == CandidateKind::composite) {
      EXPECT_GE(c.segments.size(), 2u);
      EXPECT_EQ(c.joins.size(), c.closed ? c.segments.size() : c.segments.size() - 1);
      // Segments are continuous: each ends where the next starts.
      for (std::size_t i = 0; i + 1 < c.segments.size(); ++i)
        EXPECT_LT(glm::length(c.segments[i].points.back() - c.segments[i + 1].points.front()), 1e-9) << c.label;
    }
  }
  EXPECT_EQ(freeform, 1);
}

TEST(Beautify, StraightLine) {
  std::vector<glm::dvec2> pts;
  for (int i = 0; i <= 200; ++i) pts.push_back({0.6 * i, 0.25 * i});
  auto list = beautify(stroke_from_points(jitter(pts, 0.05)));
  ASSERT_TRUE(list) << list.error();
  expect_well_formed(*list);
  const auto& top = list->candidates.front();
  EXPECT_EQ(top.kind, CandidateKind::line) << top.label;
  EXPECT_NEAR(top.param("length_mm"), 130.0, 0.5);
  EXPECT_NEAR(top.param("angle_deg"), std::atan2(0.25, 0.6) * 180 / kPi, 0.2);
  EXPECT_EQ(top.label.rfind("line 13", 0), 0u) << top.label;
}

// A line gone over out and back: the line still spans the whole drawing (not the short hop between its
// nearly coincident ends).
TEST(Beautify, LineDrawnOutAndBackSpansTheDrawing) {
  std::vector<glm::dvec2> pts;
  for (int i = 0; i <= 200; ++i) pts.push_back({0.8 * i, 0.02 * i});
  for (int i = 199; i >= 2; --i) pts.push_back({0.8 * i, 0.02 * i + 1.5});
  auto list = beautify(stroke_from_points(jitter(pts, 0.05)));
  ASSERT_TRUE(list) << list.error();
  expect_well_formed(*list);
  const Candidate* line = nullptr;
  for (const auto& c : list->candidates)
    if (!line && c.kind == CandidateKind::line) line = &c;
  ASSERT_NE(line, nullptr);
  EXPECT_NEAR(line->param("length_mm"), 160.0, 1.0) << line->label;
  EXPECT_EQ(list->candidates.front().kind, CandidateKind::line) << list->candidates.front().label;
}

TEST(Beautify, CircleRanksFirstWithItsRadius) {
  std::vector<glm::dvec2> pts;
  for (int i = 0; i <= 300; ++i)
    pts.push_back(42.0 * glm::dvec2(std::cos(2 * kPi * i / 300), std::sin(2 * kPi * i / 300)));
  auto list = beautify(stroke_from_points(jitter(pts, 0.2)));
  ASSERT_TRUE(list);
  expect_well_formed(*list);
  const auto& top = list->candidates.front();
  EXPECT_EQ(top.kind, CandidateKind::circle) << top.label;
  EXPECT_NEAR(top.param("radius_mm"), 42.0, 0.1);
  EXPECT_EQ(top.label, "circle R 42.0 mm");
  EXPECT_TRUE(top.closed);
}

TEST(Beautify, EllipseRanksFirstAndItsCircleSecond) {
  const EllipseFit e{.center = {0, 0}, .semi_major_mm = 60, .semi_minor_mm = 35, .rotation_rad = 0.4};
  std::vector<glm::dvec2> pts;
  for (int i = 0; i <= 300; ++i) pts.push_back(e.point(2 * kPi * i / 300));
  auto list = beautify(stroke_from_points(jitter(pts, 0.2)));
  ASSERT_TRUE(list);
  expect_well_formed(*list);
  ASSERT_GE(list->candidates.size(), 2u);
  EXPECT_EQ(list->candidates[0].kind, CandidateKind::ellipse) << list->candidates[0].label;
  EXPECT_NEAR(list->candidates[0].param("semi_major_mm"), 60.0, 0.3);
  EXPECT_NEAR(list->candidates[0].param("semi_minor_mm"), 35.0, 0.3);
  EXPECT_EQ(list->candidates[1].kind, CandidateKind::circle) << list->candidates[1].label;
}

// Synthetic arcs with exact ground truth: the issue's bar is radius within 1% for spans >= 90°
// at noise sigma 1–2% of R.
TEST(Beautify, SyntheticArcsKeepTheirRadius) {
  for (double sigma_fraction : {0.01, 0.02}) {
    for (double span_deg : {60.0, 90.0, 135.0, 180.0, 270.0, 360.0}) {
      const double r = 50.0;
      std::vector<glm::dvec2> pts;
      const int n = int(span_deg) * 2;
      for (int i = 0; i <= n; ++i) {
        const double t = 0.3 + span_deg * kPi / 180.0 * i / n;
        pts.push_back(r * glm::dvec2(std::cos(t), std::sin(t)));
      }
      auto list = beautify(stroke_from_points(jitter(pts, sigma_fraction * r, unsigned(span_deg))));
      ASSERT_TRUE(list);
      expect_well_formed(*list);
      double radius = -1;
      std::size_t rank = 0;
      for (std::size_t i = 0; i < list->candidates.size() && radius < 0; ++i)
        if (list->candidates[i].kind == CandidateKind::arc || list->candidates[i].kind == CandidateKind::circle) {
          radius = list->candidates[i].param("radius_mm");
          rank = i;
        }
      ASSERT_GT(radius, 0) << span_deg;
      std::printf("arc %5.0f° sigma %.0f%% R: radius %.2f mm (%+.2f%%), rank %zu, top %s\n", span_deg,
                  100 * sigma_fraction, radius, 100 * (radius - r) / r, rank, list->candidates[0].label.c_str());
      if (span_deg >= 90.0) {
        EXPECT_LT(std::abs(radius - r) / r, 0.01) << span_deg << "° sigma " << sigma_fraction;
        EXPECT_LT(rank, 2u) << span_deg;
      }
    }
  }
}

// The issue's example: a rounded rectangle drawn in one go becomes four lines and four fillets, joined
// tangentially (G1 exactly: each fillet is built tangent to both of its lines).
TEST(Beautify, RoundedRectangleIsLinesAndTangentFillets) {
  const auto pts = jitter(rounded_rectangle(200.0, 120.0, 20.0, 0.5), 0.1);
  auto list = beautify(stroke_from_points(pts));
  ASSERT_TRUE(list);
  expect_well_formed(*list);
  const auto& top = list->candidates.front();
  ASSERT_EQ(top.kind, CandidateKind::composite) << top.label;
  EXPECT_TRUE(top.closed);
  EXPECT_EQ(top.param("line_count"), 4.0) << top.label;
  EXPECT_EQ(top.param("fillet_count"), 4.0) << top.label;
  EXPECT_EQ(top.label, "4 lines, 4 fillets R 20.0 mm, closed");
  ASSERT_EQ(top.segments.size(), 8u);
  for (std::size_t i = 0; i < top.segments.size(); ++i) {
    const auto& s = top.segments[i];
    if (s.kind == CandidateKind::arc) {
      EXPECT_NEAR(s.param("radius_mm"), 20.0, 0.3) << s.label;
      EXPECT_NEAR(std::abs(s.param("sweep_deg")), 90.0, 1.0) << s.label;
      // Tangent to both neighbours: the centre is one radius from each line.
      const auto& before = top.segments[(i + 7) % 8];
      const auto& after = top.segments[(i + 1) % 8];
      const glm::dvec2 c(s.param("cx_mm"), s.param("cy_mm"));
      for (const auto* l : {&before, &after}) {
        const glm::dvec2 a = l->points.front(), b = l->points.back();
        const double d = std::abs((b.x - a.x) * (a.y - c.y) - (a.x - c.x) * (b.y - a.y)) / glm::length(b - a);
        EXPECT_NEAR(d, s.param("radius_mm"), 1e-9) << s.label;
      }
    } else {
      EXPECT_EQ(s.kind, CandidateKind::line);
    }
  }
  for (auto j : top.joins) EXPECT_EQ(j, Join::tangent);
  // The sharp-cornered reading is offered too.
  bool sharp = false;
  for (const auto& c : list->candidates) sharp = sharp || c.label == "4 lines, closed";
  EXPECT_TRUE(sharp);
}

// A rectangle drawn in one go, starting mid-side: four lines meeting at the lines' intersections.
TEST(Beautify, RectangleIsFourLinesMeetingAtCorners) {
  const auto pts = jitter(rounded_rectangle(200.0, 120.0, 2.0, 0.5), 0.2);
  std::vector<glm::dvec2> mid_side(pts.begin() + 100, pts.end());
  mid_side.insert(mid_side.end(), pts.begin() + 1, pts.begin() + 101);
  auto list = beautify(stroke_from_points(mid_side));
  ASSERT_TRUE(list);
  expect_well_formed(*list);
  const auto& top = list->candidates.front();
  ASSERT_EQ(top.kind, CandidateKind::composite) << top.label;
  EXPECT_TRUE(top.closed);
  EXPECT_EQ(top.label, "4 lines, closed");
  // Every corner of the beautified rectangle is within a millimetre of a true corner (the 2 mm
  // rounding moves the intersection of the fitted sides by (sqrt(2) - 1) * 2 mm at most).
  const glm::dvec2 corners[4] = {{0, 0}, {200, 0}, {200, 120}, {0, 120}};
  for (const auto& s : top.segments) {
    double best = 1e9;
    for (const auto& c : corners) best = std::min(best, glm::length(s.points.front() - c));
    EXPECT_LT(best, 1.0) << s.label;
  }
  for (auto j : top.joins) EXPECT_EQ(j, Join::corner);
}

TEST(Beautify, SquigglePrefersFreeForm) {
  std::vector<glm::dvec2> pts;
  for (int i = 0; i <= 400; ++i) {
    const double t = i / 400.0;
    pts.push_back({200.0 * t, 25.0 * std::sin(14.0 * t) + 10.0 * std::sin(31.0 * t)});
  }
  auto list = beautify(stroke_from_points(pts));
  ASSERT_TRUE(list);
  expect_well_formed(*list);
  EXPECT_EQ(list->candidates.front().kind, CandidateKind::freeform) << list->candidates.front().label;
  EXPECT_LT(list->candidates.front().quality.max_mm, 2.0);
}

TEST(Beautify, CyclingWrapsBothWays) {
  std::vector<glm::dvec2> pts;
  for (int i = 0; i <= 100; ++i) pts.push_back(30.0 * glm::dvec2(std::cos(kPi * i / 100), std::sin(kPi * i / 100)));
  auto list = beautify(stroke_from_points(pts));
  ASSERT_TRUE(list);
  const std::size_t n = list->candidates.size();
  ASSERT_GE(n, 2u);
  EXPECT_EQ(&list->selected(), &list->candidates[0]);
  EXPECT_EQ(&cycle_next(*list), &list->candidates[1]);
  for (std::size_t i = 1; i < n; ++i) cycle_next(*list);
  EXPECT_EQ(list->current, 0u);  // wrapped around
  EXPECT_EQ(&cycle_prev(*list), &list->candidates[n - 1]);
  EXPECT_EQ(&cycle_next(*list), &list->candidates[0]);
}

TEST(Beautify, BadInputGetsAClearError) {
  EXPECT_FALSE(beautify({}));
  EXPECT_NE(beautify(stroke_from_points(std::vector<glm::dvec2>{{1, 2}})).error().find("1 sample"), std::string::npos);
  EXPECT_NE(beautify(stroke_from_points(std::vector<glm::dvec2>(50, glm::dvec2(3, 3)))).error().find("same place"),
            std::string::npos);
  EXPECT_NE(beautify(stroke_from_points(std::vector<glm::dvec2>{{0, 0}, {std::nan(""), 0}})).error().find("finite"),
            std::string::npos);
  // Two samples are a line.
  auto two = beautify(stroke_from_points(std::vector<glm::dvec2>{{0, 0}, {10, 0}}));
  ASSERT_TRUE(two);
  EXPECT_EQ(two->candidates.front().kind, CandidateKind::line);
}

TEST(Beautify, AMillionSamples) {
  std::vector<glm::dvec2> pts;
  pts.reserve(1'000'000);
  for (int i = 0; i < 1'000'000; ++i) {
    const double t = 2 * kPi * i / 1'000'000.0;
    pts.push_back(80.0 * glm::dvec2(std::cos(t), std::sin(t)));
  }
  auto list = beautify(stroke_from_points(pts));
  ASSERT_TRUE(list) << list.error();
  expect_well_formed(*list);
  EXPECT_EQ(list->candidates.front().kind, CandidateKind::circle);
  EXPECT_NEAR(list->candidates.front().param("radius_mm"), 80.0, 0.01);
}

TEST(StrokeJson, ReadsTheSchemaAndNamesTheFileInErrors) {
  auto ok =
      parse_strokes_json(R"({"units": "mm", "strokes": [{"points": [[0, 0, 0, 0.5], [1, 2, 8], [3, 4]]}]})", "s.json");
  ASSERT_TRUE(ok) << ok.error();
  ASSERT_EQ(ok->size(), 1u);
  const auto& s = (*ok)[0].samples;
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].pressure, 0.5);
  EXPECT_EQ(s[1].t_ms, 8.0);
  EXPECT_EQ(s[1].pressure, 1.0);
  EXPECT_EQ(s[2].position, glm::dvec2(3, 4));
  for (const auto& [text, why] : std::vector<std::pair<std::string, std::string>>{
           {"{", "not valid JSON"},
           {R"({"units": "in", "strokes": []})", "only \"mm\""},
           {R"({"units": "mm"})", "missing \"strokes\""},
           {R"({"units": "mm", "strokes": [{"points": [[1]]}]})", "stroke 0 point 0"},
           {R"({"units": "mm", "strokes": [{"points": [[1, "a"]]}]})", "not a number"}}) {
    auto r = parse_strokes_json(text, "bad.json");
    ASSERT_FALSE(r) << text;
    EXPECT_EQ(r.error().rfind("bad.json: ", 0), 0u) << r.error();
    EXPECT_NE(r.error().find(why), std::string::npos) << r.error();
  }
  // Round trip through the writer.
  auto again = parse_strokes_json(strokes_to_json(*ok), "again.json");
  ASSERT_TRUE(again);
  EXPECT_EQ((*again)[0].samples[1].position, s[1].position);
}

// ---- Real hand-drawn strokes -----------------------------------------------------------------------------
// Held-out data only: $1 subjects s07–s11 (the defaults were tuned on s02–s06 with bench/stroke_metrics)
// and all of Quick, Draw!. The figures are printed per class and speed. The assertions are regression
// floors at the figures this version reaches; where those are below the issue's acceptance figures the
// comment says so (see the issue note).
struct Floor {
  const char* key;
  double top1;  // fraction
  double top3;  // fraction
};

// Two real fast rectangles (held-out subject s10) that start with a curl where the pen came down: with the
// closed outline's hooks left out, the four-sided reading is among the first three; without, it is not.
TEST(BeautifyRealStrokes, ClosedOutlineHooksAreLeftOut) {
  const std::filesystem::path root = std::filesystem::path(test::kSharedDataDir) / "strokes";
  const auto s10 = tapeline::test::load_dollar1(root, [](const std::string& s) { return s == "s10"; });
  int checked = 0;
  for (const auto& cs : s10) {
    if (cs.path.find("fast/rectangle05.xml") == std::string::npos &&
        cs.path.find("fast/rectangle09.xml") == std::string::npos)
      continue;
    ++checked;
    auto in_top3 = [&](const BeautifyOptions& o) {
      const auto list = beautify(cs.stroke, o);
      EXPECT_TRUE(list) << cs.path;
      if (!list) return false;
      for (std::size_t i = 0; i < std::min<std::size_t>(3, list->candidates.size()); ++i)
        if (tapeline::test::intended("rectangle", list->candidates[i])) return true;
      return false;
    };
    EXPECT_TRUE(in_top3({})) << cs.path;
    EXPECT_FALSE(in_top3({.closed_hooks = false})) << cs.path;
  }
  EXPECT_EQ(checked, 2);
}

TEST(BeautifyRealStrokes, HeldOutFigures) {
  const std::filesystem::path root = std::filesystem::path(test::kSharedDataDir) / "strokes";
  ASSERT_TRUE(std::filesystem::exists(root / "dollar1_unistroke_xml" / "MANIFEST.csv")) << root;
  auto corpus = tapeline::test::load_dollar1(root, [](const std::string& s) { return s >= "s07"; });
  ASSERT_EQ(corpus.size(), 1200u);
  auto qd = tapeline::test::load_quickdraw(root, {"line", "circle", "square", "triangle", "squiggle", "hurricane"});
  ASSERT_EQ(qd.size(), 103u + 41 + 34 + 40 + 30 + 10);
  corpus.insert(corpus.end(), qd.begin(), qd.end());
  constexpr double kRadiusTolerance = 0.02;  // the issue's: within 2% of the geometric least-squares radius
  const auto stats = tapeline::test::evaluate(corpus, kRadiusTolerance);
  std::fputs(tapeline::test::format_stats(stats).c_str(), stdout);
  for (const auto& [k, s] : stats) EXPECT_EQ(s.errors, 0) << k;

  // Issue acceptance figures in comments; floors are this version's (rounded down).
  const Floor floors[] = {
      {"$1/circle", 0.98, 0.99},           // acceptance: top-1 circle/ellipse >= 0.97 (met: 0.987)
      {"$1/rectangle", 0.96, 0.99},        // acceptance: right segment count >= 0.85 (met)
      {"$1/triangle", 0.94, 0.98},         // acceptance: >= 0.85 (met)
      {"$1/left_sq_bracket", 0.96, 0.98},  // acceptance: >= 0.70 (met)
      {"$1/right_sq_bracket", 0.98, 0.99},
      {"$1/check", 0.78, 0.99},  // acceptance: >= 0.70 (met)
      {"$1/caret", 0.97, 0.99},
      {"$1/left_curly_brace", 0.89, 0.99},
      {"QuickDraw/line", 0.96, 0.99},  // acceptance: top-1 line >= 0.95 (met: 0.961)
      {"QuickDraw/circle", 0.95, 0.99},
      {"QuickDraw/square", 0.97, 0.97},
      {"QuickDraw/triangle", 0.87, 0.95},
      {"QuickDraw/squiggle", 0.79, 0.96},  // acceptance: free-form first >= 0.80 (met: 0.800)
      {"QuickDraw/hurricane", 0.9, 0.99},  // acceptance: >= 0.80 (met)
  };

  for (const auto& f : floors) {
    ASSERT_TRUE(stats.count(f.key)) << f.key;
    const auto& s = stats.at(f.key);
    EXPECT_GE(double(s.top1) / s.n, f.top1) << f.key;
    EXPECT_GE(double(s.top3_intended) / s.n, f.top3) << f.key;
  }
  // The intended reading within the top 3, all classes pooled (acceptance: >= 0.99; met: 0.992).
  {
    int n = 0, in3 = 0;
    for (const auto& [k, s] : stats)
      if (std::count(k.begin(), k.end(), '/') == 1) {
        n += s.n;
        in3 += s.top3_intended;
      }
    ASSERT_EQ(n, 1458);
    EXPECT_GE(double(in3) / n, 0.99);
  }
  // Circles: a circle within the top 2, and the fitted radius (acceptance: >= 0.95 and within 2%, both met).
  for (const char* k : {"$1/circle", "QuickDraw/circle"}) {
    const auto& s = stats.at(k);
    EXPECT_GE(double(s.top2_circle) / s.n, 0.95) << k;
    EXPECT_EQ(s.radius_ok, s.n) << k << ": worst radius error " << s.worst_radius_error;
  }
}

}  // namespace
}  // namespace tapeline::geometry
