// Beautifier metrics on the $1 tuning subjects (s02–s06): the data the beautifier's defaults were tuned on.
// Usage: stroke_metrics [held-out] [name=value ...] — "held-out" reports s07–s11 and Quick, Draw! instead (what
// the test checks); `show PATTERN` lists matching strokes' candidates; `sides` and `corners` measure the
// tuning subjects' polygons. Options apply to every mode.
#include "knobs.hpp"
#include "stroke_corpus.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

// The best-ranked lines-only candidate that is the intended reading (nullptr when there is none).
const tapeline::geometry::Candidate* intended_polygon(const std::string& cls,
                                                      const tapeline::geometry::CandidateList& list) {
  for (const auto& c : list.candidates)
    if (tapeline::test::intended(cls, c) && c.param("arc_count") == 0.0) return &c;
  return nullptr;
}

// "what: q% below value unit" for a spread of quantiles.
void print_quantiles(const char* what, std::vector<double> v, const char* unit) {
  if (v.empty()) return;
  std::sort(v.begin(), v.end());
  for (double q : {0.001, 0.005, 0.01, 0.025, 0.05, 0.1, 0.5, 0.75, 0.9, 0.95, 0.975, 0.99})
    std::printf("%s: %5.1f%% below %.3f %s\n", what, 100 * q, v[std::size_t(q * double(v.size() - 1))], unit);
  std::printf("(%zu %s)\n", v.size(), what);
}

// Overrides for tuning: name=value arguments set the options' knobs and counts (false: an unknown knob).
bool apply_knobs(int argc, char** argv, tapeline::geometry::BeautifyOptions& o) {
  // Knobs by name, packed as a table
  // clang-format off
  std::map<std::string, double*> knobs = {
      {"error_weight", &o.error_weight}, {"segment_penalty", &o.segment_penalty},
      {"arc_segment_penalty", &o.arc_segment_penalty}, {"circle_penalty", &o.circle_penalty},
      {"ellipse_penalty", &o.ellipse_penalty}, {"freeform_penalty", &o.freeform_penalty},
      {"uncovered_weight", &o.uncovered_weight}, {"alternative_penalty", &o.alternative_penalty},
      {"split_gain", &o.split_gain}, {"arc_gain", &o.arc_gain}, {"hook_fraction", &o.hook_fraction},
      {"hook_min_turn_deg", &o.hook_min_turn_deg}, {"closed_gap_fraction", &o.closed_gap_fraction},
      {"fillet_min_fraction", &o.fillet_min_fraction}, {"closed_freeform_penalty", &o.closed_freeform_penalty},
      {"composite_shallow_weight", &o.composite_shallow_weight}, {"fillet_penalty", &o.fillet_penalty},
      {"max_deviation_weight", &o.max_deviation_weight},
      {"corner_max_deviation_fraction", &o.corner_max_deviation_fraction},
      {"freeform_control_penalty", &o.freeform_control_penalty},
      {"freeform_jitter_factor", &o.freeform_jitter_factor}, {"shallow_arc_penalty", &o.shallow_arc_penalty},
      {"shallow_arc_deg", &o.shallow_arc_deg}, {"simplified_polygon_penalty", &o.simplified_polygon_penalty},
      {"shallow_arc_full_deg", &o.shallow_arc_full_deg}, {"flat_ellipse_penalty", &o.flat_ellipse_penalty},
      {"weak_corner_penalty", &o.weak_corner_penalty}, {"weak_corner_deg", &o.weak_corner_deg},
      {"duplicate_tolerance_fraction", &o.duplicate_tolerance_fraction}, {"polygon_penalty", &o.polygon_penalty},
      {"loop_max_turns", &o.loop_max_turns}, {"closed_sweep_turns", &o.closed_sweep_turns},
      {"relative_window", &o.relative_window}, {"smooth_join_deg", &o.smooth_join_deg}};
  // clang-format on
  // Knobs by name, packed as a table
  // clang-format off
  std::map<std::string, std::size_t*> counts = {
      {"fit_points", &o.fit_points}, {"piece_fit_points", &o.piece_fit_points},
      {"freeform_fit_points", &o.freeform_fit_points}, {"ellipse_fit_points", &o.ellipse_fit_points},
      {"scoring_points", &o.scoring_points}, {"segmentation_max_points", &o.segmentation_max_points},
      {"max_segments", &o.max_segments}};
  // clang-format on
  tapeline::bench::Knobs k;
  k.add(knobs);
  k.add(counts);
  return k.apply(argc, argv);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tapeline::test;
  const bool held_out = argc > 1 && std::strcmp(argv[1], "held-out") == 0;
  tapeline::geometry::BeautifyOptions o;
  if (!apply_knobs(argc, argv, o)) return 2;
  if (argc > 1 && std::strcmp(argv[1], "sides") == 0) {
    // How much hand-drawn straight sides bow: the sweep of a circle fitted to each side of the intended
    // polygon reading of the tuning subjects' rectangles and triangles (what "shallow" must cover).
    auto corpus = load_dollar1(TAPELINE_STROKE_DATA_DIR, [](const std::string& s) { return s < "s07"; });
    std::vector<double> sweeps;
    for (const auto& cs : corpus) {
      if (cs.cls != "rectangle" && cs.cls != "triangle") continue;
      auto list = tapeline::geometry::beautify(cs.stroke, o);
      const auto* poly = list ? intended_polygon(cs.cls, *list) : nullptr;
      if (!poly) continue;
      std::vector<glm::dvec2> raw;
      for (const auto& p : cs.stroke.samples) raw.push_back(p.position);
      const auto even = tapeline::geometry::resample(raw, {.spacing_mm = 1.0}).points;
      for (const auto& seg : poly->segments) {
        const glm::dvec2 a(seg.param("x0_mm"), seg.param("y0_mm")), b(seg.param("x1_mm"), seg.param("y1_mm"));
        const glm::dvec2 ab = b - a;
        std::vector<glm::dvec2> side;
        for (const auto& q : even) {
          const double t = glm::dot(q - a, ab) / glm::dot(ab, ab);
          if (t < 0.1 || t > 0.9) continue;
          const double d = std::abs(ab.x * (q.y - a.y) - ab.y * (q.x - a.x)) / glm::length(ab);
          if (d < 0.15 * glm::length(ab)) side.push_back(q);
        }
        if (side.size() < 10) continue;
        auto c = tapeline::geometry::fit_circle(side, {});
        // The bow over the whole side: the fitted circle's curvature times the side's length.
        sweeps.push_back(c ? glm::length(ab) / c->radius_mm * 180.0 / 3.14159265358979 : 0.0);
      }
    }
    print_quantiles("sides", sweeps, "deg of bow");
    return 0;
  }
  if (argc > 1 && std::strcmp(argv[1], "corners") == 0) {
    // How sharply the corners people mean turn: every line-line corner of the intended polygon reading
    // of the tuning subjects' rectangles, triangles, brackets, checks and carets (what "weak" must avoid).
    auto corpus = load_dollar1(TAPELINE_STROKE_DATA_DIR, [](const std::string& s) { return s < "s07"; });
    std::vector<double> turns, pieces;
    for (const auto& cs : corpus) {
      if (cs.cls == "circle" || cs.cls == "left_curly_brace") continue;
      auto list = tapeline::geometry::beautify(cs.stroke, o);
      const auto* poly = list ? intended_polygon(cs.cls, *list) : nullptr;
      if (!poly) continue;
      const auto& seg = poly->segments;
      double total = 0.0;
      for (const auto& g : seg) total += g.param("length_mm");
      for (const auto& g : seg) pieces.push_back(g.param("length_mm") / total);
      const std::size_t joins = poly->closed ? seg.size() : seg.size() - 1;
      for (std::size_t j = 0; j < joins; ++j) {
        const double a = seg[j].param("angle_deg"), b = seg[(j + 1) % seg.size()].param("angle_deg");
        double t = std::abs(std::fmod(b - a + 540.0, 360.0) - 180.0);
        turns.push_back(t);
      }
    }
    print_quantiles("pieces", pieces, "of the polygon's length");
    print_quantiles("corners", turns, "deg of turn");
    return 0;
  }
  if (argc > 2 && std::strcmp(argv[1], "show") == 0) {
    auto all = load_dollar1(TAPELINE_STROKE_DATA_DIR, [](const std::string&) { return true; });
    auto qd = load_quickdraw(TAPELINE_STROKE_DATA_DIR,
                             {"line", "circle", "square", "triangle", "squiggle", "hurricane", "moon", "zigzag"});
    all.insert(all.end(), qd.begin(), qd.end());
    for (const auto& cs : all) {
      if (cs.path.find(argv[2]) == std::string::npos) continue;
      auto list = tapeline::geometry::beautify(cs.stroke, o);
      std::printf("%s (%zu samples)\n", cs.path.c_str(), cs.stroke.samples.size());
      if (!list) {
        std::printf("  error: %s\n", list.error().c_str());
        continue;
      }
      for (const auto& c : list->candidates) {
        std::printf("  %.4f  %-12s %s  rms %.2f cov %.2f\n", c.score, std::string(to_string(c.kind)).c_str(),
                    c.label.c_str(), c.quality.rms_mm, c.quality.coverage);
        if (std::getenv("SHOW_SEGMENTS"))
          for (const auto& seg : c.segments)
            std::printf("        %s  angle %.1f\n", seg.label.c_str(), seg.param("angle_deg"));
      }
    }
    return 0;
  }
  const std::filesystem::path root = TAPELINE_STROKE_DATA_DIR;
  auto corpus = load_dollar1(root, [&](const std::string& s) { return held_out ? s >= "s07" : s < "s07"; });
  if (held_out) {
    auto qd = load_quickdraw(root, {"line", "circle", "square", "triangle", "squiggle", "hurricane"});
    corpus.insert(corpus.end(), qd.begin(), qd.end());
  }
  std::vector<std::string> failures;
  const auto stats = evaluate(corpus, 0.02, &failures, o);
  std::fputs(format_stats(stats).c_str(), stdout);
  std::printf("not in top 3 (%zu):\n", failures.size());
  for (std::size_t i = 0; i < std::min<std::size_t>(failures.size(), 40); ++i)
    std::printf("  %s\n", failures[i].c_str());
}
