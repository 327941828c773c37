// Loop projection onto the panel (see project_loop.hpp). Steps per segment: gather the nearby faces' visible edge
// crossings, sort them, lift the points, check the pieces between them.
#include "tapeline/geometry/sketch/project_loop.hpp"

#include "tapeline/geometry/core/format.hpp"

#include "piece_geometry.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

namespace tapeline::geometry {

namespace {

using FH = PanelMesh::FaceHandle;
using HH = PanelMesh::HalfedgeHandle;

using sketch_steps::cross2;

struct Crossing {
  double t = 0.0;  // along the segment, 0..1
  glm::dvec3 point{0.0};
  int faces[2] = {-1, -1};  // the edge's faces
};

// The visible crossings of segment p..q with the projected edges of the faces near it (scratch: reused buffers).
struct Scratch {
  std::vector<uint32_t> faces;
  std::vector<int> seen;
  std::vector<Crossing> found;
};

void edge_crossings(const PanelMesh& mesh, const VisibilityIndex& index, glm::dvec2 p, glm::dvec2 q,
                    const LoopProjectionOptions& o, Scratch& w, std::vector<Crossing>& out) {
  const ImagingPlane& plane = index.plane();
  out.clear();
  w.faces.clear();
  w.seen.clear();
  w.found.clear();
  const glm::dvec2 r = q - p;
  index.faces_near(glm::min(p, q), glm::max(p, q), w.faces);
  for (const uint32_t fi : w.faces) {
    const FH f{int(fi)};
    if (std::size_t(fi) >= mesh.n_faces() || mesh.status(f).deleted()) continue;
    for (const HH h : mesh.fh_range(f)) {
      const int e = mesh.edge_handle(h).idx();
      if (std::find(w.seen.begin(), w.seen.end(), e) != w.seen.end()) continue;
      w.seen.push_back(e);
      const glm::dvec3 A = to_glm(mesh.point(mesh.from_vertex_handle(h))),
                       B = to_glm(mesh.point(mesh.to_vertex_handle(h)));
      const glm::dvec2 a = plane.to_plane(A), s = plane.to_plane(B) - a;
      const double den = cross2(r, s);
      if (den == 0.0) continue;  // parallel: the loop runs along the edge or beside it, no crossing
      const double t = cross2(a - p, s) / den, lambda = cross2(a - p, r) / den;
      if (t <= 0.0 || t >= 1.0 || lambda < 0.0 || lambda > 1.0) continue;
      const glm::dvec3 X = A + lambda * (B - A);
      const auto hit = index.first_hit(mesh, p + t * r);
      if (!hit || std::abs(hit->depth - plane.depth(X)) > o.occlusion_tolerance_mm) continue;  // hidden edge
      const HH g = mesh.opposite_halfedge_handle(h);
      w.found.push_back({t, X, {f.idx(), mesh.is_boundary(g) ? -1 : mesh.face_handle(g).idx()}});
    }
  }
  std::sort(w.found.begin(), w.found.end(), [](const Crossing& x, const Crossing& y) { return x.t < y.t; });
  for (const auto& c : w.found)
    if (out.empty() || c.t - out.back().t > o.edge_merge) out.push_back(c);
}

bool shares_face(const int (&a)[2], const int (&b)[2]) {
  for (const int x : a)
    if (x >= 0 && (x == b[0] || x == b[1])) return true;
  return false;
}

std::optional<VisibilityIndex::Hit> hit_point(const PanelMesh& mesh, const VisibilityIndex& index, glm::dvec2 uv,
                                              glm::dvec3& out) {
  const auto hit = index.first_hit(mesh, uv);
  if (!hit) return hit;
  out = index.plane().from_plane(uv) + hit->depth * index.plane().forward;
  return hit;
}

}  // namespace

std::optional<glm::dvec3> surface_point(const PanelMesh& mesh, const VisibilityIndex& index, glm::dvec2 uv) {
  glm::dvec3 p{0.0};
  if (!hit_point(mesh, index, uv, p)) return std::nullopt;
  return p;
}

tl::expected<ProjectedLoop, std::string> project_loop(const PanelMesh& mesh, const VisibilityIndex& index,
                                                      std::span<const glm::dvec2> loop,
                                                      const LoopProjectionOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (loop.size() < 3) return tl::unexpected(std::string("a loop needs at least three points"));
  for (std::size_t i = 0; i < loop.size(); ++i)
    if (!std::isfinite(loop[i].x) || !std::isfinite(loop[i].y))
      return tl::unexpected(detail::fmt("loop point %zu is not finite", i));
  ProjectedLoop out;
  out.loop_points = loop.size();
  auto miss = [&](std::size_t seg, glm::dvec2 uv, std::string why) { out.misses.push_back({seg, uv, std::move(why)}); };
  std::vector<std::size_t> segment_of;          // the loop segment each point lies on
  std::vector<std::array<int, 2>> point_faces;  // the faces each point lies on (a loop point: its first hit)
  Scratch scratch;
  std::vector<Crossing> crossings;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const glm::dvec2 p = loop[i], q = loop[(i + 1) % loop.size()];
    segment_of.push_back(i);
    glm::dvec3 P{0.0};
    const auto start = hit_point(mesh, index, p, P);
    if (!start) miss(i, p, "no surface under the loop point (off the panel or over a hole)");
    out.points.push_back(start ? P : index.plane().from_plane(p));
    out.uv.push_back(p);
    out.faces.push_back(start ? start->face.idx() : -1);
    point_faces.push_back({start ? start->face.idx() : -1, -1});
    edge_crossings(mesh, index, p, q, o, scratch, crossings);
    for (const auto& c : crossings) {
      out.points.push_back(c.point);
      out.uv.push_back(p + c.t * (q - p));
      out.faces.push_back(-1);  // set below
      point_faces.push_back({c.faces[0], c.faces[1]});
      segment_of.push_back(i);
      ++out.edge_crossings;
    }
  }
  // The pieces. Two consecutive points on a common face bound a piece inside it: no visible edge crosses it (it
  // would be a point between them), so it lies on that face, visible. Otherwise the midpoint's first hit must lie
  // on the straight 3D segment between the ends.
  const std::size_t n = out.points.size();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t segment = segment_of[k];
    const std::size_t m = (k + 1) % n;
    const int a[2] = {point_faces[k][0], point_faces[k][1]}, b[2] = {point_faces[m][0], point_faces[m][1]};
    if (shares_face(a, b)) {
      out.faces[k] = (a[0] >= 0 && (a[0] == b[0] || a[0] == b[1])) ? a[0] : a[1];
      continue;
    }
    const glm::dvec2 mid = 0.5 * (out.uv[k] + out.uv[m]);
    glm::dvec3 M{0.0};
    const auto hit = hit_point(mesh, index, mid, M);
    if (!hit) {
      out.faces[k] = -1;
      if (out.misses.empty() || out.misses.back().segment != segment)
        miss(segment, mid, "no surface under the loop (off the panel or over a hole)");
      continue;
    }
    out.faces[k] = hit->face.idx();
    const glm::dvec3 chord = 0.5 * (out.points[k] + out.points[m]);
    if (glm::length(M - chord) > o.occlusion_tolerance_mm)
      miss(segment, mid,
           detail::fmt("the loop passes behind another part of the panel or over a fold here (a %.2f mm depth jump)",
                       glm::length(M - chord)));
  }
  out.project_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace tapeline::geometry
