// Cross-section re-location of the scan path's border points (see cross_section.hpp).
#include "cross_section.hpp"

#include "feature_common.hpp"
#include "parallel_blocks.hpp"
#include "section_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>

namespace tapeline::geometry::feature_steps {

using detail::parallel_blocks;
using detail::worker_count;

namespace {

// The cross-section is redone across the feature's axis when the border's direction is off it by more than
// this (a degree or two changes little; zig-zag borders are off by 10-30°).
constexpr double kSectionTiltDeg = 2.0;
// A point between two fitted ones (FeatureOptions::fit_stride) is taken midway between them only where each of them
// lies within this of the line through its neighbours, mm: half the spike filter's 0.5 mm (a fitted point that far
// off is a spike's start; the midpoint is then off by at most this, the chord's own sagitta aside: 0.05 mm over
// 2 mm on a 10 mm bend). On the 1M-face scan 0.05 mm interpolates a tenth of the points between, 0.25 mm 28 %.
constexpr double kStraightMm = 0.25;
// Ramps narrower than this many sharp widths (or median edges, whichever is more) are checked for a crease
// by the position fit (a crease smears over about one face).
constexpr double kCreaseCheckFactor = 3.0;
// A narrow ramp is a fillet only when the arc fits its section significantly better than a sharp corner: F
// statistic above this (F(1, n) at 99%: 6.6). Noise lets a crease's fit choose a radius of a millimetre or
// two at 2 mm edges.
constexpr double kArcSignificance = 6.6;
// An arc no longer than this many of the local faces' longest edges cannot be told from a crease bevelled
// by the faces that straddle it.
constexpr double kBevelEdges = 2.0;
// A fillet found across a flat from a far boundary is a new one when it starts at least this far from it,
// mm (nearer, it is the far boundary found again).
constexpr double kPlateauMinMm = 1.0;
// The gathered cylinder is this much wider than the windows it holds (their frames are orthonormal to
// rounding, ~1e-16 relative: the slack only has to exceed that at a window's size), mm and mm².
constexpr double kWindowSlackMm = 1e-6, kWindowSlackMm2 = 1e-6;
// Border points handed to a thread at a time.
constexpr std::size_t kRefineBlock = 64;

}  // namespace

// One per thread (on cache lines of its own): the fits' working storage.
struct alignas(64) CrossSectionScratch {
  std::vector<double> bw, bt, btt;            // per profile bin: area, area · sin θ, area · sin² θ
  std::array<std::vector<double>, 6> prefix;  // their prefix sums (and of area · s, area · s², area · s · sin θ)
  std::vector<glm::dvec3> section;            // (s, h, area) of the faces in the cross-section window
  std::vector<uint32_t> section_faces, section_vertices;  // faces (their indices) and vertices of the section
  std::vector<uint32_t> in_window;                        // the section window's faces: indices into the records
  std::vector<glm::dvec3> vsection;                       // (s, h, 1) of the section faces' vertices (on the surface)
  std::vector<uint32_t> vertex_stamp;                     // per mesh vertex: the vertex_round it was last listed in
  uint32_t vertex_round = 0;
  double local_face_mm = 0.0;  // the longest edge of the faces around local_face_at, mm
  glm::dvec3 local_face_at{0.0};
  bool local_face_valid = false;
  const ClosestPointIndex* closest = nullptr;  // the mesh's: the fitted points are placed on it
};
using Scratch = CrossSectionScratch;

CrossSection::CrossSection(const PanelMesh& mesh, const FaceTables& faces, const ScanTables& scan,
                           const FeatureOptions& o)
    : m_mesh(mesh), m_faces(faces), m_scan(scan), m_o(o) {
  const double rho = scan.rho;
  const std::size_t nf = faces.normal.size();
  const auto& alive = faces.alive;
  const auto& fc = scan.centroid;
  m_w = o.profile_half_width_mm > 0 ? o.profile_half_width_mm : std::max(4.0 * rho, 6.0);
  m_along = std::max(rho, 1.0);
  m_bin = o.profile_bin_mm;
  m_nbins = std::max(4, int(std::ceil(2.0 * m_w / m_bin)));
  m_inv_ramp.assign(std::size_t(m_nbins) + 1, 0.0);
  for (std::size_t k = 1; k < m_inv_ramp.size(); ++k) m_inv_ramp[k] = 1.0 / (double(k) * m_bin);
  glm::dvec3 lo(kInf), hi(-kInf);
  for (std::size_t i = 0; i < nf; ++i)
    if (alive[i]) {
      lo = glm::min(lo, fc[i]);
      hi = glm::max(hi, fc[i]);
    }
  // Cells of half a window: a gather's box (p ± W) meets fewer faces outside it than with cells of a whole one.
  m_centroid_grid.build(nf, lo, hi, 0.5 * m_w,
                        [&](std::size_t i, glm::dvec3& a, glm::dvec3& b) { a = b = alive[i] ? fc[i] : lo; });
  // The live faces' data in the grid's order: a gather reads its cells' faces from one stretch of memory.
  const auto& grid = m_centroid_grid;
  m_cell_start.assign(grid.start.size(), 0);
  m_records.reserve(grid.items.size());
  for (std::size_t k = 0; k + 1 < grid.start.size(); ++k) {
    m_cell_start[k] = uint32_t(m_records.size());
    for (auto i = grid.start[k]; i < grid.start[k + 1]; ++i) {
      const uint32_t f = grid.items[i];
      if (alive[f])
        m_records.push_back({.centroid = fc[f],
                             .normal = faces.normal[f],
                             .area = faces.area[f],
                             .longest_edge = scan.longest_edge[f],
                             .face = f});
    }
  }
  m_cell_start.back() = uint32_t(m_records.size());
  for (const FaceRecord& r : m_records) m_longest_edge = std::max(m_longest_edge, r.longest_edge);
}

// The faces of the section window across u at p (its faces' data read from the centroid grid's cells that the
// window's bounding box meets), with their (s, h, area) and indices; and the longest edge of the faces around p.
// A window keeps the faces it kept when it was cut from a cylinder gathered for every direction (a ball of radius
// W·√2, within W of the tangent plane and √(W² + along²) of p in it): the same faces in the same order.
void CrossSection::gather_window(Scratch& sc, const glm::dvec3& p, const glm::dvec3& u, const glm::dvec3& n,
                                 const glm::dvec3& t, double flat_mm) const {
  const double W = m_w, along = m_along;
  const auto& grid = m_centroid_grid;
  const double in_plane2 = W * W + along * along + kWindowSlackMm2;
  // The window's box: s in [max(-flat_mm, -W), W], along t within `along`, along n within W (a hair wider: the
  // frame is orthonormal to rounding), inside the box p ± W that bounded the cylinder.
  const double s_lo = std::max(-flat_mm, -W), s_mid = 0.5 * (W + s_lo), s_half = 0.5 * (W - s_lo);
  const glm::dvec3 centre = p + s_mid * u;
  const glm::dvec3 half = s_half * glm::abs(u) + along * glm::abs(t) + W * glm::abs(n) + glm::dvec3(kWindowSlackMm);
  glm::ivec3 a = grid.at(glm::max(centre - half, p - glm::dvec3(W))),
             b = grid.at(glm::min(centre + half, p + glm::dvec3(W)));
  // The longest edge of the faces whose centroid lies within their own longest edge of p (once per p: the second,
  // re-aligned window at a point reads it again): such a face lies in the box p ± (the mesh's longest edge), capped
  // at the box p ± W that bounded the cylinder. Taken in the same pass over the cells of both boxes (on a coarse
  // mesh that is the whole p ± W; a second pass over it cost the real scans 5-10 %).
  const bool local = !(sc.local_face_valid && sc.local_face_at == p);
  if (local) {
    const double reach = std::min(W, m_longest_edge);
    a = glm::min(a, grid.at(p - glm::dvec3(reach)));
    b = glm::max(b, grid.at(p + glm::dvec3(reach)));
  }
  std::size_t in_box = 0;
  grid.for_each_cell(a, b, [&](std::size_t k) { in_box += m_cell_start[k + 1] - m_cell_start[k]; });
  // Each face is written at the lists' end and kept only when inside (no branch).
  auto& in_window = sc.in_window;
  auto& section = sc.section;
  auto& section_faces = sc.section_faces;
  in_window.resize(in_box);
  section.resize(in_box);
  section_faces.resize(in_box);
  std::size_t kept = 0;
  double local_face_mm = 0.0;
  grid.for_each_cell(a, b, [&](std::size_t k) {
    for (auto i = m_cell_start[k]; i < m_cell_start[k + 1]; ++i) {
      const FaceRecord& r = m_records[i];
      const glm::dvec3 d = r.centroid - p;
      const double d2 = glm::dot(d, d), s = glm::dot(d, u), h = glm::dot(d, n), along_t = std::abs(glm::dot(d, t));
      in_window[kept] = i;
      section[kept] = {s, h, r.area};
      section_faces[kept] = r.face;
      // (Without branches: int, not bool, so that & is the plain bitwise and.)
      const int in_cylinder =
          int(d2 <= 2.0 * W * W) & int(std::abs(h) <= W + kWindowSlackMm) & int(d2 - h * h <= in_plane2);
      const int inside = int(along_t <= along) & int(std::abs(s) < W) & int(s >= -flat_mm) & int(std::abs(h) <= W);
      kept += std::size_t(in_cylinder & inside);
      local_face_mm = std::max(local_face_mm, d2 <= r.longest_edge * r.longest_edge ? r.longest_edge : 0.0);
    }
  });
  in_window.resize(kept);
  section.resize(kept);
  section_faces.resize(kept);
  if (local) {
    sc.local_face_mm = local_face_mm;
    sc.local_face_at = p;
    sc.local_face_valid = true;
  }
}

// The binned profile of sin θ over the window's faces with its prefix sums (bin centre s_j), for the
// flat–ramp–flat least squares.
void CrossSection::bin_profile(Scratch& sc, const glm::dvec3& u, const glm::dvec3& n) const {
  const double W = m_w, bin = m_bin;
  const int nbins = m_nbins;
  auto& bw = sc.bw;
  auto& bt = sc.bt;
  auto& btt = sc.btt;
  const auto& section = sc.section;
  const auto& in_window = sc.in_window;
  const std::size_t kept = in_window.size();
  for (std::size_t j = 0; j < kept; ++j) {
    const FaceRecord& r = m_records[in_window[j]];
    const double s = section[j].x;
    const double nu = glm::dot(r.normal, u), nn = glm::dot(r.normal, n);
    // sin θ, not θ: across a circular fillet from a flat side, sin θ grows linearly with the
    // distance s along the flat side's tangent (s = r sin θ), so flat–ramp–flat is exact there. (nu, nn are
    // parts of a unit vector: the plain root cannot overflow.)
    const double theta = nu / std::max(std::sqrt(nu * nu + nn * nn), 1e-12);
    const auto bi = std::size_t(std::clamp(int((s + W) / bin), 0, nbins - 1));
    bw[bi] += r.area;
    bt[bi] += r.area * theta;
    btt[bi] += r.area * theta * theta;
  }
  // Prefix sums over bins (bin centre s_j), for the flat–ramp–flat least squares.
  auto& [P0, P1, P2, T0, T1, TT] = sc.prefix;  // element 0 stays 0
  for (int j = 0; j < nbins; ++j) {
    const double s = -W + (j + 0.5) * bin;
    const auto J = std::size_t(j);
    P0[J + 1] = P0[J] + bw[J];
    P1[J + 1] = P1[J] + bw[J] * s;
    P2[J + 1] = P2[J] + bw[J] * s * s;
    T0[J + 1] = T0[J] + bt[J];
    T1[J + 1] = T1[J] + bt[J] * s;
    TT[J + 1] = TT[J] + btt[J];
  }
}

namespace {

// The flat–ramp–flat least squares of one pair of breakpoints (bins k1 <= k2) from the profile's prefix sums:
// levels (a, b) solve A (a, b)' = r; sse = TT - r' A^-1 r = TT - q / det with q = r' adj(A) r, so the best pair
// has the largest q / det (compared without dividing: det > 0).
struct RampPair {
  bool ok = false;
  double q = 0, det = 1, A00 = 0, A01 = 0, A11 = 0, r0 = 0, r1 = 0;
  // Whether this pair fits better than `o` (strictly).
  [[nodiscard]] bool beats(const RampPair& o) const { return ok && (!o.ok || q * o.det > o.q * det); }
};

RampPair ramp_pair(const std::array<std::vector<double>, 6>& prefix, const std::vector<double>& inv_ramp, double W,
                   double bin, int k1, int k2) {
  const auto& [P0, P1, P2, T0, T1, TT] = prefix;
  const double e1 = -W + k1 * bin;
  const auto K1 = std::size_t(k1), K2 = std::size_t(k2);
  RampPair p;
  p.A00 = P0[K1];
  p.A11 = P0.back() - P0[K2];
  p.r0 = T0[K1];
  p.r1 = T0.back() - T0[K2];
  if (k2 > k1) {
    // Mid bins: lambda = (s - e1) / len.
    const double inv = inv_ramp[std::size_t(k2 - k1)];
    const double s0 = P0[K2] - P0[K1], s1 = P1[K2] - P1[K1], s2 = P2[K2] - P2[K1];
    const double m0 = T0[K2] - T0[K1], m1 = T1[K2] - T1[K1];
    const double l1 = (s1 - e1 * s0) * inv, l2 = (s2 - 2 * e1 * s1 + e1 * e1 * s0) * (inv * inv);
    const double lt = (m1 - e1 * m0) * inv;
    p.A00 += s0 - 2 * l1 + l2;
    p.A01 += l1 - l2;
    p.A11 += l2;
    p.r0 += m0 - lt;
    p.r1 += lt;
  }
  p.det = p.A00 * p.A11 - p.A01 * p.A01;
  p.ok = p.det > 1e-18;
  if (p.ok) p.q = p.A11 * p.r0 * p.r0 - 2 * p.A01 * p.r0 * p.r1 + p.A00 * p.r1 * p.r1;
  return p;
}

// The ramp fit's search: every kRampCoarse-th pair of breakpoints, then every pair within kRampCoarse bins of
// the best of those (the least squares vary smoothly with the breakpoints: a profile's noise moves the best pair
// by a bin or two, not across the window).
constexpr int kRampCoarse = 2;

}  // namespace

// Flat–ramp–flat least squares over the bins: breakpoints b1 <= b2, levels a (ours) and b.
CrossSection::RampFit CrossSection::fit_ramp(const Scratch& sc, double flat_mm) const {
  const double W = m_w, bin = m_bin, rho = m_scan.rho;
  const int nbins = m_nbins;
  // Our side's breakpoint lies near the border: within [-rho, 2 rho] of it, or two of the faces there
  // (the faces straddling a fillet's start make the curved class begin up to two faces early).
  const double reach_in = std::max(2.0 * rho, 2.0 * sc.local_face_mm);
  const int k1lo = std::max(1, int((W - std::min(rho, flat_mm)) / bin) + 1),
            k1hi = std::min(nbins - 1, int((W + reach_in) / bin));
  int b1 = -1, b2 = -1;
  RampPair best;
  auto consider = [&](int k1, int k2) {
    const RampPair p = ramp_pair(sc.prefix, m_inv_ramp, W, bin, k1, k2);
    if (!p.beats(best)) return;
    best = p;
    b1 = k1;
    b2 = k2;
  };
  for (int k1 = k1lo; k1 <= k1hi; k1 += kRampCoarse)
    for (int k2 = k1; k2 < nbins; k2 += kRampCoarse) consider(k1, k2);
  if (b1 >= 0) {
    const int c1 = b1, c2 = b2;
    for (int k1 = std::max(k1lo, c1 - kRampCoarse); k1 <= std::min(k1hi, c1 + kRampCoarse); ++k1)
      for (int k2 = std::max(k1, c2 - kRampCoarse); k2 <= std::min(nbins - 1, c2 + kRampCoarse); ++k2) consider(k1, k2);
  }
  if (b1 < 0) return {};
  return {.b1 = b1,
          .b2 = b2,
          .a = (best.A11 * best.r0 - best.A01 * best.r1) / best.det,
          .b = (best.A00 * best.r1 - best.A01 * best.r0) / best.det};
}

// The section's vertices (in the same window): they lie on the surface, where the face centroids of a
// curved part lie inside its chords (by millimetres on a steep wall's long faces).
const std::vector<glm::dvec3>& CrossSection::vertex_section(Scratch& sc, const glm::dvec3& p, const glm::dvec3& u,
                                                            const glm::dvec3& n, const glm::dvec3& t,
                                                            double flat_mm) const {
  const double W = m_w, along = m_along;
  const auto& mesh = m_mesh;
  const auto& fv = m_faces.vertices;
  const auto& section_faces = sc.section_faces;
  auto& vs = sc.vsection;
  auto& ids = sc.section_vertices;
  vs.clear();
  ids.clear();
  // Each vertex once (a stamp per vertex, not a sort of every corner), in the order the section's faces first name
  // them (deterministic: the faces come in the centroid grid's order).
  if (sc.vertex_stamp.size() != mesh.n_vertices() || sc.vertex_round == UINT32_MAX) {
    sc.vertex_stamp.assign(mesh.n_vertices(), 0);
    sc.vertex_round = 0;
  }
  const uint32_t round = ++sc.vertex_round;
  for (const uint32_t f : section_faces)
    for (const uint32_t v : fv[f])
      if (sc.vertex_stamp[v] != round) {
        sc.vertex_stamp[v] = round;
        ids.push_back(v);
      }
  for (const uint32_t v : ids) {
    const glm::dvec3 d = g(mesh.point(PanelMesh::VertexHandle(int(v)))) - p;
    const double sv = glm::dot(d, u);
    if (std::abs(glm::dot(d, t)) > along || std::abs(sv) >= W || sv < -flat_mm || std::abs(glm::dot(d, n)) > W)
      continue;
    vs.push_back({sv, glm::dot(d, n), 1.0});
  }
  return vs;
}

Refined CrossSection::refine_once(Scratch& sc, const glm::dvec3& p, const glm::dvec3& u, const glm::dvec3& n,
                                  glm::dvec3* far_normal, double flat_mm) const {
  const double W = m_w, bin = m_bin, rho = m_scan.rho, median_edge = m_scan.median_edge;
  const auto nb = static_cast<std::size_t>(m_nbins);
  const auto& o = m_o;
  const auto& closest = *sc.closest;
  const auto& fn = m_faces.normal;
  const auto& fa = m_faces.area;
  Refined r;
  sc.bw.resize(nb);
  sc.bt.resize(nb);
  sc.btt.resize(nb);
  for (auto& v : sc.prefix) v.resize(nb + 1, 0.0);
  if (glm::length(u) < 0.5) return r;
  const glm::dvec3 t = glm::normalize(glm::cross(u, n));
  std::fill(sc.bw.begin(), sc.bw.end(), 0.0);
  std::fill(sc.bt.begin(), sc.bt.end(), 0.0);
  std::fill(sc.btt.begin(), sc.btt.end(), 0.0);
  gather_window(sc, p, u, n, t, flat_mm);
  bin_profile(sc, u, n);
  if (sc.prefix[0].back() <= 0) return r;
  const RampFit fit = fit_ramp(sc, flat_mm);
  const int b1 = fit.b1, b2 = fit.b2;
  const double best_a = fit.a, best_b = fit.b;
  if (b1 < 0 || std::abs(best_b - best_a) < kMinTurnRad) return r;
  const double e1 = -W + b1 * bin, e2 = -W + b2 * bin;
  const auto& section = sc.section;
  const auto& section_faces = sc.section_faces;
  r.sharp = e2 - e1 < o.sharp_width_mm;
  r.radius = r.sharp ? 0.0 : (e2 - e1) / std::abs(best_b - best_a);
  // A ramp as wide as a design surface's gentle bend (a cone wall in a rounded corner) is no fillet.
  if (r.radius > o.max_fillet_radius_mm) return r;
  r.ok = true;
  const bool ramp = !r.sharp;  // the normals saw a fillet's ramp (the crease check below may differ)
  glm::dvec2 at(r.sharp ? 0.5 * (e1 + e2) : e1, 0.0);  // (s, h) of the point, mm
  // A narrow ramp may be a crease smeared over the faces that straddle it: the lines of the two sides,
  // fitted in positions, meet at it (to a fraction of the noise, where the ramp's middle is off by up
  // to a face).
  if (e2 - e1 < kCreaseCheckFactor * std::max(o.sharp_width_mm, median_edge)) {
    const SectionFit sf = fit_section(section, e1, e2, 2.0 * rho);
    // A crease: the arc is narrower than a sharp line, or fits no better than the corner, or spans no
    // more than the faces there (a crease bevelled by the faces straddling it looks like that arc).
    const double arc = sf.radius * sf.turn;
    if (sf.ok && (arc < o.sharp_width_mm || sf.corner_gain < kArcSignificance || arc < kBevelEdges * median_edge)) {
      r.sharp = true;
      r.radius = 0.0;
      at = sf.corner;
    }
  }
  // A fillet: its tangent points from the line–arc–line fit of the section's vertices, started from the
  // ramp (the normals place the ramp's ends to about a face: 0.3-0.5 mm off on a steep wall's long
  // faces), kept when the start stays between a normal radius before the ramp and its end.
  SectionFit vf;
  if (!r.sharp) {
    vf = fit_section(vertex_section(sc, p, u, n, t, flat_mm), e1, e2, 2.0 * rho);
    if (vf.ok && vf.t1.x >= e1 - rho && vf.t1.x <= e2)
      at = vf.t1;
    else
      vf.ok = false;
  }
  r.point = closest.closest(p + at.x * u + at.y * n).point;
  if (ramp) {
    // The ramp's far end is the fillet's other boundary; placed roughly here (at the section's height
    // there), re-fitted from its own side by `refine` below.
    double hw = 0.0, hs = 0.0;
    for (const auto& q : section)
      if (std::abs(q.x - e2) <= 2.0 * bin) {
        hw += q.z;
        hs += q.z * q.y;
      }
    if (hw > 0 && W - e2 >= 1.0) {
      r.far_ok = true;
      r.far_flat_mm = W - e2;
      const glm::dvec2 far_at = vf.ok && vf.t2.x > vf.t1.x && vf.t2.x < W ? vf.t2 : glm::dvec2(e2, hs / hw);
      r.far_point = closest.closest(p + far_at.x * u + far_at.y * n).point;
    }
  }
  if (far_normal) {
    glm::dvec3 m(0.0);
    for (std::size_t i = 0; i < section.size(); ++i)
      if (section[i].x > e2 && section[i].x < e2 + 2.0 * rho) m += fa[section_faces[i]] * fn[section_faces[i]];
    *far_normal = glm::length(m) > 0 ? glm::normalize(m) : glm::dvec3(0.0);
  }
  return r;
}

// The section is taken across the feature: the first fit's far side gives the feature's axis (the flat
// side's normal × the far side's), which the border's own direction (zig-zagging mesh edges) only
// approximates; the fit is redone across that axis when they differ by more than kSectionTiltDeg.
Refined CrossSection::refine_across(Scratch& sc, const glm::dvec3& p, const glm::dvec3& u, const glm::dvec3& n,
                                    glm::dvec3& far, double flat_mm) const {
  const Refined first = refine_once(sc, p, u, n, &far, flat_mm);
  if (!first.ok) return first;
  const glm::dvec3 axis = glm::cross(n, far);
  if (glm::length(axis) < std::sin(kMinTurnRad)) return first;
  glm::dvec3 u2 = glm::normalize(glm::cross(glm::normalize(axis), n));
  if (glm::dot(u2, u) < 0) u2 = -u2;
  if (glm::dot(u2, u) > std::cos(kSectionTiltDeg * kPi / 180.0)) return first;
  glm::dvec3 far2(0.0);
  const Refined second = refine_once(sc, p, u2, n, &far2, flat_mm);
  if (second.ok) far = far2;
  return second.ok ? second : first;
}

Refined CrossSection::refine(Scratch& sc, const glm::dvec3& p, const glm::dvec3& u, const glm::dvec3& n) const {
  const double W = m_w;
  const auto& o = m_o;
  glm::dvec3 far(0.0);
  Refined r = refine_across(sc, p, u, n, far, W);
  if (r.ok && r.far_ok) {
    // The fillet's other boundary, re-fitted from its own flat side (as if a border ran there).
    r.far_ok = false;
    if (glm::length(far) > 0.5) {
      glm::dvec3 back = p - r.far_point;
      back -= glm::dot(back, far) * far;
      if (glm::length(back) > 1e-9) {
        glm::dvec3 far_far(0.0);
        // Only as much of its flat side as the first fit saw flat (a narrow flat may end in another fillet).
        const Refined f = refine_across(sc, r.far_point, glm::normalize(back), far, far_far, r.far_flat_mm);
        if (f.ok && !f.sharp && glm::length(f.point - r.far_point) <= o.far_agreement_mm) {
          r.far_ok = true;
          r.far_point = f.point;
          // A narrow flat beyond (a plateau between two fillets) ends in the next fillet, whose start no
          // border marks where the curved class covers the whole plateau: look on across it.
          glm::dvec3 far_cross(0.0);
          const Refined x =
              o.cross_plateaus ? refine_across(sc, r.far_point, -glm::normalize(back), far, far_cross, 0.0) : Refined{};
          if (x.ok && !x.sharp && glm::dot(x.point - r.far_point, -glm::normalize(back)) >= kPlateauMinMm) {
            r.cross_ok = true;
            r.cross_point = x.point;
          }
        }
      }
    }
  }
  return r;
}

namespace {

// Whether p lies within tol of the line through a and b (mm).
bool near_line(const glm::dvec3& a, const glm::dvec3& p, const glm::dvec3& b, double tol) {
  const glm::dvec3 ab = b - a;
  const double l2 = glm::dot(ab, ab);
  const double t = l2 > 0 ? glm::dot(p - a, ab) / l2 : 0.0;
  return glm::length(p - (a + t * ab)) <= tol;
}

// A skipped point's result from its fitted neighbours a and b (each with its own fitted neighbour beyond, a2 and
// b2): where they agree in kind (a curve's point, sharp or not, its far boundary and plateau crossing) and the
// four run straight through them (each of a, b within kStraightMm of the line through its neighbours), the point
// between them on the mesh; else nothing (the point is fitted).
std::optional<Refined> interpolated(const Refined& a2, const Refined& a, const Refined& b, const Refined& b2,
                                    const ClosestPointIndex& closest) {
  auto straight = [&](auto member) {
    return near_line(a2.*member, a.*member, b.*member, kStraightMm) &&
           near_line(a.*member, b.*member, b2.*member, kStraightMm);
  };
  auto same_kind = [](const Refined& x, const Refined& y) {
    return x.ok && y.ok && x.sharp == y.sharp && x.far_ok == y.far_ok && x.cross_ok == y.cross_ok;
  };
  if (!same_kind(a, b) || !same_kind(a2, a) || !same_kind(b, b2)) return std::nullopt;
  if (!straight(&Refined::point) || (a.far_ok && !straight(&Refined::far_point)) ||
      (a.cross_ok && !straight(&Refined::cross_point)))
    return std::nullopt;
  Refined r = a;
  r.point = closest.closest(0.5 * (a.point + b.point)).point;
  r.radius = 0.5 * (a.radius + b.radius);
  if (a.far_ok) r.far_point = closest.closest(0.5 * (a.far_point + b.far_point)).point;
  if (a.cross_ok) r.cross_point = closest.closest(0.5 * (a.cross_point + b.cross_point)).point;
  r.far_flat_mm = std::min(a.far_flat_mm, b.far_flat_mm);
  return r;
}

}  // namespace

// Every fit_stride-th point of a chain is fitted first (and an open chain's last); then the points midway between
// those, each taken between its two neighbours where they and the next ones out run straight and agree in kind
// (interpolated() above), else fitted too; and so on, halving the step, down to single points. Each pass runs in
// parallel and reads only earlier passes' results (the result does not depend on the number of threads).
RefinedChains CrossSection::refine_chains(const std::vector<Chain>& chains, const ClosestPointIndex& closest) const {
  const auto& o = m_o;
  RefinedChains out;
  auto& resampled = out.resampled;
  auto& first_point = out.first_point;
  auto& refined = out.refined;
  resampled.reserve(chains.size());
  first_point.assign(1, 0);
  for (const auto& raw : chains) {
    resampled.push_back(resample_chain(raw, o.point_spacing_mm));
    first_point.push_back(first_point.back() + (o.refine ? resampled.back().points.size() : 0));
  }
  refined.resize(first_point.back());
  std::vector<Scratch> scratch(worker_count(refined.size(), o.threads, kRefineBlock));
  for (auto& sc : scratch) sc.closest = &closest;
  int levels = 0;  // fit_stride = 2^levels
  while (levels < 16 && (2 << levels) <= o.fit_stride) ++levels;
  // The pass a point is taken in: 0 for every (2^levels)-th point and an open chain's last, then the midpoints
  // between those, and so on down to the odd points in pass `levels`.
  auto pass_of = [&](const Chain& c, std::size_t j) {
    if (!c.closed && j + 1 == c.points.size()) return 0;
    for (int p = levels; p > 0; --p)
      if (j % (std::size_t(1) << (levels - p + 1)) == (std::size_t(1) << (levels - p))) return p;
    return 0;
  };
  for (int pass = 0; pass <= levels; ++pass) {
    parallel_blocks(
        refined.size(), o.threads, kRefineBlock, [&](std::size_t worker, std::size_t begin, std::size_t end) {
          Scratch& sc = scratch[worker];
          std::size_t k =
              std::size_t(std::upper_bound(first_point.begin(), first_point.end(), begin) - first_point.begin()) - 1;
          for (std::size_t i = begin; i < end; ++i) {
            while (i >= first_point[k + 1]) ++k;
            const Chain& c = resampled[k];
            const std::size_t j = i - first_point[k], n = c.points.size();
            if (pass_of(c, j) != pass) continue;
            if (pass > 0) {
              const auto step = std::ptrdiff_t(1) << (levels - pass);
              // Its neighbours a step either side and the next ones out, where an earlier pass took them.
              auto at = [&](std::ptrdiff_t d) -> const Refined* {
                const auto q = std::ptrdiff_t(j) + d;
                std::size_t m;
                if (c.closed)
                  m = std::size_t((q % std::ptrdiff_t(n) + std::ptrdiff_t(n)) % std::ptrdiff_t(n));
                else if (q < 0 || q >= std::ptrdiff_t(n))
                  return nullptr;
                else
                  m = std::size_t(q);
                return pass_of(c, m) < pass ? &refined[first_point[k] + m] : nullptr;
              };
              const Refined *a2 = at(-3 * step), *a = at(-step), *b = at(step), *b2 = at(3 * step);
              if (std::ptrdiff_t(n) > 6 * step && a2 && a && b && b2)
                if (auto r = interpolated(*a2, *a, *b, *b2, closest)) {
                  refined[i] = *r;
                  continue;
                }
            }
            refined[i] = refine(sc, c.points[j], c.into_curved[j], c.normal[j]);
          }
        });
  }
  return out;
}

}  // namespace tapeline::geometry::feature_steps
