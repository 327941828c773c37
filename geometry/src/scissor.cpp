// Polygonal mesh scissoring. See scissor.hpp for what is supported.
//
// Two phases, so a refused loop leaves the mesh untouched:
//  1. plan (read-only): validate the loop (finite, simple), find the visible face under its first point,
//     then walk each loop segment across the faces in projection, recording the embedded seam as a list of
//     locations — an existing vertex, a point on an original edge, or a point inside an original face —
//     with snapping, fold and occlusion checks;
//  2. apply: insert the points with OpenMesh's edge/face splits (always conformal), recover every seam
//     edge by flips inside its original triangle (Sloan), flip those triangles to constrained Delaunay,
//     flood-fill the inside and separate it along the seam by halfedge surgery (copies of the seam
//     vertices, a twin for each seam edge): O(seam), plus O(enclosed) to tag the faces.
#include "tapeline/geometry/scissor.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <deque>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace tapeline::geometry {

using FH = PanelMesh::FaceHandle;
using VH = PanelMesh::VertexHandle;
using EH = PanelMesh::EdgeHandle;
using HH = PanelMesh::HalfedgeHandle;

namespace {

// Orientation tests on the plane count values below this fraction of the squared local length as zero.
constexpr double kCollinearRelative = 1e-12;
// Barycentric slack when deciding that a point is inside a triangle.
constexpr double kInsideSlack = 1e-12;
// Snapping never moves the loop by more than this fraction of its own local point spacing, so a densely
// drawn loop keeps its shape on coarse triangles (refinement takes care of the angles there).
constexpr double kLoopSpacingSnapFraction = 0.25;
// Upper bound on walk steps per loop segment, relative to the mesh size (guards against a cycling walk).
constexpr size_t kWalkStepsPerFace = 4;
constexpr double kPi = std::numbers::pi;

double orient(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

glm::dvec3 pos(const PanelMesh& m, VH v) { return to_glm(m.point(v)); }

std::array<VH, 3> face_vertices(const PanelMesh& m, FH f) {
  std::array<VH, 3> out;
  int k = 0;
  for (auto v : m.fv_range(f)) out[size_t(k++)] = v;
  return out;
}

std::string fmt_uv(glm::dvec2 p) {
  std::ostringstream os;
  os.precision(6);
  os << "(" << p.x << ", " << p.y << ")";
  return os.str();
}

}  // namespace

// ------------------------------------------------------------------------------------------------ loop file
tl::expected<Loop, std::string> parse_loop_json(const std::string& text, const std::string& name) try {
  auto j = nlohmann::json::parse(text);
  if (j.contains("units") && j["units"] != "mm") return tl::unexpected(name + ": units must be \"mm\"");
  Loop loop;
  const auto& p = j.at("plane");
  auto vec3 = [&](const char* key) {
    const auto& a = p.at(key);
    if (!a.is_array() || a.size() != 3) throw std::runtime_error(std::string("plane.") + key + " must be [x, y, z]");
    return glm::dvec3(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  };
  loop.plane = {vec3("origin"), vec3("right"), vec3("up"), vec3("forward")};
  if (auto ok = check_plane(loop.plane); !ok) return tl::unexpected(name + ": " + ok.error());
  for (const auto& q : j.at("points")) {
    if (!q.is_array() || q.size() != 2) return tl::unexpected(name + ": every point must be [u, v]");
    loop.points.emplace_back(q[0].get<double>(), q[1].get<double>());
  }
  return loop;
} catch (const std::exception& e) {
  return tl::unexpected(name + ": " + e.what());
}

tl::expected<Loop, std::string> read_loop_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return tl::unexpected(path + ": cannot open loop file");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  return parse_loop_json(text, path);
}

// --------------------------------------------------------------------------------------- visibility index
struct VisibilityIndex::Impl {
  ImagingPlane plane;
  glm::dvec2 lo{0.0}, cell{1.0};
  int nx = 1, ny = 1;
  std::vector<uint32_t> start;  // CSR over cells
  std::vector<uint32_t> faces;
  std::unordered_map<uint32_t, std::vector<uint32_t>> extra;  // faces inserted after the build
  double build_ms = 0.0;

  int cx(double u) const { return std::clamp(int((u - lo.x) / cell.x), 0, nx - 1); }
  int cy(double v) const { return std::clamp(int((v - lo.y) / cell.y), 0, ny - 1); }
  template <class F>
  void cells_of(const PanelMesh& m, FH f, F&& fn) const {
    glm::dvec2 a(1e300), b(-1e300);
    for (auto v : m.fv_range(f)) {
      const glm::dvec2 p = plane.to_plane(pos(m, v));
      a = glm::min(a, p);
      b = glm::max(b, p);
    }
    for (int j = cy(a.y); j <= cy(b.y); ++j)
      for (int i = cx(a.x); i <= cx(b.x); ++i) fn(uint32_t(j * nx + i));
  }
};

VisibilityIndex::VisibilityIndex(const PanelMesh& mesh, const ImagingPlane& plane) : m_impl(std::make_unique<Impl>()) {
  const auto t0 = std::chrono::steady_clock::now();
  auto& I = *m_impl;
  I.plane = plane;
  glm::dvec2 lo(1e300), hi(-1e300);
  for (auto v : mesh.vertices()) {
    const glm::dvec2 p = plane.to_plane(pos(mesh, v));
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const size_t nf = std::max<size_t>(mesh.n_faces(), 1);
  const glm::dvec2 ext = glm::max(hi - lo, glm::dvec2(1e-9));
  // About one face per cell.
  const double cell = std::sqrt(ext.x * ext.y / double(nf)) * 1.5;
  I.lo = lo;
  I.nx = std::clamp(int(ext.x / cell) + 1, 1, 1 << 14);
  I.ny = std::clamp(int(ext.y / cell) + 1, 1, 1 << 14);
  I.cell = glm::dvec2(ext.x / I.nx, ext.y / I.ny) * (1.0 + 1e-9);
  I.start.assign(size_t(I.nx) * size_t(I.ny) + 1, 0);
  for (auto f : mesh.faces())
    if (!mesh.status(f).deleted()) I.cells_of(mesh, f, [&](uint32_t c) { ++I.start[c + 1]; });
  for (size_t c = 1; c < I.start.size(); ++c) I.start[c] += I.start[c - 1];
  I.faces.resize(I.start.back());
  std::vector<uint32_t> fill(I.start.begin(), I.start.end() - 1);
  for (auto f : mesh.faces())
    if (!mesh.status(f).deleted()) I.cells_of(mesh, f, [&](uint32_t c) { I.faces[fill[c]++] = uint32_t(f.idx()); });
  I.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
VisibilityIndex::~VisibilityIndex() = default;
VisibilityIndex::VisibilityIndex(VisibilityIndex&&) noexcept = default;
VisibilityIndex& VisibilityIndex::operator=(VisibilityIndex&&) noexcept = default;
const ImagingPlane& VisibilityIndex::plane() const { return m_impl->plane; }
double VisibilityIndex::build_ms() const { return m_impl->build_ms; }

void VisibilityIndex::insert(const PanelMesh& mesh, FH f) {
  m_impl->cells_of(mesh, f, [&](uint32_t c) { m_impl->extra[c].push_back(uint32_t(f.idx())); });
}

std::optional<VisibilityIndex::Hit> VisibilityIndex::first_hit(const PanelMesh& mesh, glm::dvec2 uv) const {
  const auto& I = *m_impl;
  if (uv.x < I.lo.x || uv.y < I.lo.y || uv.x > I.lo.x + I.cell.x * I.nx || uv.y > I.lo.y + I.cell.y * I.ny) return std::nullopt;
  const uint32_t c = uint32_t(I.cy(uv.y) * I.nx + I.cx(uv.x));
  std::optional<Hit> best;
  auto test = [&](uint32_t fi) {
    const FH f{static_cast<int>(fi)};
    if (size_t(fi) >= mesh.n_faces() || mesh.status(f).deleted()) return;
    const auto vs = face_vertices(mesh, f);
    const glm::dvec3 P[3] = {pos(mesh, vs[0]), pos(mesh, vs[1]), pos(mesh, vs[2])};
    const glm::dvec2 a = I.plane.to_plane(P[0]), b = I.plane.to_plane(P[1]), cc = I.plane.to_plane(P[2]);
    const double area = orient(a, b, cc);
    if (area == 0.0) return;
    const double w0 = orient(b, cc, uv) / area, w1 = orient(cc, a, uv) / area, w2 = 1.0 - w0 - w1;
    if (w0 < -kInsideSlack || w1 < -kInsideSlack || w2 < -kInsideSlack) return;
    const double d = I.plane.depth(w0 * P[0] + w1 * P[1] + w2 * P[2]);
    if (!best || d < best->depth) best = Hit{f, d};
  };
  for (uint32_t k = I.start[c]; k < I.start[c + 1]; ++k) test(I.faces[k]);
  if (auto it = I.extra.find(c); it != I.extra.end())
    for (uint32_t fi : it->second) test(fi);
  return best;
}

// ------------------------------------------------------------------------------------------------- scissor
namespace {

struct Location {
  enum Kind { kVertex, kEdge, kFace } kind = kFace;
  VH v;           // kVertex
  HH h;           // kEdge: the original halfedge, lambda measured from its from-vertex
  VH ea, eb;      // kEdge: that halfedge's from and to vertices (the original edge's ends)
  double lambda = 0.0;
  FH f;           // kFace: the original face
  glm::dvec2 uv{0.0};  // on the plane
  glm::dvec3 p{0.0};   // on the surface
  int loop_point = 0;  // loop segment this location belongs to (for messages)
};

bool same_location(const PanelMesh& m, const Location& a, const Location& b) {
  if (a.kind != b.kind) return false;
  if (a.kind == Location::kVertex) return a.v == b.v;
  if (a.kind == Location::kEdge)
    return m.edge_handle(a.h) == m.edge_handle(b.h) &&
           std::abs((a.h == b.h ? b.lambda : 1.0 - b.lambda) - a.lambda) < 1e-15;
  return a.f == b.f && a.uv == b.uv;
}

class Planner {
 public:
  Planner(const PanelMesh& m, const VisibilityIndex& index, const ScissorOptions& opt)
      : m_mesh(m), m_index(index), m_plane(index.plane()), m_opt(opt) {}

  tl::expected<std::vector<Location>, ScissorError> plan(const std::vector<glm::dvec2>& pts) {
    const auto hit = m_index.first_hit(m_mesh, pts[0]);
    if (!hit) return err(0, "loop point 0 " + fmt_uv(pts[0]) + " is off the panel");
    {
      const size_t n = pts.size();
      m_cap = kLoopSpacingSnapFraction * std::min(glm::length(pts[1] - pts[0]), glm::length(pts[0] - pts[n - 1]));
    }
    auto start = classify(hit->face, pts[0], 0);
    if (!start) return tl::unexpected(start.error());
    m_out.push_back(*start);
    Location cur = *start;
    const size_t n = pts.size();
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec2 target = pts[(i + 1) % n];
      const double before = glm::length(pts[i] - pts[(i + n - 1) % n]), here = glm::length(target - pts[i]),
                   after = glm::length(pts[(i + 2) % n] - target);
      m_cap = kLoopSpacingSnapFraction * std::min({before, here, after});
      auto end = walk(cur, target, int(i));
      if (!end) return tl::unexpected(end.error());
      cur = *end;
    }
    if (m_midpoint_error) return tl::unexpected(*m_midpoint_error);
    // The walk of the last segment ends where it started.
    if (m_out.size() > 1 && same_location(m_mesh, m_out.front(), m_out.back())) m_out.pop_back();
    if (m_out.size() < 3) return err(0, "the loop collapses to fewer than three points on the mesh (too small?)");
    // The seam must stay off the mesh boundary (the cut would leave a vertex with two boundary gaps).
    for (const auto& l : m_out) {
      const bool on_boundary = (l.kind == Location::kVertex && m_mesh.is_boundary(l.v)) ||
                               (l.kind == Location::kEdge && m_mesh.is_boundary(m_mesh.edge_handle(l.h)));
      if (on_boundary)
        return err(l.loop_point, "loop segment " + std::to_string(l.loop_point) + " touches the outline or a hole at " +
                                     fmt_uv(l.uv) + " (keep the loop inside the panel)");
    }
    // A seam vertex may appear only once: the embedded loop must stay simple.
    std::unordered_set<int> seen_vertices;
    for (const auto& l : m_out)
      if (l.kind == Location::kVertex && !seen_vertices.insert(l.v.idx()).second)
        return err(l.loop_point, "after snapping, the loop passes twice through the vertex near " + fmt_uv(l.uv) +
                                     " (loop too thin there for this mesh)");
    return m_out;
  }

  double largest_snap = 0.0;
  size_t snapped = 0;

 private:
  tl::unexpected<ScissorError> err(int point, const std::string& msg) const {
    return tl::unexpected(ScissorError{msg, point});
  }
  glm::dvec2 uv(VH v) const { return m_plane.to_plane(pos(m_mesh, v)); }
  double edge_len(HH h) const {
    return glm::length(uv(m_mesh.to_vertex_handle(h)) - uv(m_mesh.from_vertex_handle(h)));
  }
  bool front_facing(FH f) const {
    const auto vs = face_vertices(m_mesh, f);
    return orient(uv(vs[0]), uv(vs[1]), uv(vs[2])) > 0.0;
  }
  Location vertex_location(VH v, int lp) const {
    Location l;
    l.kind = Location::kVertex;
    l.v = v;
    l.uv = uv(v);
    l.p = pos(m_mesh, v);
    l.loop_point = lp;
    return l;
  }
  Location edge_location(HH h, double lambda, int lp) const {
    Location l;
    l.kind = Location::kEdge;
    l.h = h;
    l.lambda = lambda;
    const VH a = m_mesh.from_vertex_handle(h), b = m_mesh.to_vertex_handle(h);
    l.ea = a;
    l.eb = b;
    l.p = (1.0 - lambda) * pos(m_mesh, a) + lambda * pos(m_mesh, b);
    l.uv = (1.0 - lambda) * uv(a) + lambda * uv(b);
    l.loop_point = lp;
    return l;
  }
  void note_snap(glm::dvec2 wanted, glm::dvec2 got) {
    ++snapped;
    largest_snap = std::max(largest_snap, glm::length(wanted - got));
  }

  // Visible-layer check: nothing of the panel lies in front of this location.
  tl::expected<void, ScissorError> visible(const Location& l) const {
    const auto hit = m_index.first_hit(m_mesh, l.uv);
    const double d = m_plane.depth(l.p);
    if (hit && hit->depth < d - m_opt.occlusion_tolerance_mm)
      return err(l.loop_point, "loop segment " + std::to_string(l.loop_point) + " passes behind another part of the panel near " +
                                   fmt_uv(l.uv) + " (" + std::to_string(d - hit->depth) + " mm in front of it)");
    return {};
  }

  // Length that sets the snap tolerance around a location.
  double local_length(const Location& l) const {
    if (l.kind == Location::kEdge) return glm::length(uv(l.eb) - uv(l.ea));
    double best = 1e300;
    if (l.kind == Location::kFace) {
      for (auto h : m_mesh.fh_range(l.f)) best = std::min(best, edge_len(h));
    } else {
      for (auto h : m_mesh.voh_range(l.v)) best = std::min(best, edge_len(h));
    }
    return best;
  }

  // Appends a seam location. Three cases merge with the previous one when closer than the snap tolerance,
  // each keeping consecutive seam points on a common face: two points on the same original edge (the
  // new one is dropped), an edge point followed by a vertex of that edge (the vertex replaces it), and a
  // vertex followed by a point on one of its edges (the point is dropped). Interior points never merge:
  // the drawn loop stays exact.
  void emit(const Location& l) {
    if (!m_out.empty()) {
      Location& last = m_out.back();
      if (same_location(m_mesh, last, l)) return;
      const double gap = glm::length(l.uv - last.uv);
      auto same_edge = [](const Location& a, const Location& b) {
        return (a.ea == b.ea && a.eb == b.eb) || (a.ea == b.eb && a.eb == b.ea);
      };
      auto incident = [](const Location& e, VH v) { return e.ea == v || e.eb == v; };
      const bool a = last.kind == Location::kEdge && l.kind == Location::kEdge && same_edge(last, l);
      const bool b = last.kind == Location::kEdge && l.kind == Location::kVertex && incident(last, l.v);
      const bool c = last.kind == Location::kVertex && l.kind == Location::kEdge && incident(l, last.v);
      if ((a || b || c) && m_out.size() > 1 && gap <= snap_radius(std::min(local_length(last), local_length(l)))) {
        note_snap(l.uv, last.uv);
        if (b) last = l;
        return;
      }
      // Consecutive seam points share a face, so their midpoint is on it too: check that it is visible, so
      // a long piece of loop inside one large face cannot pass under an overhang unnoticed.
      Location mid = l;
      mid.uv = 0.5 * (l.uv + last.uv);
      mid.p = 0.5 * (l.p + last.p);
      if (auto ok = visible(mid); !ok) m_midpoint_error = ok.error();
    }
    m_out.push_back(l);
  }

  // Where point q (inside or on face f) sits, snapping to a corner or edge of f when close.
  tl::expected<Location, ScissorError> classify(FH f, glm::dvec2 q, int lp) {
    if (!front_facing(f)) return err(lp, "loop point " + std::to_string(lp) + " " + fmt_uv(q) + " is on a face seen from behind (a fold)");
    // Corners first.
    for (auto h : m_mesh.fh_range(f)) {
      const VH v = m_mesh.to_vertex_handle(h);
      const double local = std::min(edge_len(h), edge_len(m_mesh.next_halfedge_handle(h)));
      if (glm::length(q - uv(v)) <= snap_radius(local)) {
        Location l = vertex_location(v, lp);
        if (q != l.uv) note_snap(q, l.uv);
        return l;
      }
    }
    for (auto h : m_mesh.fh_range(f)) {
      const glm::dvec2 a = uv(m_mesh.from_vertex_handle(h)), b = uv(m_mesh.to_vertex_handle(h));
      const double len = glm::length(b - a);
      const double dist = orient(a, b, q) / len;  // >= 0 inside (CCW face)
      if (dist <= snap_radius(len)) {
        const double lambda = std::clamp(glm::dot(q - a, b - a) / (len * len), 0.0, 1.0);
        Location l = edge_location(h, lambda, lp);
        if (glm::length(l.uv - q) > 0) note_snap(q, l.uv);
        return l;
      }
    }
    Location l;
    l.kind = Location::kFace;
    l.f = f;
    l.uv = q;
    const auto vs = face_vertices(m_mesh, f);
    const glm::dvec2 a = uv(vs[0]), b = uv(vs[1]), c = uv(vs[2]);
    const double area = orient(a, b, c);
    const double w0 = orient(b, c, q) / area, w1 = orient(c, a, q) / area, w2 = 1.0 - w0 - w1;
    l.p = w0 * pos(m_mesh, vs[0]) + w1 * pos(m_mesh, vs[1]) + w2 * pos(m_mesh, vs[2]);
    l.loop_point = lp;
    return l;
  }

  bool inside(FH f, glm::dvec2 q) const {
    const auto vs = face_vertices(m_mesh, f);
    const glm::dvec2 a = uv(vs[0]), b = uv(vs[1]), c = uv(vs[2]);
    const double area = orient(a, b, c);
    const double w0 = orient(b, c, q) / area, w1 = orient(c, a, q) / area, w2 = 1.0 - w0 - w1;
    return w0 >= -kInsideSlack && w1 >= -kInsideSlack && w2 >= -kInsideSlack;
  }

  // Face around vertex v that the direction towards `target` enters; or, when the direction runs along an
  // edge, that edge's outgoing halfedge.
  struct Fan {
    FH face = FH();
    HH along = HH();
    bool found = false;
  };
  Fan fan_face(VH v, glm::dvec2 target) const {
    const glm::dvec2 o = uv(v), d = target - o;
    for (auto h : m_mesh.voh_range(v)) {
      const glm::dvec2 a = uv(m_mesh.to_vertex_handle(h));
      const double scale = glm::dot(a - o, a - o) + glm::dot(d, d);
      const double cr = orient(o, a, o + d);
      if (std::abs(cr) <= kCollinearRelative * scale && glm::dot(a - o, d) > 0) return Fan{FH(), h, true};
    }
    for (auto h : m_mesh.voh_range(v)) {
      const FH f = m_mesh.face_handle(h);
      if (!f.is_valid()) continue;
      const glm::dvec2 a = uv(m_mesh.to_vertex_handle(h));
      const glm::dvec2 b = uv(m_mesh.to_vertex_handle(m_mesh.next_halfedge_handle(h)));
      if (orient(o, a, o + d) > 0 && orient(o, o + d, b) > 0) return Fan{f, HH(), true};
    }
    return Fan{};
  }

  // Walks from `from` to `target` (the next loop point), emitting every location on the way.
  tl::expected<Location, ScissorError> walk(Location from, glm::dvec2 target, int seg) {
    const size_t max_steps = kWalkStepsPerFace * m_mesh.n_faces() + 16;
    FH face;
    HH entry;  // halfedge of `face` we came in through (invalid if none)
    glm::dvec2 A = from.uv;
    for (size_t step = 0; step < max_steps; ++step) {
      if (glm::length(target - A) == 0.0) return m_out.back();
      if (!face.is_valid()) {
        if (from.kind == Location::kVertex) {
          // Target at this vertex (snapped)?
          const Fan fan = fan_face(from.v, target);
          if (!fan.found)
            return err(seg, "loop segment " + std::to_string(seg) + " leaves the panel at " + fmt_uv(A) + " (crosses the outline or a hole)");
          if (fan.along.is_valid()) {
            // Along an existing edge v -> w.
            const VH w = m_mesh.to_vertex_handle(fan.along);
            const glm::dvec2 W = uv(w);
            const double len = glm::length(W - A), t = glm::length(target - A);
            if (len - t > snap_radius(len)) {
              Location l = edge_location(fan.along, t / len, seg);
              if (auto ok = visible(l); !ok) return tl::unexpected(ok.error());
              emit(l);
              return l;
            }
            Location l = vertex_location(w, seg);
            if (std::abs(t - len) <= snap_radius(len) && t != len) note_snap(target, W);
            if (auto ok = visible(l); !ok) return tl::unexpected(ok.error());
            emit(l);
            if (std::abs(t - len) <= snap_radius(len)) return l;
            from = l;
            A = l.uv;
            continue;
          }
          face = fan.face;
          entry = HH();
        } else if (from.kind == Location::kEdge) {
          const HH h = from.h;
          const glm::dvec2 a = uv(m_mesh.from_vertex_handle(h)), b = uv(m_mesh.to_vertex_handle(h));
          const double side = orient(a, b, target);
          const double scale = glm::dot(b - a, b - a) + glm::dot(target - A, target - A);
          if (std::abs(side) <= kCollinearRelative * scale) {
            // Along the edge towards one end.
            const bool forward = glm::dot(target - A, b - a) > 0;
            const VH w = forward ? m_mesh.to_vertex_handle(h) : m_mesh.from_vertex_handle(h);
            const double len = glm::length(uv(w) - A), t = glm::length(target - A);
            if (len - t > snap_radius(len) ||
                (len > 0 && t < len && glm::length(uv(w) - target) > snap_radius(edge_len(h)))) {
              const double lam = glm::dot(target - a, b - a) / glm::dot(b - a, b - a);
              Location l = edge_location(h, std::clamp(lam, 0.0, 1.0), seg);
              emit(l);
              return l;
            }
            Location l = vertex_location(w, seg);
            if (auto ok = visible(l); !ok) return tl::unexpected(ok.error());
            emit(l);
            if (std::abs(t - len) <= snap_radius(len)) {
              if (t != len) note_snap(target, l.uv);
              return l;
            }
            from = l;
            A = l.uv;
            continue;
          }
          const HH into = side > 0 ? h : m_mesh.opposite_halfedge_handle(h);
          face = m_mesh.face_handle(into);
          if (!face.is_valid())
            return err(seg, "loop segment " + std::to_string(seg) + " leaves the panel at " + fmt_uv(A) + " (crosses the outline or a hole)");
          entry = into;
        } else {
          face = from.f;
          entry = HH();
        }
        if (!front_facing(face))
          return err(seg, "loop segment " + std::to_string(seg) + " crosses a fold near " + fmt_uv(A) + " (the surface turns away from the view)");
      }
      // In `face`: does the target lie inside?
      if (inside(face, target)) {
        auto l = classify(face, target, seg);
        if (!l) return l;
        if (auto ok = visible(*l); !ok) return tl::unexpected(ok.error());
        emit(*l);
        return *l;
      }
      // Exit: the edge crossed last along A -> target (excluding the entry edge and edges at a vertex start).
      double best_t = -1, best_lambda = 0;
      HH best_h;
      for (auto h : m_mesh.fh_range(face)) {
        if (entry.is_valid() && h == entry) continue;
        const VH va = m_mesh.from_vertex_handle(h), vb = m_mesh.to_vertex_handle(h);
        if (from.kind == Location::kVertex && (va == from.v || vb == from.v)) continue;
        const glm::dvec2 a = uv(va), b = uv(vb), d = target - A, e = b - a;
        const double den = d.x * e.y - d.y * e.x;
        if (den == 0.0) continue;
        const double t = ((a.x - A.x) * e.y - (a.y - A.y) * e.x) / den;
        const double lam = ((a.x - A.x) * d.y - (a.y - A.y) * d.x) / den;
        if (lam < -1e-9 || lam > 1 + 1e-9) continue;
        if (t > best_t) { best_t = t; best_lambda = std::clamp(lam, 0.0, 1.0); best_h = h; }
      }
      if (!best_h.is_valid())
        return err(seg, "loop segment " + std::to_string(seg) + ": lost its way near " + fmt_uv(A) + " (degenerate faces?)");
      const double len = edge_len(best_h);
      const glm::dvec2 X = (1 - best_lambda) * uv(m_mesh.from_vertex_handle(best_h)) + best_lambda * uv(m_mesh.to_vertex_handle(best_h));
      Location next;
      if (best_lambda * len <= snap_radius(len) || best_lambda <= 1e-12) {
        next = vertex_location(m_mesh.from_vertex_handle(best_h), seg);
      } else if ((1 - best_lambda) * len <= snap_radius(len) || best_lambda >= 1 - 1e-12) {
        next = vertex_location(m_mesh.to_vertex_handle(best_h), seg);
      } else {
        next = edge_location(best_h, best_lambda, seg);
      }
      if (next.kind == Location::kVertex && next.uv != X) note_snap(X, next.uv);
      if (auto ok = visible(next); !ok) return tl::unexpected(ok.error());
      emit(next);
      A = next.uv;
      if (next.kind == Location::kVertex) {
        from = next;
        face = FH();
        continue;
      }
      // Cross into the neighbour.
      const HH opp = m_mesh.opposite_halfedge_handle(best_h);
      const FH nb = m_mesh.face_handle(opp);
      if (!nb.is_valid())
        return err(seg, "loop segment " + std::to_string(seg) + " leaves the panel at " + fmt_uv(X) + " (crosses the outline or a hole)");
      if (!front_facing(nb))
        return err(seg, "loop segment " + std::to_string(seg) + " crosses a fold near " + fmt_uv(X) + " (the surface turns away from the view)");
      from = next;
      face = nb;
      entry = opp;
    }
    return err(seg, "loop segment " + std::to_string(seg) + ": walk did not finish (degenerate mesh?)");
  }

  const PanelMesh& m_mesh;
  const VisibilityIndex& m_index;
  const ImagingPlane& m_plane;
  const ScissorOptions& m_opt;
  std::vector<Location> m_out;
  double m_cap = 1e300;  // snap radius cap from the loop's own spacing around the current segment
  std::optional<ScissorError> m_midpoint_error;  // first hidden seam midpoint, reported after the walk
  double snap_radius(double local) const { return std::min(m_opt.snap_fraction * local, m_cap); }
};

bool segments_cross(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 d) {
  const double d1 = orient(a, b, c), d2 = orient(a, b, d), d3 = orient(c, d, a), d4 = orient(c, d, b);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on = [](glm::dvec2 p, glm::dvec2 q, glm::dvec2 r) {  // r on segment pq (collinear assumed)
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y && r.y <= std::max(p.y, q.y);
  };
  return (d1 == 0 && on(a, b, c)) || (d2 == 0 && on(a, b, d)) || (d3 == 0 && on(c, d, a)) || (d4 == 0 && on(c, d, b));
}

// Validates and normalises the loop: finite, no repeated points, at least 3, simple, counter-clockwise.
tl::expected<std::vector<glm::dvec2>, ScissorError> prepare_loop(const Loop& loop) {
  std::vector<glm::dvec2> pts;
  for (size_t i = 0; i < loop.points.size(); ++i) {
    const auto& p = loop.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      return tl::unexpected(ScissorError{"loop point " + std::to_string(i) + " is not finite", int(i)});
    if (!pts.empty() && pts.back() == p) continue;
    pts.push_back(p);
  }
  while (pts.size() > 1 && pts.front() == pts.back()) pts.pop_back();
  if (pts.size() < 3) return tl::unexpected(ScissorError{"a loop needs at least three distinct points", -1});
  // Simple polygon: segments sorted by min x, each compared with those overlapping it in x.
  const size_t n = pts.size();
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  auto seg_lo = [&](size_t i) { return std::min(pts[i].x, pts[(i + 1) % n].x); };
  auto seg_hi = [&](size_t i) { return std::max(pts[i].x, pts[(i + 1) % n].x); };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return seg_lo(a) < seg_lo(b); });
  size_t first_bad = n;
  for (size_t oi = 0; oi < n; ++oi) {
    const size_t i = order[oi];
    for (size_t oj = oi + 1; oj < n && seg_lo(order[oj]) <= seg_hi(i); ++oj) {
      const size_t j = order[oj];
      if (j == (i + 1) % n || i == (j + 1) % n) {
        // Neighbours share a point; they cross only if they fold back onto each other.
        const size_t a = j == (i + 1) % n ? i : j, b = a == i ? j : i;
        const glm::dvec2 p = pts[a], q = pts[b], r = pts[(b + 1) % n];
        if (orient(p, q, r) == 0 && glm::dot(p - q, r - q) > 0) first_bad = std::min(first_bad, std::min(i, j));
        continue;
      }
      if (segments_cross(pts[i], pts[(i + 1) % n], pts[j], pts[(j + 1) % n])) first_bad = std::min(first_bad, std::min(i, j));
    }
  }
  if (first_bad < n)
    return tl::unexpected(ScissorError{"the loop intersects itself (first at segment " + std::to_string(first_bad) + ", from " +
                                           fmt_uv(pts[first_bad]) + ")", int(first_bad)});
  double area2 = 0;
  for (size_t i = 0; i < pts.size(); ++i) area2 += orient({0, 0}, pts[i], pts[(i + 1) % pts.size()]);
  if (area2 == 0.0) return tl::unexpected(ScissorError{"the loop encloses no area", 0});
  if (area2 < 0) std::reverse(pts.begin(), pts.end());
  return pts;
}

// The halfedge of face f that does not touch vertex v (O(1); find_halfedge is O(valence)).
HH opposite_halfedge_in(const PanelMesh& m, FH f, VH v) {
  for (auto h : m.fh_range(f))
    if (m.from_vertex_handle(h) != v && m.to_vertex_handle(h) != v) return h;
  return HH();
}

double min_angle_deg(const PanelMesh& m, FH f) {
  const auto vs = face_vertices(m, f);
  double best = 180;
  for (int k = 0; k < 3; ++k) {
    const glm::dvec3 p = pos(m, vs[size_t(k)]), a = pos(m, vs[size_t((k + 1) % 3)]), b = pos(m, vs[size_t((k + 2) % 3)]);
    const glm::dvec3 u = a - p, w = b - p;
    const double ang = std::atan2(glm::length(glm::cross(u, w)), glm::dot(u, w)) * 180.0 / kPi;
    best = std::min(best, ang);
  }
  return best;
}

}  // namespace

tl::expected<ScissorResult, ScissorError> scissor(PanelMesh& mesh, VisibilityIndex& index, const Loop& loop,
                                                  const ScissorOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  ScissorResult R;
  R.faces_before = mesh.n_faces();
  R.vertices_before = mesh.n_vertices();
  if (opt.snap_fraction < 0 || opt.snap_fraction > 0.3)
    return tl::unexpected(ScissorError{"snap fraction must be within [0, 0.3]", -1});
  if (auto ok = check_plane(loop.plane); !ok) return tl::unexpected(ScissorError{ok.error(), -1});
  const auto& ip = index.plane();
  if (glm::length(ip.forward - loop.plane.forward) > 1e-9 || glm::length(ip.right - loop.plane.right) > 1e-9 ||
      glm::length(ip.up - loop.plane.up) > 1e-9)
    return tl::unexpected(ScissorError{"the visibility index was built for another view than the loop's plane", -1});
  // Loop points relative to the index's plane origin.
  Loop local = loop;
  const glm::dvec2 shift = ip.to_plane(loop.plane.origin);
  for (auto& p : local.points) p += shift;
  auto pts = prepare_loop(local);
  if (!pts) return tl::unexpected(pts.error());

  // ---- plan (read-only)
  Planner planner(mesh, index, opt);
  auto plan = planner.plan(*pts);
  if (!plan) return tl::unexpected(plan.error());
  R.largest_snap_mm = planner.largest_snap;
  R.snapped_points = planner.snapped;

  // ---- apply
  // origin: 1 + the original face a piece came from (split_copy copies it to new pieces); 0 = untouched.
  // Kept in the mesh's scratch property, which is 0 everywhere between algorithms (reset below).
  const OpenMesh::FPropHandleT<int> origin = mesh.scratch();
  // Every face that is a piece of a touched original face. An original face's own handle always stays one
  // of its pieces (OpenMesh's splits and flips keep face handles), so FH(o) is where walks start.
  std::unordered_set<int> pieces;
  std::unordered_map<int, std::array<glm::dvec2, 3>> original_uv;  // original face -> its corners on the plane
  auto touch = [&](FH f) {
    if (mesh.property(origin, f) == 0) {
      mesh.property(origin, f) = f.idx() + 1;
      pieces.insert(f.idx());
      const auto vs = face_vertices(mesh, f);
      original_uv[f.idx() + 1] = {ip.to_plane(pos(mesh, vs[0])), ip.to_plane(pos(mesh, vs[1])), ip.to_plane(pos(mesh, vs[2]))};
    }
  };
  auto register_new_faces = [&](VH v) {
    for (auto f : mesh.vf_range(v)) pieces.insert(f.idx());
  };
  const ImagingPlane& plane = ip;
  auto uv = [&](VH v) { return plane.to_plane(pos(mesh, v)); };
  // Walks from `start` towards q through faces of the same origin. Returns the face holding q, or the
  // first edge in the way that leaves the origin or is a seam edge (when `stop_at` says so).
  struct Located { FH face; EH blocked; };
  auto locate = [&](FH start, glm::dvec2 q, const std::function<bool(EH)>& stop_at) -> Located {
    FH cur = start;
    for (int step = 0; step < 1000000; ++step) {
      const auto vs = face_vertices(mesh, cur);
      const glm::dvec2 P[3] = {uv(vs[0]), uv(vs[1]), uv(vs[2])};
      const double area = orient(P[0], P[1], P[2]);
      const double w[3] = {orient(P[1], P[2], q) / area, orient(P[2], P[0], q) / area, orient(P[0], P[1], q) / area};
      int worst = -1;
      for (int k = 0; k < 3; ++k)
        if (w[k] < -kInsideSlack && (worst < 0 || w[k] < w[worst])) worst = k;
      if (worst < 0) return {cur, EH()};
      const HH h = opposite_halfedge_in(mesh, cur, vs[size_t(worst)]);
      const EH e = mesh.edge_handle(h);
      const FH next = mesh.face_handle(mesh.opposite_halfedge_handle(h));
      if (!next.is_valid() || stop_at(e) || mesh.property(origin, next) != mesh.property(origin, cur)) return {FH(), e};
      cur = next;
    }
    return {FH(), EH()};
  };
  std::unordered_set<int> constrained;  // seam edges (never flipped)
  // Constrained Delaunay (in 3D, inside each original triangle): Lawson flips.
  auto flippable = [&](EH e) {
    if (constrained.count(e.idx()) || mesh.is_boundary(e)) return false;
    const FH f0 = mesh.face_handle(mesh.halfedge_handle(e, 0)), f1 = mesh.face_handle(mesh.halfedge_handle(e, 1));
    return mesh.property(origin, f0) > 0 && mesh.property(origin, f0) == mesh.property(origin, f1);
  };
  std::deque<EH> queue;
  std::unordered_set<int> queued;
  auto push_edges = [&](FH f) {
    for (auto e2 : mesh.fe_range(f))
      if (flippable(e2) && queued.insert(e2.idx()).second) queue.push_back(e2);
  };
  auto angle_at = [&](VH apex, VH x, VH y) {
    const glm::dvec3 u = pos(mesh, x) - pos(mesh, apex), w = pos(mesh, y) - pos(mesh, apex);
    return std::atan2(glm::length(glm::cross(u, w)), glm::dot(u, w));
  };
  auto lawson = [&]() {
    size_t flips = 0;
    const size_t max_flips = 50 * queue.size() + 1000;
    while (!queue.empty() && flips < max_flips) {
      const EH e = queue.front();
      queue.pop_front();
      queued.erase(e.idx());
      if (!flippable(e)) continue;
      const HH h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
      const VH p = mesh.to_vertex_handle(h0), q = mesh.to_vertex_handle(h1);
      const VH r = mesh.to_vertex_handle(mesh.next_halfedge_handle(h0)), s2 = mesh.to_vertex_handle(mesh.next_halfedge_handle(h1));
      if (angle_at(r, p, q) + angle_at(s2, p, q) <= kPi + 1e-12) continue;  // locally Delaunay
      if (orient(uv(r), uv(s2), uv(p)) * orient(uv(r), uv(s2), uv(q)) >= 0) continue;  // not convex
      // Both faces are pieces of one planar original triangle and the quad is strictly convex, so the new
      // diagonal cannot already exist (OpenMesh's is_flip_ok would check that in O(valence)).
      if (r == s2) continue;
      mesh.flip(e);
      ++flips;
      push_edges(mesh.face_handle(h0));
      push_edges(mesh.face_handle(h1));
    }
    queue.clear();
    queued.clear();
  };
  // After each inserted point the triangulation is made Delaunay again around it (incremental Delaunay), so
  // consecutive loop points are almost always neighbours already and seam recovery needs few flips.
  auto settle = [&](VH v) {
    if (!opt.make_delaunay) return;
    for (auto f : mesh.vf_range(v)) push_edges(f);
    lawson();
  };
  // original edge (its two end vertices, lower index first) -> lambda from the lower end -> vertex
  std::map<std::pair<int, int>, std::map<double, VH>> edge_points;
  std::vector<VH> seam;
  seam.reserve(plan->size());
  for (const auto& l : *plan) {
    if (l.kind == Location::kVertex) {
      seam.push_back(l.v);
      continue;
    }
    if (l.kind == Location::kEdge) {
      const bool lower_first = l.ea.idx() < l.eb.idx();
      const VH a = lower_first ? l.ea : l.eb, b = lower_first ? l.eb : l.ea;
      const double lam = lower_first ? l.lambda : 1.0 - l.lambda;
      auto& pts_on = edge_points[{a.idx(), b.idx()}];
      if (auto it = pts_on.find(lam); it != pts_on.end()) { seam.push_back(it->second); continue; }
      auto hi = pts_on.upper_bound(lam);
      const VH v_lo = hi == pts_on.begin() ? a : std::prev(hi)->second;
      const VH v_hi = hi == pts_on.end() ? b : hi->second;
      const HH sub = mesh.find_halfedge(v_lo, v_hi);
      assert(sub.is_valid());
      for (auto f : {mesh.face_handle(sub), mesh.face_handle(mesh.opposite_halfedge_handle(sub))})
        if (f.is_valid()) touch(f);
      const VH v = mesh.add_vertex(to_om(l.p));
      mesh.split_copy(mesh.edge_handle(sub), v);
      register_new_faces(v);
      settle(v);
      pts_on.emplace(lam, v);
      seam.push_back(v);
      continue;
    }
    // Inside an original face: locate the piece containing it.
    touch(l.f);
    const Located at = locate(l.f, l.uv, [](EH) { return false; });
    assert(at.face.is_valid());
    const VH v = mesh.add_vertex(to_om(l.p));
    {
      const FH piece = at.face;
      const auto vs = face_vertices(mesh, piece);
      const glm::dvec2 a = uv(vs[0]), b = uv(vs[1]), c = uv(vs[2]);
      const double area = orient(a, b, c);
      const double w[3] = {orient(b, c, l.uv) / area, orient(c, a, l.uv) / area, orient(a, b, l.uv) / area};
      // On an inner edge of the piece (from an earlier split)? Split that edge instead.
      int on_edge = -1;
      for (int k = 0; k < 3; ++k)
        if (w[k] <= 1e-9) on_edge = k;
      if (on_edge >= 0) {
        const HH he = opposite_halfedge_in(mesh, piece, vs[size_t(on_edge)]);
        mesh.split_copy(mesh.edge_handle(he), v);
      } else {
        mesh.split_copy(piece, v);
      }
      register_new_faces(v);
      settle(v);
    }
    seam.push_back(v);
  }
  R.new_vertices = mesh.n_vertices() - R.vertices_before;

  // Recover every seam edge (Sloan): flip edges crossing it until it exists.
  const size_t n = seam.size();
  for (size_t k = 0; k < n; ++k) {
    const VH a = seam[k], b = seam[(k + 1) % n];
    HH h = mesh.find_halfedge(a, b);
    if (!h.is_valid()) {
      const glm::dvec2 A = uv(a), B = uv(b);
      for (int guard = 0; guard < 100000 && !h.is_valid(); ++guard) {
        // Edges that properly cross AB, among the faces around a and along the way.
        std::deque<EH> crossing;
        std::unordered_set<int> seen;
        for (auto f : mesh.vf_range(a)) {
          for (auto he : mesh.fh_range(f)) {
            const EH e = mesh.edge_handle(he);
            const VH p = mesh.from_vertex_handle(he), q = mesh.to_vertex_handle(he);
            if (p == a || q == a || p == b || q == b) continue;
            if (segments_cross(A, B, uv(p), uv(q)) && seen.insert(e.idx()).second) crossing.push_back(e);
          }
        }
        // Extend along the segment through the faces beyond each crossing edge.
        for (size_t i = 0; i < crossing.size(); ++i) {
          const EH e = crossing[i];
          for (int s = 0; s < 2; ++s) {
            const FH f = mesh.face_handle(mesh.halfedge_handle(e, static_cast<unsigned>(s)));
            if (!f.is_valid()) continue;
            for (auto he : mesh.fh_range(f)) {
              const EH e2 = mesh.edge_handle(he);
              const VH p = mesh.from_vertex_handle(he), q = mesh.to_vertex_handle(he);
              if (p == a || q == a || p == b || q == b) continue;
              if (segments_cross(A, B, uv(p), uv(q)) && seen.insert(e2.idx()).second) crossing.push_back(e2);
            }
          }
        }
        bool flipped = false;
        for (EH e : crossing) {
          if (constrained.count(e.idx())) continue;
          const HH h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
          const FH f0 = mesh.face_handle(h0), f1 = mesh.face_handle(h1);
          if (!f0.is_valid() || !f1.is_valid() || mesh.property(origin, f0) == 0 ||
              mesh.property(origin, f0) != mesh.property(origin, f1))
            continue;
          const VH p = mesh.to_vertex_handle(h0), q = mesh.to_vertex_handle(h1);
          const VH r = mesh.to_vertex_handle(mesh.next_halfedge_handle(h0)), s = mesh.to_vertex_handle(mesh.next_halfedge_handle(h1));
          // Convex quad p r q s: the new diagonal r-s must cross p-q.
          if (orient(uv(r), uv(s), uv(p)) * orient(uv(r), uv(s), uv(q)) >= 0) continue;
          if (orient(uv(p), uv(q), uv(r)) * orient(uv(p), uv(q), uv(s)) >= 0) continue;
          if (!mesh.is_flip_ok(e)) continue;
          mesh.flip(e);
          flipped = true;
          break;
        }
        h = mesh.find_halfedge(a, b);
        if (!flipped && !h.is_valid()) break;
      }
      assert(h.is_valid());
      if (!h.is_valid()) {
        // Cannot happen for a valid plan; leave a clear trace rather than a broken region.
        for (int fi : pieces) mesh.property(origin, FH(fi)) = 0;
        return tl::unexpected(ScissorError{"internal error: could not recover seam edge " + std::to_string(k) +
                                               " (the mesh was modified; reload it)", int(k)});
      }
    }
    constrained.insert(mesh.edge_handle(h).idx());
    mesh.set_feature(mesh.edge_handle(h), uint8_t(mesh.feature(mesh.edge_handle(h)) | kEdgeSeam));
  }


  if (opt.make_delaunay) {
    for (int fi : pieces) push_edges(FH(fi));
    lawson();
  }

  // Refinement: a triangle with an angle under the target gets its circumcentre inserted when that lies in
  // its original face (a Steiner point on the face's plane: the surface does not change); a circumcentre
  // that would encroach a seam edge splits that seam edge at its midpoint instead (a point on the loop).
  size_t steiner = 0;
  if (opt.make_delaunay && opt.refine_min_angle_deg > 0) {
    const size_t budget = opt.max_steiner_per_seam_vertex * seam.size() + 1000;
    std::deque<FH> bad;
    {
      std::vector<int> sorted(pieces.begin(), pieces.end());
      std::sort(sorted.begin(), sorted.end());  // deterministic
      for (int fi : sorted)
        if (min_angle_deg(mesh, FH(fi)) < opt.refine_min_angle_deg) bad.push_back(FH(fi));
    }
    auto in_original = [&](int o, glm::dvec2 q) {
      const auto& t = original_uv.at(o);
      const double area = orient(t[0], t[1], t[2]);
      const double w0 = orient(t[1], t[2], q) / area, w1 = orient(t[2], t[0], q) / area, w2 = 1.0 - w0 - w1;
      constexpr double kMargin = 1e-6;  // keep Steiner points off the original edges
      return w0 > kMargin && w1 > kMargin && w2 > kMargin;
    };
    auto after_insert = [&](VH v) {
      register_new_faces(v);
      for (auto f : mesh.vf_range(v)) push_edges(f);
      lawson();
      for (auto f : mesh.vf_range(v))
        if (min_angle_deg(mesh, f) < opt.refine_min_angle_deg) bad.push_back(f);
      ++steiner;
    };
    auto split_seam_edge = [&](EH e) {
      const HH h = mesh.halfedge_handle(e, 0);
      const VH p = mesh.from_vertex_handle(h), q = mesh.to_vertex_handle(h);
      const glm::dvec3 mid = 0.5 * (pos(mesh, p) + pos(mesh, q));
      const VH v = mesh.add_vertex(to_om(mid));
      mesh.split_copy(e, v);
      constrained.insert(mesh.edge_handle(mesh.find_halfedge(v, p)).idx());  // from v: its valence is small
      constrained.insert(mesh.edge_handle(mesh.find_halfedge(v, q)).idx());
      // Keep the seam list in loop order.
      for (size_t k = 0; k < seam.size(); ++k) {
        const size_t k1 = (k + 1) % seam.size();
        if ((seam[k] == p && seam[k1] == q) || (seam[k] == q && seam[k1] == p)) {
          seam.insert(seam.begin() + std::ptrdiff_t(k + 1), v);
          break;
        }
      }
      after_insert(v);
    };
    while (!bad.empty() && steiner < budget) {
      const FH f = bad.front();
      bad.pop_front();
      if (mesh.status(f).deleted() || min_angle_deg(mesh, f) >= opt.refine_min_angle_deg) continue;
      const int o = mesh.property(origin, f);
      if (o == 0) continue;
      const auto vs = face_vertices(mesh, f);
      const glm::dvec3 A = pos(mesh, vs[0]), ab = pos(mesh, vs[1]) - A, ac = pos(mesh, vs[2]) - A;
      const glm::dvec3 nrm = glm::cross(ab, ac);
      const double n2 = glm::dot(nrm, nrm);
      if (n2 == 0.0) continue;
      const glm::dvec3 cc = A + (glm::dot(ac, ac) * glm::cross(nrm, ab) + glm::dot(ab, ab) * glm::cross(ac, nrm)) / (2.0 * n2);
      const glm::dvec2 cuv = ip.to_plane(cc);
      // Encroached seam edge among the pieces of this original face?
      // Walk from the bad triangle to its circumcentre inside the original face. A segment in the way, or
      // one whose diametral circle holds the circumcentre, is split at its midpoint instead (Ruppert): a
      // seam edge at a point on the loop, a piece of an original edge at a point on that edge (its
      // neighbour is split with it, so the mesh stays conformal).
      auto segment = [&](EH e) { return constrained.count(e.idx()) > 0 || !flippable(e); };
      auto encroaches = [&](EH e) {
        const HH h = mesh.halfedge_handle(e, 0);
        const glm::dvec3 p = pos(mesh, mesh.from_vertex_handle(h)), q = pos(mesh, mesh.to_vertex_handle(h));
        return glm::length(cc - 0.5 * (p + q)) < 0.5 * glm::length(q - p);
      };
      const Located at = locate(f, cuv, segment);
      EH split_me;
      if (!at.face.is_valid()) {
        if (at.blocked.is_valid() && encroaches(at.blocked)) split_me = at.blocked;
        else continue;
      } else {
        for (auto e : mesh.fe_range(at.face))
          if (segment(e) && encroaches(e)) { split_me = e; break; }
      }
      if (split_me.is_valid()) {
        if (constrained.count(split_me.idx())) {
          split_seam_edge(split_me);
        } else {
          for (int side = 0; side < 2; ++side) {
            const FH g = mesh.face_handle(mesh.halfedge_handle(split_me, static_cast<unsigned>(side)));
            if (g.is_valid()) touch(g);
          }
          const HH h = mesh.halfedge_handle(split_me, 0);
          const glm::dvec3 mid = 0.5 * (pos(mesh, mesh.from_vertex_handle(h)) + pos(mesh, mesh.to_vertex_handle(h)));
          const VH v = mesh.add_vertex(to_om(mid));
          mesh.split_copy(split_me, v);
          after_insert(v);
        }
        continue;
      }
      if (!in_original(o, cuv)) continue;
      {
        const FH piece = at.face;
        const auto ps = face_vertices(mesh, piece);
        const glm::dvec2 a = uv(ps[0]), b = uv(ps[1]), c = uv(ps[2]);
        const double area = orient(a, b, c);
        const double w[3] = {orient(b, c, cuv) / area, orient(c, a, cuv) / area, orient(a, b, cuv) / area};
        int on_edge = -1;
        for (int k = 0; k < 3; ++k)
          if (w[k] <= 1e-9) on_edge = k;
        const VH v = mesh.add_vertex(to_om(cc));
        if (on_edge >= 0) {
          const EH e = mesh.edge_handle(opposite_halfedge_in(mesh, piece, ps[size_t(on_edge)]));
          mesh.split_copy(e, v);  // an inner edge: segments were handled above
        } else {
          mesh.split_copy(piece, v);
        }
        after_insert(v);
      }
    }
  }
  R.steiner_points = steiner;

  double smallest = 180.0;
  for (int fi : pieces) smallest = std::min(smallest, min_angle_deg(mesh, FH(fi)));
  R.smallest_new_angle_deg = smallest;

  // Inside: flood fill from the left of the seam (the loop runs counter-clockwise on the plane), marking
  // faces with the new region id as it goes (O(enclosed faces), no other bookkeeping).
  const int region = mesh.allocate_region();
  const size_t n_seam = seam.size();
  std::vector<HH> h_in(n_seam), h_out(n_seam);
  for (size_t k = 0; k < n_seam; ++k) {
    h_in[k] = mesh.find_halfedge(seam[k], seam[(k + 1) % n_seam]);
    assert(h_in[k].is_valid());
    h_out[k] = mesh.opposite_halfedge_handle(h_in[k]);
  }
  {
    std::vector<FH> stack{mesh.face_handle(h_in[0])};
    assert(stack[0].is_valid());
    mesh.set_region(stack[0], region);
    while (!stack.empty()) {
      const FH f = stack.back();
      stack.pop_back();
      for (auto he : mesh.fh_range(f)) {
        if (constrained.count(mesh.edge_handle(he).idx())) continue;
        const FH g = mesh.face_handle(mesh.opposite_halfedge_handle(he));
        if (g.is_valid() && mesh.region(g) != region) {
          mesh.set_region(g, region);
          stack.push_back(g);
        }
      }
    }
  }
  // Separate along the seam by halfedge surgery, O(seam): each seam vertex s_k gets a copy c_k for the
  // inside; each seam edge keeps its inside halfedge and gets a new twin edge for the outside face.
  //   panel side:     g0[k] = s_{k+1} -> s_k takes over h_out[k] in the outside face; its twin
  //                   g1[k] = s_k -> s_{k+1} is the boundary of the hole.
  //   sub-panel side: h_in[k] = c_k -> c_{k+1} stays in the inside face; h_out[k] = c_{k+1} -> c_k becomes
  //                   its boundary.
  std::vector<VH> copy(n_seam);
  for (size_t k = 0; k < n_seam; ++k) {
    const OpenMesh::Vec3d p = mesh.point(seam[k]);  // a copy: add_vertex may reallocate the point array
    copy[k] = mesh.add_vertex(p);
  }
  // Incoming halfedges of the inside wedge at s_k now point at c_k (inside faces keep their links).
  for (size_t k = 0; k < n_seam; ++k) {
    const HH first = h_in[(k + n_seam - 1) % n_seam];  // s_{k-1} -> s_k, inside face on its left
    HH h = first;
    for (size_t guard = 0; guard < mesh.n_halfedges(); ++guard) {
      mesh.set_vertex_handle(h, copy[k]);
      const HH out = mesh.next_halfedge_handle(h);  // leaves s_k inside the face of h
      if (out == h_in[k]) break;
      h = mesh.opposite_halfedge_handle(out);
      assert(mesh.face_handle(h).is_valid() && mesh.region(mesh.face_handle(h)) == region);
    }
  }
  std::vector<HH> g0(n_seam), g1(n_seam);
  for (size_t k = 0; k < n_seam; ++k) {
    const size_t k1 = (k + 1) % n_seam;
    const HH ho = h_out[k];
    const FH outside = mesh.face_handle(ho);
    assert(outside.is_valid() && mesh.region(outside) != region);
    g0[k] = mesh.new_edge(seam[k1], seam[k]);  // to-vertex s_k
    g1[k] = mesh.opposite_halfedge_handle(g0[k]);
    // g0 takes h_out's place in the outside face.
    const HH nx = mesh.next_halfedge_handle(ho), pv = mesh.prev_halfedge_handle(ho);
    mesh.set_face_handle(g0[k], outside);
    mesh.set_next_halfedge_handle(g0[k], nx);
    mesh.set_next_halfedge_handle(pv, g0[k]);
    if (mesh.halfedge_handle(outside) == ho) mesh.set_halfedge_handle(outside, g0[k]);
    // h_out becomes the sub-panel's boundary: c_{k+1} -> c_k.
    mesh.set_vertex_handle(ho, copy[k]);
    mesh.set_face_handle(ho, FH());
    mesh.set_face_handle(g1[k], FH());
  }
  for (size_t k = 0; k < n_seam; ++k) {
    const size_t k1 = (k + 1) % n_seam, km = (k + n_seam - 1) % n_seam;
    mesh.set_next_halfedge_handle(g1[k], g1[k1]);        // hole: s_k -> s_{k+1} -> s_{k+2}
    mesh.set_next_halfedge_handle(h_out[k], h_out[km]);  // sub-panel rim: c_{k+1} -> c_k -> c_{k-1}
    mesh.set_halfedge_handle(seam[k], g1[k]);            // boundary vertices start at their boundary halfedge
    mesh.set_halfedge_handle(copy[k], h_out[km]);
    const uint8_t flags = uint8_t(kEdgeSeam | kEdgeOutline);
    mesh.set_feature(mesh.edge_handle(h_in[k]), flags);
    mesh.set_feature(mesh.edge_handle(g0[k]), flags);
  }
  // New faces on the panel side (the split pieces outside) go into the index too.
  for (int fi : pieces)
    if (!mesh.status(FH(fi)).deleted()) index.insert(mesh, FH(fi));
  for (size_t k = 0; k < n_seam; ++k) {
    for (VH w : {seam[k], copy[k]}) {
      OpenMesh::Vec3d nsum(0, 0, 0);
      for (auto f : mesh.vf_range(w)) nsum += mesh.calc_face_normal(f);
      mesh.set_normal(w, nsum.norm() > 0 ? nsum / nsum.norm() : nsum);
    }
  }
  for (int fi : pieces)
    if (!mesh.status(FH(fi)).deleted()) mesh.set_normal(FH(fi), mesh.calc_face_normal(FH(fi)));
  for (int fi : pieces) mesh.property(origin, FH(fi)) = 0;
  R.subpanel_region = region;
  R.loop_vertices = seam.size();
  R.seam = seam;
  R.cut_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  // ---- report (not timed): areas, counts, the sub-panel's boundary
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted()) continue;
    auto vs = face_vertices(mesh, f);
    const double a = 0.5 * glm::length(glm::cross(pos(mesh, vs[1]) - pos(mesh, vs[0]), pos(mesh, vs[2]) - pos(mesh, vs[0])));
    if (mesh.region(f) == region) { R.area_subpanel += a; ++R.subpanel_faces; }
    else { R.area_panel += a; ++R.panel_faces; }
  }
  R.area_before = R.area_panel + R.area_subpanel;
  R.average_normal = region_normal(mesh, region);
  {
    std::unordered_set<int> verts, seen_he;
    size_t loops = 0;
    for (auto f : mesh.faces()) {
      if (mesh.status(f).deleted() || mesh.region(f) != region) continue;
      for (auto he : mesh.fh_range(f)) {
        verts.insert(mesh.to_vertex_handle(he).idx());
        const HH op = mesh.opposite_halfedge_handle(he);
        if (!mesh.is_boundary(op) || seen_he.count(op.idx())) continue;
        ++loops;
        HH c = op;
        size_t guard = 0;
        do { seen_he.insert(c.idx()); c = mesh.next_halfedge_handle(c); } while (c != op && ++guard < mesh.n_halfedges());
      }
    }
    R.subpanel_vertices = verts.size();
    R.subpanel_boundary_loops = loops;
  }
  return R;
}

glm::dvec3 region_normal(const PanelMesh& mesh, int region) {
  glm::dvec3 n(0.0);
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted() || mesh.region(f) != region) continue;
    auto vs = face_vertices(mesh, f);
    n += 0.5 * glm::cross(pos(mesh, vs[1]) - pos(mesh, vs[0]), pos(mesh, vs[2]) - pos(mesh, vs[0]));
  }
  const double len = glm::length(n);
  return len > 0 ? n / len : n;
}

RegionMove move_region(PanelMesh& mesh, VisibilityIndex* index, int region, const glm::dvec3& offset) {
  RegionMove mv;
  mv.region = region;
  std::unordered_set<int> moved;
  std::vector<FH> faces;
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted() || mesh.region(f) != region) continue;
    faces.push_back(f);
    for (auto v : mesh.fv_range(f)) {
      if (!moved.insert(v.idx()).second) continue;
      bool only_region = true;
      for (auto g : mesh.vf_range(v)) only_region &= mesh.region(g) == region;
      if (!only_region) continue;
      mv.original.emplace_back(v, mesh.point(v));
      mesh.set_point(v, mesh.point(v) + to_om(offset));
    }
  }
  if (index)
    for (FH f : faces) index->insert(mesh, f);
  return mv;
}

void move_region_back(PanelMesh& mesh, VisibilityIndex* index, const RegionMove& mv) {
  for (const auto& [v, p] : mv.original) mesh.set_point(v, p);
  if (index)
    for (auto f : mesh.faces())
      if (!mesh.status(f).deleted() && mesh.region(f) == mv.region) index->insert(mesh, f);
}

PanelMesh extract_region(const PanelMesh& mesh, int region, bool invert) {
  PanelMesh out;
  out.axes = mesh.axes;
  std::unordered_map<int, VH> map;
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted() || ((mesh.region(f) == region) == invert)) continue;
    std::array<VH, 3> t;
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      auto [it, fresh] = map.try_emplace(v.idx(), VH());
      if (fresh) it->second = out.add_vertex(mesh.point(v));
      t[size_t(k++)] = it->second;
    }
    const FH g = out.add_face(t[0], t[1], t[2]);
    if (g.is_valid()) {
      out.set_region(g, mesh.region(f));
      out.note_region(mesh.region(f));
    }
  }
  update_normals(out);
  return out;
}

}  // namespace tapeline::geometry
