// Instrument-panel generator. See panel_generator.hpp for what it models and what it does not.
//
// CAD-like meshing: a grid in (x, y) whose rows sit on every base-profile feature (crease, fillet
// boundaries, fillet strips chosen by a chord tolerance); then each step's feature curves and fillet strips
// are embedded one level set at a time: grid vertices close to the level set are snapped onto it (when
// that keeps their triangles well shaped), the rest of the crossings split their edges at the exact root,
// and crossed triangles are re-triangulated. Every vertex lies exactly on the analytic surface.
#include "tapeline/geometry/mesh/panel_generator.hpp"

#include "level_set_cut.hpp"

#include "tapeline/geometry/mesh/mesh_io.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <unordered_map>

namespace tapeline::geometry {
namespace {

using mesh_steps::cut_level_set;
using mesh_steps::Domain;

constexpr double kPi = std::numbers::pi;
double rad(double deg) { return deg * kPi / 180.0; }
// Spacing of ground-truth polyline samples (mm): fine enough that the polyline is the curve for any
// tolerance the tests use (0.01 mm on the mesh, 0.5 mm matching).
constexpr double kTruthSpacing = 0.5;
// Grid spacing is capped at this fraction of the tightest plan-view radius of any isoline, so a curved
// isoline cannot cross one grid edge twice (marching would miss both crossings).
constexpr double kMaxGridToCurveRadius = 0.5;
// Radial rays reach this far (mm) beyond a corner band's inner and outer isolines.
constexpr double kRayBandMargin = 1.0;

// ----- step profile ----------------------------------------------------------------------------------------
struct Profile {
  double L, g, r0, r1, tA, hA, tB, w;
};
Profile profile(const PanelStep& s) {
  Profile p{};
  p.L = std::abs(s.rise);
  p.g = rad(s.wall_angle_deg);
  p.r0 = s.outer_radius;
  p.r1 = s.inner_radius;
  p.tA = p.r0 * std::sin(p.g);
  p.hA = p.r0 * (1 - std::cos(p.g));
  p.w = (p.r0 + p.r1) * std::sin(p.g) + (p.L - (p.r0 + p.r1) * (1 - std::cos(p.g))) / std::tan(p.g);
  p.tB = p.w - p.r1 * std::sin(p.g);
  return p;
}
double profile_height(const Profile& p, double t) {
  if (t <= 0) return 0;
  if (t < p.tA) return p.r0 - std::sqrt(std::max(p.r0 * p.r0 - t * t, 0.0));
  if (t < p.tB) return p.hA + (t - p.tA) * std::tan(p.g);
  if (t < p.w) {
    const double u = p.w - t;
    return p.L - (p.r1 - std::sqrt(std::max(p.r1 * p.r1 - u * u, 0.0)));
  }
  return p.L;
}
double sdf_rounded_rect(glm::dvec2 p, const PanelStep& s) {
  const glm::dvec2 q = glm::abs(p - s.center) - (s.half_size - s.corner_radius);
  return glm::length(glm::max(q, 0.0)) + std::min(std::max(q.x, q.y), 0.0) - s.corner_radius;
}

// ----- base profile ----------------------------------------------------------------------------------------
double base_depth(const PanelDesign& d, double y) {
  if (y <= d.crease_y) return (d.crease_y - y) * std::tan(rad(d.knee_angle_deg));
  if (y <= d.top_fillet_y) return 0.0;
  const double R = d.top_fillet_radius, th = rad(d.top_angle_deg);
  const double ye = d.top_fillet_y + R * std::sin(th);
  if (y <= ye) {
    const double u = y - d.top_fillet_y;
    return R - std::sqrt(std::max(R * R - u * u, 0.0));
  }
  return R * (1 - std::cos(th)) + (y - ye) * std::tan(th);
}

// Number of equal angle steps so that the chord sagitta of an arc of radius r stays below tol.
int arc_steps(double r, double angle, double tol) {
  if (r <= 0) return 0;
  const double max_step = 2.0 * std::acos(std::max(1.0 - tol / r, -1.0));
  return std::max(1, int(std::ceil(angle / std::max(max_step, 1e-6))));
}

// Level-set values t (distance inward from a step's outline) of every curve to embed, with a flag for
// the four feature boundaries.
struct Iso {
  double t;
  bool feature;
  const char* role;
  double radius;
};
std::vector<Iso> step_isolines(const PanelStep& s, double tol) {
  const Profile p = profile(s);
  std::vector<Iso> out;
  const int nA = arc_steps(p.r0, p.g, tol), nB = arc_steps(p.r1, p.g, tol);
  out.push_back({0.0, true, p.r0 > 0 ? "outer_start" : "outer_edge", p.r0});
  if (p.r0 > 0) {
    for (int k = 1; k < nA; ++k) out.push_back({p.r0 * std::sin(p.g * k / nA), false, "", p.r0});
    out.push_back({p.tA, true, "outer_end", p.r0});
  }
  if (p.r1 > 0) {
    out.push_back({p.tB, true, "inner_start", p.r1});
    for (int k = nB - 1; k >= 1; --k) out.push_back({p.w - p.r1 * std::sin(p.g * k / nB), false, "", p.r1});
  }
  out.push_back({p.w, true, p.r1 > 0 ? "inner_end" : "inner_edge", p.r1});
  return out;
}

struct Rng {
  std::mt19937_64 gen;
  explicit Rng(uint64_t seed) : gen(seed) {}
  double uniform() { return double(gen() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1), exact across platforms
  double normal() {  // Box-Muller: the standard library's distributions differ between implementations
    const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
};

struct Rows {
  std::vector<double> y;
  std::vector<uint8_t> feature;  // row lies on a base feature (locked)
};

Rows make_rows(const PanelDesign& d, double h, double outline_tol) {
  const double R = d.top_fillet_radius, th = rad(d.top_angle_deg);
  std::vector<std::pair<double, bool>> must{{0.0, true}, {d.crease_y, true}, {d.top_fillet_y, true}, {d.height, true}};
  const int n = arc_steps(R, th, outline_tol);
  for (int k = 1; k <= n; ++k) must.push_back({d.top_fillet_y + R * std::sin(th * k / n), true});
  std::sort(must.begin(), must.end());
  Rows rows;
  for (size_t i = 0; i + 1 < must.size(); ++i) {
    const double y0 = must[i].first, y1 = must[i + 1].first;
    rows.y.push_back(y0);
    rows.feature.push_back(1);
    const double len = std::hypot(y1 - y0, base_depth(d, y1) - base_depth(d, y0));
    const int steps = std::max(1, int(std::lround(len / h)));
    for (int k = 1; k < steps; ++k) {
      rows.y.push_back(y0 + (y1 - y0) * k / steps);
      rows.feature.push_back(0);
    }
  }
  rows.y.push_back(must.back().first);
  rows.feature.push_back(1);
  return rows;
}

std::vector<glm::dvec2> rounded_rect_samples(const PanelStep& s, double t) {
  // Offset outline at distance t inside: half-size b - t, corner radius rc - t. Counter-clockwise.
  const glm::dvec2 b = s.half_size - t;
  const double rc = s.corner_radius - t;
  std::vector<glm::dvec2> pts;
  const glm::dvec2 inner = b - rc;  // corner centres at ±inner
  const std::array<glm::dvec2, 4> centres{glm::dvec2(inner.x, -inner.y), glm::dvec2(inner.x, inner.y),
                                          glm::dvec2(-inner.x, inner.y), glm::dvec2(-inner.x, -inner.y)};
  for (int c = 0; c < 4; ++c) {
    const double a0 = -kPi / 2 + c * kPi / 2;
    const int na = std::max(2, int(std::ceil(rc * kPi / 2 / kTruthSpacing)));
    for (int k = 0; k < na; ++k) {
      const double a = a0 + (kPi / 2) * k / na;
      pts.push_back(s.center + centres[size_t(c)] + rc * glm::dvec2(std::cos(a), std::sin(a)));
    }
    // straight side to the next corner
    const double a1 = a0 + kPi / 2;
    const glm::dvec2 from = s.center + centres[size_t(c)] + rc * glm::dvec2(std::cos(a1), std::sin(a1));
    const glm::dvec2 to = s.center + centres[size_t((c + 1) % 4)] + rc * glm::dvec2(std::cos(a1), std::sin(a1));
    const int ns = std::max(1, int(std::ceil(glm::length(to - from) / kTruthSpacing)));
    for (int k = 0; k < ns; ++k) pts.push_back(from + (to - from) * (double(k) / ns));
  }
  return pts;
}

tl::expected<void, std::string> check_design(const PanelDesign& d) {
  if (!(d.width > 0 && d.height > 0)) return tl::unexpected(std::string("panel width and height must be positive"));
  if (!(0 < d.crease_y && d.crease_y < d.top_fillet_y && d.top_fillet_y < d.height))
    return tl::unexpected(std::string("need 0 < crease_y < top_fillet_y < height"));
  for (const auto& s : d.steps) {
    const Profile p = profile(s);
    if (p.L < (p.r0 + p.r1) * (1 - std::cos(p.g)))
      return tl::unexpected("step " + s.name + ": rise too small for its fillet radii");
    if (s.corner_radius <= p.w)
      return tl::unexpected("step " + s.name + ": corner radius must exceed the wall width " + std::to_string(p.w) +
                            " mm");
    if (s.center.y - s.half_size.y <= d.crease_y || s.center.y + s.half_size.y >= d.top_fillet_y)
      return tl::unexpected("step " + s.name + ": must lie on the main face between the crease and the top fillet");
  }
  return {};
}

}  // namespace

const char* to_string(FeatureType t) {
  switch (t) {
    case FeatureType::sharp: return "sharp";
    case FeatureType::fillet_boundary: return "fillet_boundary";
    case FeatureType::outline: return "outline";
  }
  return "?";
}

PanelDesign default_panel_design() {
  PanelDesign d;
  // Cluster hood: a plateau towards the driver, the instrument cluster recessed into it.
  // the design table, one step per statement
  // clang-format off
  d.steps.push_back({.name = "cluster_hood", .center = {-370, 220}, .half_size = {200, 85}, .corner_radius = 60,
                     .rise = 45, .wall_angle_deg = 70, .outer_radius = 6, .inner_radius = 12});
  d.steps.push_back({.name = "cluster_recess", .center = {-370, 220}, .half_size = {150, 50}, .corner_radius = 40,
                     .rise = -40, .wall_angle_deg = 75, .outer_radius = 5, .inner_radius = 4});
  d.steps.push_back({.name = "centre_stack", .center = {20, 215}, .half_size = {110, 95}, .corner_radius = 45,
                     .rise = 25, .wall_angle_deg = 65, .outer_radius = 5, .inner_radius = 8});
  // clang-format on
  return d;
}

double panel_depth(const PanelDesign& d, double x, double y) {
  double z = base_depth(d, y);
  for (const auto& s : d.steps) {
    const Profile p = profile(s);
    const double t = -sdf_rounded_rect({x, y}, s);
    const double h = profile_height(p, t);
    z += s.rise > 0 ? -h : h;
  }
  return z;
}

glm::dvec3 panel_point(const PanelDesign& d, double x, double y) { return {x, y, -panel_depth(d, x, y)}; }

double distance_to_panel(const PanelDesign& d, const glm::dvec3& p) {
  // Minimise |(x, y, z(x, y)) - p|² over (x, y) by Gauss-Newton with numerical derivatives.
  glm::dvec2 q(p.x, p.y);
  auto point = [&](glm::dvec2 a) { return panel_point(d, a.x, a.y); };
  double best = glm::length(point(q) - p);
  for (int it = 0; it < 30; ++it) {
    const double e = 1e-5;
    const glm::dvec3 s = point(q);
    const glm::dvec3 sx = (point(q + glm::dvec2(e, 0)) - point(q - glm::dvec2(e, 0))) / (2 * e);
    const glm::dvec3 sy = (point(q + glm::dvec2(0, e)) - point(q - glm::dvec2(0, e))) / (2 * e);
    const glm::dvec3 r = s - p;
    const double a = glm::dot(sx, sx), b = glm::dot(sx, sy), c = glm::dot(sy, sy);
    const double gx = glm::dot(sx, r), gy = glm::dot(sy, r);
    const double det = a * c - b * b;
    if (std::abs(det) < 1e-30) break;
    glm::dvec2 step((c * gx - b * gy) / det, (a * gy - b * gx) / det);
    double lambda = 1.0;
    bool improved = false;
    for (int ls = 0; ls < 12; ++ls, lambda *= 0.5) {
      const glm::dvec2 cand = q - lambda * step;
      const double dist = glm::length(point(cand) - p);
      if (dist < best) {
        best = dist;
        q = cand;
        improved = true;
        break;
      }
    }
    if (!improved || glm::length(step) < 1e-12) break;
  }
  return best;
}

namespace {
tl::expected<GeneratedPanel, std::string> generate_once(const PanelDesign& design, const GenerateOptions& opt);
}  // namespace

tl::expected<GeneratedPanel, std::string> generate_panel(const PanelDesign& design, const GenerateOptions& opt) {
  if (opt.triangulation == Triangulation::scan || !opt.relax_to_fit) return generate_once(design, opt);
  // A CAD-like tessellation has a floor set by its chord tolerances; below it, relax them stepwise (and say
  // so in the result) rather than refuse a smaller panel.
  tl::expected<GeneratedPanel, std::string> last = tl::unexpected(std::string("no attempt"));
  for (double factor : {1.0, 2.0, 4.0, 8.0, 16.0}) {
    GenerateOptions o = opt;
    o.outline_chord_tolerance_mm *= factor;
    o.fillet_chord_tolerance_mm *= factor;
    o.feature_chord_tolerance_mm *= factor;
    last = generate_once(design, o);
    if (last) {
      last->used = o;
      return last;
    }
  }
  return last;
}

namespace {
// The jittered (scan) or regular (CAD-like) grid over the design's rows at spacing h, two triangles a cell.
Domain grid_domain(const PanelDesign& design, const GenerateOptions& opt, double h, Rows& rows, size_t& nx) {
  const double W = design.width, x0 = -0.5 * W;
  Domain D;
  rows = make_rows(design, h, opt.outline_chord_tolerance_mm);
  nx = std::max<size_t>(2, size_t(std::lround(W / h)));
  const size_t ny = rows.y.size();
  Rng rng(opt.seed);
  D.p.reserve(nx * ny * 11 / 10);
  for (size_t j = 0; j < ny; ++j)
    for (size_t i = 0; i <= nx; ++i) {
      glm::dvec2 q(x0 + W * double(i) / double(nx), rows.y[j]);
      const bool boundary = i == 0 || i == nx || j == 0 || j + 1 == ny;
      if (opt.triangulation == Triangulation::scan && !boundary) {
        const double gy = std::min(rows.y[j] - rows.y[j - 1], rows.y[j + 1] - rows.y[j]);
        q.x += (rng.uniform() - 0.5) * 0.6 * (W / double(nx));
        q.y += (rng.uniform() - 0.5) * 0.6 * gy;
      }
      D.p.push_back(q);
      D.locked.push_back(boundary || (opt.triangulation == Triangulation::cad && rows.feature[j]) ? 1 : 0);
    }
  auto id = [&](size_t i, size_t j) { return uint32_t(j * (nx + 1) + i); };
  for (size_t j = 0; j + 1 < ny; ++j)
    for (size_t i = 0; i < nx; ++i) {
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), e = id(i, j + 1);
      const bool diag = opt.triangulation == Triangulation::scan ? (rng.uniform() < 0.5) : ((i + j) % 2 == 0);
      if (diag) {
        D.t.push_back({a, b, c});
        D.t.push_back({a, c, e});
      } else {
        D.t.push_back({a, b, e});
        D.t.push_back({b, c, e});
      }
    }
  return D;
}

// CAD-like: radial rays through each rounded corner's band first, so the isolines cut afterwards get
// vertices (exactly on the curve) at most ray-spacing apart there.
void embed_corner_rays(Domain& D, const PanelDesign& design, const GenerateOptions& opt, double h) {
  for (const auto& s : design.steps) {
    const Profile pr = profile(s);
    const double rho_out = s.corner_radius, rho_in = s.corner_radius - pr.w;
    const double dtheta = std::sqrt(8.0 * opt.feature_chord_tolerance_mm / rho_out);
    const int n = std::max(2, int(std::ceil((kPi / 2) / dtheta)));
    const glm::dvec2 inner = s.half_size - s.corner_radius;
    for (int c = 0; c < 4; ++c) {
      const glm::dvec2 centre =
          s.center + glm::dvec2(c == 0 || c == 1 ? inner.x : -inner.x, c == 1 || c == 2 ? inner.y : -inner.y);
      const double a0 = -kPi / 2 + c * kPi / 2;
      const double lo = std::max(rho_in - kRayBandMargin, 0.0), hi = rho_out + kRayBandMargin;
      // Every triangle a ray of this corner can touch (or neighbour): the corner's band, widened by 2h.
      std::vector<uint32_t> corner_tris;
      for (uint32_t k = 0; k < D.t.size(); ++k) {
        const auto& t = D.t[k];
        const glm::dvec2 r = (D.p[t[0]] + D.p[t[1]] + D.p[t[2]]) / 3.0 - centre;
        const double len = glm::length(r);
        if (len > lo - 2 * h && len < hi + 2 * h) corner_tris.push_back(k);
      }
      for (int k = 0; k <= n; ++k) {  // k = 0 and n: the junctions with the straight sides
        const double a = a0 + (kPi / 2) * k / n;
        const glm::dvec2 dir(std::cos(a), std::sin(a)), nrm(-dir.y, dir.x);
        auto phi = [centre, nrm](glm::dvec2 q) { return glm::dot(q - centre, nrm); };
        // Triangles near this ray inside the band: no triangle is larger than ~h, so any that the ray
        // crosses has its centroid within that angular window.
        const double window = 1.5 * h / std::max(lo, 1.0) + dtheta;
        auto region = [centre, dir, a, lo, hi, window](glm::dvec2 q) {
          const glm::dvec2 r = q - centre;
          const double len = glm::length(r);
          if (len < lo || len > hi || glm::dot(r, dir) <= 0) return false;
          double ang = std::atan2(r.y, r.x) - a;
          while (ang < -kPi) ang += 2 * kPi;
          while (ang > kPi) ang -= 2 * kPi;
          return std::abs(ang) < window;
        };
        cut_level_set(D, phi, opt.snap_fraction, h, region, &corner_tris);
      }
    }
  }
}

// CAD-like: every step's isolines (fillet boundaries, creases) cut into the domain.
void embed_isolines(Domain& D, const PanelDesign& design, const GenerateOptions& opt, double h) {
  for (const auto& s : design.steps)
    for (const auto& iso : step_isolines(s, opt.fillet_chord_tolerance_mm)) {
      const PanelStep* sp = &s;
      const double t = iso.t;
      cut_level_set(
          D, [sp, t](glm::dvec2 q) { return sdf_rounded_rect(q, *sp) + t; }, opt.snap_fraction, h);
    }
}

// Scan: small holes, punched as unions of vertex stars so their rims stay manifold; returns the faces to drop.
std::vector<uint8_t> punch_holes(const Domain& D, const PanelDesign& design, const GenerateOptions& opt, double h,
                                 Rng& rng) {
  const double W = design.width, H = design.height, x0 = -0.5 * W;
  std::vector<uint8_t> drop(D.t.size(), 0);
  for (int k = 0; k < opt.scan_holes; ++k) {
    const glm::dvec2 c(x0 + 60 + rng.uniform() * (W - 120), 30 + rng.uniform() * (H - 60));
    const double r = h * (1.0 + rng.uniform());
    std::vector<uint8_t> in(D.p.size(), 0);
    for (size_t v = 0; v < D.p.size(); ++v) in[v] = glm::length(D.p[v] - c) < r;
    for (size_t f = 0; f < D.t.size(); ++f)
      if (in[D.t[f][0]] || in[D.t[f][1]] || in[D.t[f][2]]) drop[f] = 1;
  }
  return drop;
}

// The domain lifted onto the design's surface (scan: with noise along the normal), dropped faces left out.
TriangleSoup lift_soup(const Domain& D, const std::vector<uint8_t>& drop, const PanelDesign& design,
                       const GenerateOptions& opt, Rng& rng) {
  TriangleSoup soup;
  soup.points.resize(D.p.size());
  for (size_t v = 0; v < D.p.size(); ++v) {
    const glm::dvec2 q = D.p[v];
    glm::dvec3 p = panel_point(design, q.x, q.y);
    if (opt.triangulation == Triangulation::scan && opt.scan_noise_mm > 0) {
      const double e = 1e-4;
      const double zx = (panel_depth(design, q.x + e, q.y) - panel_depth(design, q.x - e, q.y)) / (2 * e);
      const double zy = (panel_depth(design, q.x, q.y + e) - panel_depth(design, q.x, q.y - e)) / (2 * e);
      p += glm::normalize(glm::dvec3(zx, zy, 1.0)) * (opt.scan_noise_mm * rng.normal());  // towards the driver
    }
    soup.points[v] = p;
  }
  for (size_t f = 0; f < D.t.size(); ++f) {
    if (drop[f]) continue;
    const auto& t = D.t[f];
    soup.triangles.push_back(t);  // counter-clockwise in (x, y): the normal faces +z, the driver
  }
  return soup;
}

// Ground truth: the base's crease and fillet lines, each step's feature isolines, the outline.
void truth_curves(const PanelDesign& design, const GenerateOptions& opt, GeneratedPanel& out, int& next_id) {
  const double W = design.width, H = design.height, x0 = -0.5 * W;
  auto lift = [&](glm::dvec2 q) { return panel_point(design, q.x, q.y); };
  auto hline = [&](double y, FeatureType type, const std::string& source, double radius) {
    TruthCurve c{next_id++, type, false, source, radius, {}};
    const int n = int(std::ceil(W / kTruthSpacing));
    for (int k = 0; k <= n; ++k) c.points.push_back(lift({x0 + W * k / n, y}));
    out.curves.push_back(std::move(c));
  };
  hline(design.crease_y, FeatureType::sharp, "base:crease", 0.0);
  hline(design.top_fillet_y, FeatureType::fillet_boundary, "base:top_fillet_start", design.top_fillet_radius);
  hline(design.top_fillet_y + design.top_fillet_radius * std::sin(rad(design.top_angle_deg)),
        FeatureType::fillet_boundary, "base:top_fillet_end", design.top_fillet_radius);
  for (const auto& s : design.steps)
    for (const auto& iso : step_isolines(s, opt.fillet_chord_tolerance_mm)) {
      if (!iso.feature) continue;
      TruthCurve c{next_id++,  iso.radius > 0 ? FeatureType::fillet_boundary : FeatureType::sharp,
                   true,       s.name + ":" + iso.role,
                   iso.radius, {}};
      for (const auto& q : rounded_rect_samples(s, iso.t)) c.points.push_back(lift(q));
      out.curves.push_back(std::move(c));
    }
  {
    TruthCurve c{next_id++, FeatureType::outline, true, "outline", 0.0, {}};
    const std::array<glm::dvec2, 4> corners{glm::dvec2(x0, 0), glm::dvec2(-x0, 0), glm::dvec2(-x0, H),
                                            glm::dvec2(x0, H)};
    for (int e = 0; e < 4; ++e) {
      const glm::dvec2 a = corners[size_t(e)], b = corners[size_t((e + 1) % 4)];
      const int n = int(std::ceil(glm::length(b - a) / kTruthSpacing));
      for (int k = 0; k < n; ++k) c.points.push_back(lift(a + (b - a) * (double(k) / n)));
    }
    out.curves.push_back(std::move(c));
  }
}

// Scan: each hole's rim as cut (the mesh's boundary loops other than the outline), noise-free. The mesh holds
// the referenced soup vertices in order (build_mesh_into drops the hole's inner ones).
void hole_rims(const Domain& D, const std::vector<uint8_t>& drop, const PanelDesign& design, GeneratedPanel& out,
               int& next_id) {
  auto lift = [&](glm::dvec2 q) { return panel_point(design, q.x, q.y); };
  std::vector<size_t> domain_of;  // mesh vertex -> domain point
  {
    std::vector<uint8_t> used(D.p.size(), 0);
    for (size_t f = 0; f < D.t.size(); ++f)
      if (!drop[f])
        for (auto v : D.t[f]) used[v] = 1;
    for (size_t v = 0; v < D.p.size(); ++v)
      if (used[v]) domain_of.push_back(v);
  }
  std::vector<uint8_t> seen(out.mesh.n_halfedges(), 0);
  std::vector<std::vector<glm::dvec3>> loops;
  for (auto h0 : out.mesh.halfedges()) {
    if (!out.mesh.is_boundary(h0) || seen[size_t(h0.idx())]) continue;
    std::vector<glm::dvec3> loop;
    bool mapped = true;
    auto he = h0;
    do {
      seen[size_t(he.idx())] = 1;
      const auto v = size_t(out.mesh.from_vertex_handle(he).idx());
      mapped = mapped && v < domain_of.size();
      if (mapped) loop.push_back(lift(D.p[domain_of[v]]));
      he = out.mesh.next_halfedge_handle(he);
    } while (he != h0 && loop.size() <= out.mesh.n_halfedges());
    if (mapped) loops.push_back(std::move(loop));
  }
  // The outline is the longest loop.
  auto length = [](const std::vector<glm::dvec3>& l) {
    double s = 0.0;
    for (size_t i = 0; i < l.size(); ++i) s += glm::length(l[(i + 1) % l.size()] - l[i]);
    return s;
  };
  size_t outline = 0;
  double longest = 0.0;
  for (size_t i = 0; i < loops.size(); ++i)
    if (const double l = length(loops[i]); l > longest) {
      longest = l;
      outline = i;
    }
  for (size_t i = 0; i < loops.size(); ++i)
    if (i != outline)
      out.curves.push_back({next_id++, FeatureType::outline, true, "hole_rim", 0.0, std::move(loops[i])});
}

tl::expected<GeneratedPanel, std::string> generate_once(const PanelDesign& design, const GenerateOptions& opt) {
  if (auto ok = check_design(design); !ok) return tl::unexpected(ok.error());
  if (opt.target_faces < 200 || opt.target_faces > 50'000'000)
    return tl::unexpected("target faces " + std::to_string(opt.target_faces) + " is outside 200..50,000,000");
  if (!(opt.scan_noise_mm >= 0 && opt.scan_noise_mm < 5))
    return tl::unexpected(std::string("scan noise must be in [0, 5) mm"));

  const double W = design.width, H = design.height;
  // Grid spacing: start from the plain grid estimate and correct for the extra faces the cuts add.
  double h = std::sqrt(2.0 * W * H * 1.2 / double(opt.target_faces));
  double h_cap = 1e300;
  if (opt.triangulation == Triangulation::cad)
    for (const auto& s : design.steps)
      h_cap = std::min(h_cap, kMaxGridToCurveRadius * (s.corner_radius - profile(s).w));
  h = std::min(h, h_cap);
  GeneratedPanel out;
  out.design = design;
  Domain D;
  Rows rows;
  size_t nx = 0;
  double used_h = h;
  for (int pass = 0; pass < 8; ++pass) {
    used_h = h;
    D = grid_domain(design, opt, h, rows, nx);
    if (opt.triangulation == Triangulation::cad) {
      embed_corner_rays(D, design, opt, h);
      embed_isolines(D, design, opt, h);
    }
    const double ratio = double(D.t.size()) / double(opt.target_faces);
    if (std::abs(ratio - 1.0) < 0.02 || pass == 7) break;
    h = std::min(h * std::pow(ratio, 0.6), h_cap);  // damped: fixed rows and refinement are not quadratic in 1/h
    if (h == h_cap && used_h == h_cap) break;       // the design needs at least this many faces
  }
  h = used_h;
  if (double(D.t.size()) > 1.05 * double(opt.target_faces))
    return tl::unexpected("a feature-aligned CAD-like tessellation of this design at these tolerances needs at least " +
                          std::to_string(D.t.size()) + " faces (asked for " + std::to_string(opt.target_faces) +
                          "); ask for more faces, relax the chord tolerances, or use the scan triangulation");
  out.grid_columns = nx;
  out.grid_rows = rows.y.size();
  out.grid_spacing_mm = h;

  Rng rng(opt.seed ^ 0x9e3779b97f4a7c15ull);
  const std::vector<uint8_t> drop = opt.triangulation == Triangulation::scan ? punch_holes(D, design, opt, h, rng)
                                                                             : std::vector<uint8_t>(D.t.size(), 0);
  TriangleSoup soup = lift_soup(D, drop, design, opt, rng);
  auto built = build_mesh_into(std::move(soup), out.mesh, {}, "generated panel");
  if (!built) return tl::unexpected(built.error());
  out.mesh.axes = Axes{.forward = {0, 0, -1}, .up = {0, 1, 0}};

  int next_id = 0;
  truth_curves(design, opt, out, next_id);
  if (opt.triangulation == Triangulation::scan && opt.scan_holes > 0) hole_rims(D, drop, design, out, next_id);
  out.used = opt;
  return out;
}
}  // namespace

namespace {
nlohmann::ordered_json design_json(const PanelDesign& d) {
  nlohmann::ordered_json j;
  j["kind"] = "tapeline-panel-heightfield-v1";
  j["width"] = d.width;
  j["height"] = d.height;
  j["crease_y"] = d.crease_y;
  j["knee_angle_deg"] = d.knee_angle_deg;
  j["top_fillet_y"] = d.top_fillet_y;
  j["top_fillet_radius"] = d.top_fillet_radius;
  j["top_angle_deg"] = d.top_angle_deg;
  j["steps"] = nlohmann::ordered_json::array();
  for (const auto& s : d.steps)
    j["steps"].push_back({{"name", s.name},
                          {"center", {s.center.x, s.center.y}},
                          {"half_size", {s.half_size.x, s.half_size.y}},
                          {"corner_radius", s.corner_radius},
                          {"rise", s.rise},
                          {"wall_angle_deg", s.wall_angle_deg},
                          {"outer_radius", s.outer_radius},
                          {"inner_radius", s.inner_radius}});
  return j;
}
}  // namespace

std::string ground_truth_json(const GeneratedPanel& panel, const GenerateOptions& opt) {
  nlohmann::ordered_json j;
  j["units"] = "mm";
  j["axes"] = {{"right", {1, 0, 0}}, {"up", {0, 1, 0}}, {"forward", {0, 0, -1}}};
  j["generator"] = {{"target_faces", opt.target_faces},
                    {"seed", opt.seed},
                    {"triangulation", opt.triangulation == Triangulation::cad ? "cad" : "scan"},
                    {"scan_noise_mm", opt.scan_noise_mm},
                    {"faces", panel.mesh.n_faces()},
                    {"outline_chord_tolerance_mm", panel.used.outline_chord_tolerance_mm},
                    {"fillet_chord_tolerance_mm", panel.used.fillet_chord_tolerance_mm},
                    {"feature_chord_tolerance_mm", panel.used.feature_chord_tolerance_mm},
                    {"vertices", panel.mesh.n_vertices()},
                    {"grid_spacing_mm", panel.grid_spacing_mm}};
  j["surface"] = design_json(panel.design);
  j["curves"] = nlohmann::ordered_json::array();
  for (const auto& c : panel.curves) {
    nlohmann::ordered_json jc;
    jc["id"] = c.id;
    jc["type"] = to_string(c.type);
    jc["closed"] = c.closed;
    jc["source"] = c.source;
    jc["fillet_radius"] = c.fillet_radius;
    auto& pts = jc["points"] = nlohmann::ordered_json::array();
    for (const auto& p : c.points) pts.push_back({p.x, p.y, p.z});
    j["curves"].push_back(std::move(jc));
  }
  return j.dump(1);
}

tl::expected<PanelDesign, std::string> design_from_json(const std::string& text) try {
  auto j = nlohmann::json::parse(text);
  const auto& s = j.contains("surface") ? j["surface"] : j;
  if (s.value("kind", "") != "tapeline-panel-heightfield-v1")
    return tl::unexpected(std::string("not a tapeline panel surface"));
  PanelDesign d;
  d.width = s.at("width");
  d.height = s.at("height");
  d.crease_y = s.at("crease_y");
  d.knee_angle_deg = s.at("knee_angle_deg");
  d.top_fillet_y = s.at("top_fillet_y");
  d.top_fillet_radius = s.at("top_fillet_radius");
  d.top_angle_deg = s.at("top_angle_deg");
  for (const auto& js : s.at("steps")) {
    PanelStep st;
    st.name = js.at("name");
    st.center = {js.at("center")[0], js.at("center")[1]};
    st.half_size = {js.at("half_size")[0], js.at("half_size")[1]};
    st.corner_radius = js.at("corner_radius");
    st.rise = js.at("rise");
    st.wall_angle_deg = js.at("wall_angle_deg");
    st.outer_radius = js.at("outer_radius");
    st.inner_radius = js.at("inner_radius");
    d.steps.push_back(st);
  }
  if (auto ok = check_design(d); !ok) return tl::unexpected(ok.error());
  return d;
} catch (const std::exception& e) {
  return tl::unexpected(std::string("panel surface JSON: ") + e.what());
}

tl::expected<void, std::string> write_generated_panel(const GeneratedPanel& panel, const GenerateOptions& opt,
                                                      const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return tl::unexpected(dir + ": cannot create folder (" + ec.message() + ")");
  if (auto ok = save_mesh(panel.mesh, (fs::path(dir) / "panel.ply").string()); !ok) return ok;
  return write_text_atomic((fs::path(dir) / "ground_truth.json").string(), ground_truth_json(panel, opt) + "\n");
}

}  // namespace tapeline::geometry
