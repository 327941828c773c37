// Loads the real hand-drawn strokes of ../shared/data/strokes ($1 gesture logs, Quick, Draw! raw) and
// scores the beautifier on them. Shared by tests/geometry/beautify_test.cpp (held-out subjects s07–s11 and
// Quick, Draw!) and bench/stroke_metrics.cpp (the tuning subjects s02–s06).
// Screen pixels are taken as millimetres (the shapes are 60–250 px, pen-display sized) and y is flipped
// to point up, as on the imaging plane.
#pragma once

#include "tapeline/geometry/sketch/beautify.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace tapeline::test {

struct CorpusStroke {
  std::string source;   // "$1" or "QuickDraw"
  std::string cls;      // class / category
  std::string subject;  // s02.. for $1, country for Quick, Draw!
  std::string speed;    // slow / medium / fast for $1, "-" otherwise
  std::string path;     // file (and line) it came from
  geometry::Stroke stroke;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Attribute value of name="..." in an XML tag; empty if absent.
inline std::string xml_attr(const std::string& tag, const std::string& name) {
  const auto k = tag.find(" " + name + "=\"");
  if (k == std::string::npos) return {};
  const auto b = k + name.size() + 3;
  return tag.substr(b, tag.find('"', b) - b);
}

inline std::vector<CorpusStroke> load_dollar1(const std::filesystem::path& root,
                                              const std::function<bool(const std::string& subject)>& keep) {
  std::vector<CorpusStroke> out;
  const auto dir = root / "dollar1_unistroke_xml";
  std::ifstream manifest(dir / "MANIFEST.csv");
  std::string line;
  std::getline(manifest, line);  // header
  while (std::getline(manifest, line)) {
    std::stringstream ss(line);
    std::string path, cls, subject, speed;
    std::getline(ss, path, ',');
    std::getline(ss, cls, ',');
    std::getline(ss, subject, ',');
    std::getline(ss, speed, ',');
    if (!keep(subject)) continue;
    const std::string text = slurp(dir / path);
    CorpusStroke cs{.source = "$1", .cls = cls, .subject = subject, .speed = speed, .path = path, .stroke = {}};
    std::size_t at = 0;
    while ((at = text.find("<Point ", at)) != std::string::npos) {
      const auto end = text.find("/>", at);
      const std::string tag = text.substr(at, end - at);
      cs.stroke.samples.push_back({.t_ms = std::stod(xml_attr(tag, "T")),
                                   .position = {std::stod(xml_attr(tag, "X")), -std::stod(xml_attr(tag, "Y"))}});
      at = end;
    }
    out.push_back(std::move(cs));
  }
  return out;
}

// Single-stroke drawings of the given Quick, Draw! categories.
inline std::vector<CorpusStroke> load_quickdraw(const std::filesystem::path& root,
                                                const std::vector<std::string>& words) {
  std::vector<CorpusStroke> out;
  for (const auto& w : words) {
    std::ifstream in(root / "quickdraw_raw_subset" / (w + ".ndjson"));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      const auto j = nlohmann::json::parse(line);
      const auto& drawing = j["drawing"];
      if (drawing.size() != 1) continue;
      const auto& s = drawing[0];
      CorpusStroke cs{.source = "QuickDraw",
                      .cls = w,
                      .subject = j["countrycode"].get<std::string>(),
                      .speed = "-",
                      .path = w + ".ndjson:" + std::to_string(n),
                      .stroke = {}};
      for (std::size_t i = 0; i < s[0].size(); ++i)
        cs.stroke.samples.push_back(
            {.t_ms = s[2][i].get<double>(), .position = {s[0][i].get<double>(), -s[1][i].get<double>()}});
      out.push_back(std::move(cs));
    }
  }
  return out;
}

// Sides of a composite: its segments, a fillet (rounded corner) not counting as a side.
inline std::size_t segment_count(const geometry::Candidate& c) {
  if (c.kind != geometry::CandidateKind::composite) return 1;
  return c.segments.size() - std::size_t(c.param("fillet_count"));
}

inline bool is_round(const geometry::Candidate& c) {
  return c.kind == geometry::CandidateKind::circle || c.kind == geometry::CandidateKind::ellipse;
}

// The interpretation the drawer intended, per class (see ../shared/data/strokes/README.md).
inline bool intended(const std::string& cls, const geometry::Candidate& c) {
  using K = geometry::CandidateKind;
  if (cls == "circle") return is_round(c);
  if (cls == "line") return c.kind == K::line;
  if (cls == "rectangle" || cls == "square") return c.kind == K::composite && segment_count(c) == 4;
  if (cls == "triangle" || cls == "left_sq_bracket" || cls == "right_sq_bracket")
    return c.kind == K::composite && segment_count(c) == 3;
  if (cls == "check" || cls == "caret") return c.kind == K::composite && segment_count(c) == 2;
  if (cls == "squiggle" || cls == "hurricane") return c.kind == K::freeform;
  // The curly brace: arcs and a central cusp; a composite with a corner and an arc, or the free-form curve.
  if (cls == "left_curly_brace")
    return c.kind == K::freeform || (c.kind == K::composite && c.param("arc_count") >= 1.0);
  return false;
}

// Orthogonal-distance least-squares circle radius of the raw points (Gauss–Newton from the centroid),
// independent of the beautifier's own fit.
// The points are first evenly re-sampled (spacing = diagonal / 40, as in ../shared/data/strokes/README.md)
// so that slow and fast parts of the stroke weigh alike.
inline double reference_radius(const geometry::Stroke& stroke) {
  std::vector<glm::dvec2> raw;
  glm::dvec2 lo(1e300), hi(-1e300);
  for (const auto& p : stroke.samples) {
    raw.push_back(p.position);
    lo = glm::min(lo, p.position);
    hi = glm::max(hi, p.position);
  }
  geometry::Stroke s;
  for (const auto& p : geometry::resample(raw, {.spacing_mm = glm::length(hi - lo) / 40.0}).points)
    s.samples.push_back({.position = p});
  glm::dvec2 c(0.0);
  for (const auto& p : s.samples) c += p.position;
  c /= double(s.samples.size());
  double r = 0.0;
  for (const auto& p : s.samples) r += glm::length(p.position - c);
  r /= double(s.samples.size());
  for (int it = 0; it < 100; ++it) {
    double a[3][3] = {}, b[3] = {};
    for (const auto& p : s.samples) {
      const glm::dvec2 d = p.position - c;
      const double l = glm::length(d);
      const double j[3] = {-d.x / l, -d.y / l, -1.0};
      const double res = l - r;
      for (int u = 0; u < 3; ++u) {
        b[u] -= j[u] * res;
        for (int v = 0; v < 3; ++v) a[u][v] += j[u] * j[v];
      }
    }
    // Cramer's rule on the 3x3 normal equations.
    auto det3 = [](double m[3][3]) {
      return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
             m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    };
    const double d = det3(a);
    double x[3];
    for (int col = 0; col < 3; ++col) {
      double m[3][3];
      for (int u = 0; u < 3; ++u)
        for (int v = 0; v < 3; ++v) m[u][v] = v == col ? b[u] : a[u][v];
      x[col] = det3(m) / d;
    }
    c += glm::dvec2(x[0], x[1]);
    r += x[2];
    if (std::abs(x[0]) + std::abs(x[1]) + std::abs(x[2]) < 1e-12 * r) break;
  }
  return r;
}

struct ClassStats {
  int n = 0, top1 = 0, top2_circle = 0, top3_intended = 0, radius_ok = 0, errors = 0;
  double worst_radius_error = 0.0;
};

// Beautifies every stroke; statistics per "source/class/speed" and per "source/class".
inline std::map<std::string, ClassStats> evaluate(const std::vector<CorpusStroke>& corpus, double radius_tolerance,
                                                  std::vector<std::string>* failures = nullptr,
                                                  const geometry::BeautifyOptions& options = {}) {
  std::map<std::string, ClassStats> stats;
  for (const auto& cs : corpus) {
    const auto list = geometry::beautify(cs.stroke, options);
    for (const std::string& key : {cs.source + "/" + cs.cls + "/" + cs.speed, cs.source + "/" + cs.cls}) {
      auto& st = stats[key];
      st.n += 1;
      if (!list) {
        st.errors += 1;
        continue;
      }
      const auto& c = list->candidates;
      const auto& top = c.front();
      const std::string& k = cs.cls;
      bool top1 = false;
      if (k == "circle")
        top1 = is_round(top);
      else if (k == "line")
        top1 = top.kind == geometry::CandidateKind::line;
      else if (k == "squiggle" || k == "hurricane")
        top1 = top.kind == geometry::CandidateKind::freeform;
      else
        top1 = intended(k, top);
      st.top1 += top1 ? 1 : 0;
      bool in3 = false;
      for (std::size_t i = 0; i < std::min<std::size_t>(3, c.size()); ++i) in3 = in3 || intended(k, c[i]);
      st.top3_intended += in3 ? 1 : 0;
      if (failures && !in3 && key.find('/', key.find('/') + 1) == std::string::npos) failures->push_back(cs.path);
      if (k == "circle") {
        bool c2 = false;
        double radius = -1.0;
        for (std::size_t i = 0; i < c.size(); ++i) {
          if (c[i].kind == geometry::CandidateKind::circle || c[i].kind == geometry::CandidateKind::arc) {
            if (i < 2) c2 = true;
            if (radius < 0) radius = c[i].param("radius_mm");
          }
        }
        st.top2_circle += c2 ? 1 : 0;
        const double ref = reference_radius(cs.stroke);
        const double err = radius > 0 ? std::abs(radius - ref) / ref : 1.0;
        st.worst_radius_error = std::max(st.worst_radius_error, err);
        st.radius_ok += err <= radius_tolerance ? 1 : 0;
      }
    }
  }
  return stats;
}

inline std::string format_stats(const std::map<std::string, ClassStats>& stats) {
  std::string out;
  char line[256];
  int pooled_n = 0, pooled_top3 = 0;
  for (const auto& [k, s] : stats)
    if (std::count(k.begin(), k.end(), '/') == 1) {
      pooled_n += s.n;
      pooled_top3 += s.top3_intended;
    }
  std::snprintf(line, sizeof line, "intended within the top 3, all classes pooled: %.1f%% of %d strokes\n",
                100.0 * pooled_top3 / std::max(1, pooled_n), pooled_n);
  out += line;
  std::snprintf(line, sizeof line, "%-34s %5s %7s %7s %7s %9s\n", "class", "n", "top1", "top3", "circ2", "radius");
  out += line;
  for (const auto& [k, s] : stats) {
    auto pct = [&](int v) { return 100.0 * v / std::max(1, s.n); };
    std::snprintf(line, sizeof line, "%-34s %5d %6.1f%% %6.1f%% %6.1f%% %8.1f%%%s\n", k.c_str(), s.n, pct(s.top1),
                  pct(s.top3_intended), pct(s.top2_circle), pct(s.radius_ok), s.errors ? " (errors!)" : "");
    out += line;
  }
  return out;
}

}  // namespace tapeline::test
