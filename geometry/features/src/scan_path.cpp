// The scan path's first steps (feature_curves.hpp, steps 1-2 and the border chains): face geometry,
// normals averaged over a geodesic neighbourhood, curved faces above the noise floor, small regions
// absorbed, borders between curved and flat chained with their frames. The cross-section re-location
// (cross_section.cpp) and the curves' assembly (refined_curves.cpp) follow.
// Supports: noisy, irregular, non-manifold meshes with holes. Does not support: fillets only one or two
// faces across (see feature_curves.hpp).
#include "chains.hpp"
#include "cross_section.hpp"
#include "extraction_paths.hpp"
#include "feature_common.hpp"
#include "finish_curves.hpp"
#include "parallel_blocks.hpp"
#include "scan_tables.hpp"
#include "sharp_support.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <limits>
#include <optional>

namespace tapeline::geometry::feature_steps {

using detail::parallel_blocks;
using detail::worker_count;

// Face centroids and longest edges, the median edge (a sample of each face's first edge), the radius.
void scan_face_geometry(const PanelMesh& mesh, const FaceTables& faces, const FeatureOptions& o, ScanTables& s) {
  const std::size_t nf = faces.normal.size();
  const auto& fv = faces.vertices;
  s.centroid.assign(nf, glm::dvec3(0.0));
  s.longest_edge.assign(nf, 0.0);
  auto& fc = s.centroid;
  auto& fl = s.longest_edge;
  auto point = [&](std::size_t i, std::size_t k) { return g(mesh.point(PanelMesh::VertexHandle(int(fv[i][k])))); };
  parallel_blocks(nf, o.threads, kFaceBlock, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (mesh.status(PanelMesh::FaceHandle(int(i))).deleted()) continue;
      const glm::dvec3 p[3] = {point(i, 0), point(i, 1), point(i, 2)};
      fc[i] = (p[0] + p[1] + p[2]) / 3.0;
      fl[i] = std::max({glm::length(p[1] - p[0]), glm::length(p[2] - p[1]), glm::length(p[0] - p[2])});
    }
  });
  const double median_edge = median_edge_length(mesh, faces);
  s.median_edge = median_edge;
  s.rho = o.normal_radius_mm > 0 ? o.normal_radius_mm : 1.2 * median_edge;
}

namespace {

// Curvature below this many times the averaged normals' median roughness is noise.
constexpr double kNoiseFloorFactor = 3.0;

// Face neighbours across each edge (-1: none), in the mesh's halfedge order: the walks below use them.
void face_neighbours(const PanelMesh& mesh, const FaceTables& faces, int threads, ScanTables& s) {
  const std::size_t nf = faces.normal.size();
  const auto& alive = faces.alive;
  s.neighbours.assign(nf, {-1, -1, -1});
  auto& ff = s.neighbours;
  parallel_blocks(nf, threads, kFaceBlock, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (!alive[i]) continue;
      std::size_t k = 0;
      for (auto h : mesh.fh_range(PanelMesh::FaceHandle(int(i)))) {
        if (k == 3) break;
        ff[i][k++] = mesh.opposite_face_handle(h).idx();
      }
    }
  });
}

// 1. Normals averaged over a geodesic neighbourhood (faces reached through edges, centroids within rho).
void average_normals(const FaceTables& faces, int threads, ScanTables& s) {
  const std::size_t nf = faces.normal.size();
  const auto& fn = faces.normal;
  const auto& fa = faces.area;
  const auto& alive = faces.alive;
  const auto& ff = s.neighbours;
  const auto& fc = s.centroid;
  const double rho2 = s.rho * s.rho;
  s.averaged_normal.assign(nf, glm::dvec3(0.0));
  auto& sn = s.averaged_normal;
  // Per face, what a walk reads of it, side by side: its centroid, its area-weighted normal, its live
  // neighbours (the sentinel record nf where there is none or it is dead: its centroid is infinitely far, so
  // the walk tests it like any other and never takes it, without a branch).
  // In single precision: a centroid to ~6e-5 mm at a panel's 700 mm (the radius test moves by that), a weighted
  // normal to ~1e-7 (the sums are kept in double); half the bytes a walk pulls through the caches.
  struct WalkFace {
    glm::vec3 centroid, weighted;
    std::array<uint32_t, 3> next;
  };
  const auto sentinel = uint32_t(nf);
  std::vector<WalkFace> wf(nf + 1);
  wf[nf] = {.centroid = glm::vec3(std::numeric_limits<float>::infinity()), .weighted = glm::vec3(0.0f), .next = {}};
  parallel_blocks(nf, threads, kFaceBlock, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      wf[i].centroid = glm::vec3(fc[i]);
      wf[i].weighted = glm::vec3(fa[i] * fn[i]);
      for (std::size_t k = 0; k < 3; ++k) {
        const int32_t o2 = ff[i][k];
        wf[i].next[k] = o2 >= 0 && alive[std::size_t(o2)] ? uint32_t(o2) : sentinel;
      }
    }
  });
  // One per worker, on cache lines of its own: the queue's end moves with every face reached, and another
  // worker's vector headers on the same line would bounce it between the cores (the walks did not scale).
  struct alignas(64) Walk {
    std::vector<uint32_t> stamp, queue;  // stamp[f] = i + 1: f reached from face i (f = nf: the sentinel)
  };
  std::vector<Walk> walks(worker_count(nf, threads, kFaceBlock));
  parallel_blocks(nf, threads, kFaceBlock, [&](std::size_t worker, std::size_t begin, std::size_t end) {
    auto& stamp = walks[worker].stamp;
    auto& queue = walks[worker].queue;
    if (stamp.empty()) {
      stamp.assign(nf + 1, 0);
      queue.assign(1024, 0);  // grown below: a walk writes up to 3 past the last face taken
    }
    for (std::size_t i = begin; i < end; ++i) {
      if (!alive[i]) continue;
      glm::dvec3 sum(0.0);
      queue[0] = uint32_t(i);
      std::size_t taken = 1;
      const auto mark = uint32_t(i + 1);
      stamp[i] = mark;
      const glm::vec3 ci = wf[i].centroid;
      for (std::size_t q = 0; q < taken; ++q) {
        if (queue.size() < taken + 3) queue.resize(2 * queue.size());
        const WalkFace& f = wf[queue[q]];
        sum += glm::dvec3(f.weighted);
        // Without branches (whether a neighbour was seen and whether it lies within rho are a coin toss near
        // the walk's rim): the neighbour is written at the queue's end and kept there only when taken.
        for (const uint32_t gidx : f.next) {
          const bool seen = stamp[gidx] == mark;
          stamp[gidx] = mark;
          const glm::vec3 d = wf[gidx].centroid - ci;
          queue[taken] = gidx;
          taken += std::size_t(!seen & (double(glm::dot(d, d)) <= rho2));
        }
      }
      const double l = glm::length(sum);
      sn[i] = l > 0 ? sum / l : fn[i];
    }
  });
}

// 2. Curvature across each edge: the averaged normals' turn per centroid distance (-1: not interior), 1/mm.
std::vector<double> edge_curvatures(const PanelMesh& mesh, const FaceTables& faces, const ScanTables& s) {
  const auto& alive = faces.alive;
  const auto& sn = s.averaged_normal;
  const auto& fc = s.centroid;
  std::vector<double> edge_kappa(mesh.n_edges(), -1.0);
  for (auto e : mesh.edges()) {
    const auto h = mesh.halfedge_handle(e, 0);
    const auto f0 = mesh.face_handle(h), f1 = mesh.opposite_face_handle(h);
    if (!f0.is_valid() || !f1.is_valid()) continue;
    const auto a = std::size_t(f0.idx()), b = std::size_t(f1.idx());
    if (!alive[a] || !alive[b]) continue;
    const double angle = std::acos(std::clamp(glm::dot(sn[a], sn[b]), -1.0, 1.0));
    const double dist = std::max(glm::length(fc[a] - fc[b]), 1e-9);
    edge_kappa[std::size_t(e.idx())] = angle / dist;
  }
  return edge_kappa;
}

// Noise left after the averaging sets a floor under 1 / max_radius: curvature under kNoiseFloorFactor
// times the noise's (median roughness, below) is not told from noise (a 0.1 mm scan at 1.4 mm edges), 1/mm.
double curvature_floor(const FaceTables& faces, const ScanTables& s, const FeatureOptions& o) {
  const std::size_t nf = faces.normal.size();
  const auto& alive = faces.alive;
  const auto& ff = s.neighbours;
  const auto& sn = s.averaged_normal;
  const auto& fc = s.centroid;
  double kappa_min = 1.0 / o.max_radius_mm;
  // Noise left in the averaged normals, apart from the shape: a face's averaged normal against the mean
  // of its neighbours' (the shape's own bending cancels to first order), per centroid distance.
  std::vector<double> rough;
  for (std::size_t i = 0; i < nf && rough.size() < 400'000; ++i) {
    if (!alive[i]) continue;
    glm::dvec3 m(0.0);
    double d = 0.0;
    int k = 0;
    for (const int32_t o2 : ff[i]) {
      if (o2 < 0 || !alive[std::size_t(o2)]) continue;
      m += sn[std::size_t(o2)];
      d += glm::length(fc[std::size_t(o2)] - fc[i]);
      ++k;
    }
    if (k < 3 || !(glm::length(m) > 0)) continue;
    rough.push_back(std::acos(std::clamp(glm::dot(glm::normalize(m), sn[i]), -1.0, 1.0)) / (d / k));
  }
  if (!rough.empty()) {
    std::nth_element(rough.begin(), rough.begin() + std::ptrdiff_t(rough.size() / 2), rough.end());
    kappa_min = std::max(kappa_min, kNoiseFloorFactor * rough[rough.size() / 2]);
  }
  return kappa_min;
}

// Noise makes small curved patches on flat ground and small flat holes in curved bands: connected
// components (through edges) of either kind below min_region_mm2 take the other kind.
void absorb_small_regions(const FaceTables& faces, double min_region_mm2, ScanTables& s) {
  const std::size_t nf = faces.normal.size();
  const auto& fa = faces.area;
  const auto& alive = faces.alive;
  const auto& ff = s.neighbours;
  auto& curved = s.curved;
  std::vector<int> comp(nf, -1);
  std::vector<uint32_t> stack, members;
  for (int pass = 0; pass < 2; ++pass) {
    const char kind = pass == 0 ? 1 : 0;  // curved patches first, then flat holes
    std::fill(comp.begin(), comp.end(), -1);
    for (std::size_t s0 = 0; s0 < nf; ++s0) {
      if (!alive[s0] || curved[s0] != kind || comp[s0] >= 0) continue;
      members.clear();
      stack.assign(1, uint32_t(s0));
      comp[s0] = int(s0);
      double area = 0.0;
      while (!stack.empty()) {
        const uint32_t f = stack.back();
        stack.pop_back();
        members.push_back(f);
        area += fa[f];
        for (const int32_t o2 : ff[f]) {
          if (o2 < 0) continue;
          const auto gi = std::size_t(o2);
          if (!alive[gi] || curved[gi] != kind || comp[gi] >= 0) continue;
          comp[gi] = int(s0);
          stack.push_back(uint32_t(gi));
        }
      }
      if (area < min_region_mm2)
        for (auto f : members) curved[f] = char(1 - kind);
    }
  }
}

// Curved faces: averaged normals turning faster than the floor across an edge, small regions absorbed.
void classify_curved(const PanelMesh& mesh, const FaceTables& faces, const FeatureOptions& o, ScanTables& s) {
  const std::size_t nf = faces.normal.size();
  const std::vector<double> edge_kappa = edge_curvatures(mesh, faces, s);
  const double kappa_min = curvature_floor(faces, s, o);
  s.curved.assign(nf, 0);
  auto& curved = s.curved;
  for (auto e : mesh.edges()) {
    if (edge_kappa[std::size_t(e.idx())] < kappa_min) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    curved[std::size_t(mesh.face_handle(h).idx())] = curved[std::size_t(mesh.opposite_face_handle(h).idx())] = 1;
  }
  if (o.min_region_mm2 > 0.0) absorb_small_regions(faces, o.min_region_mm2, s);
}

// Per chain point: the direction into the curved side and the flat side's normal.
void add_frames(const PanelMesh& mesh, const ScanTables& s, const FeatureOptions& o, Chain& c) {
  const auto& curved = s.curved;
  const auto& sn = s.averaged_normal;
  const auto& fc = s.centroid;
  const double rho = s.rho;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const int edge = c.edges[std::min(i, c.edges.size() - 1)];
    const auto h = mesh.halfedge_handle(PanelMesh::EdgeHandle(edge), 0);
    PanelMesh::FaceHandle fcurved = mesh.face_handle(h), fflat = mesh.opposite_face_handle(h);
    if (!curved[std::size_t(fcurved.idx())]) std::swap(fcurved, fflat);
    const glm::dvec3 a = g(mesh.point(mesh.from_vertex_handle(h))), b = g(mesh.point(mesh.to_vertex_handle(h)));
    // The chain's direction over about ±2 normal radii, not its own (zig-zagging) mesh edge's.
    const glm::dvec3 t = chain_tangent(c.points, c.closed, i, o.tangent_span_factor * rho, glm::normalize(b - a));
    const glm::dvec3 n = sn[std::size_t(fflat.idx())];
    glm::dvec3 u = glm::cross(n, t);
    if (glm::dot(u, fc[std::size_t(fcurved.idx())] - 0.5 * (a + b)) < 0) u = -u;
    const double ul = glm::length(u);
    c.into_curved.push_back(ul > 0 ? u / ul : glm::dvec3(0.0));
    c.normal.push_back(n);
  }
}

struct BorderChains {
  std::vector<Chain> borders;   // curved | flat, with frames
  std::vector<Chain> outlines;  // the mesh boundary
};

// Border edges: curved | flat, and the mesh boundary, chained.
BorderChains border_chains(const PanelMesh& mesh, const FaceTables& faces, const ScanTables& s,
                           const FeatureOptions& o) {
  const auto& alive = faces.alive;
  const auto& curved = s.curved;
  EdgeAdjacency adj_border, adj_outline;  // vertex -> edges
  for (auto e : mesh.edges()) {
    if (mesh.status(e).deleted()) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const auto f0 = mesh.face_handle(h), f1 = mesh.opposite_face_handle(h);
    const bool b0 = f0.is_valid() && alive[std::size_t(f0.idx())], b1 = f1.is_valid() && alive[std::size_t(f1.idx())];
    const auto v0 = mesh.from_vertex_handle(h).idx(), v1 = mesh.to_vertex_handle(h).idx();
    if (b0 != b1) {
      adj_outline[v0].push_back(e.idx());
      adj_outline[v1].push_back(e.idx());
    } else if (b0 && b1 && curved[std::size_t(f0.idx())] != curved[std::size_t(f1.idx())]) {
      adj_border[v0].push_back(e.idx());
      adj_border[v1].push_back(e.idx());
    }
  }
  BorderChains out{trace_chains(mesh, adj_border), {}};
  for (auto& c : out.borders) add_frames(mesh, s, o, c);
  out.outlines = trace_chains(mesh, adj_outline);
  return out;
}

}  // namespace

void extract_scan(const PanelMesh& mesh, const FaceTables& faces, const CreaseEdges& creases, const FeatureOptions& o,
                  FeatureCurveSet& set) {
  ScanTables s;
  scan_face_geometry(mesh, faces, o, s);
  set.normal_radius_mm = s.rho;
  face_neighbours(mesh, faces, o.threads, s);
  average_normals(faces, o.threads, s);
  // The tables the cross-sections read, the closest-point index and the sections' face records (neither needs the
  // classification: 60-90 and 45-75 ms at 1M faces), are built each on a thread of its own beside the classification
  // and the borders (110-130 ms) where a second thread is allowed.
  const bool beside = worker_count(faces.normal.size(), o.threads, kFaceBlock) > 1;
  std::optional<ClosestPointIndex> closest;
  std::optional<CrossSection> section;
  auto build_closest = [&] { closest.emplace(mesh); };
  auto build_section = [&] { section.emplace(mesh, faces, s, o); };
  std::future<void> closest_job, section_job;
  if (beside) {
    closest_job = std::async(std::launch::async, build_closest);
    section_job = std::async(std::launch::async, build_section);
  }
  classify_curved(mesh, faces, o, s);
  BorderChains chains = border_chains(mesh, faces, s, o);

  // 3. Cross-section re-location of every border point.
  if (beside) {
    closest_job.get();
    section_job.get();
  } else {
    build_closest();
    build_section();
  }
  const RefinedChains refined = section->refine_chains(chains.borders, *closest);
  std::vector<RawCurve> curves = refined_curves(refined, o);
  // Where the mesh is not noise (creases.on), its sharp lines are the crease step's: the section fit's narrow
  // ramps there are averaged facets of a coarse curved surface, or a crease's duplicate a facet's width off it.
  // Elsewhere (a noisy mesh) a sharp line must have bent edges beside it: on a coarse remeshed surface a fillet a
  // few facets across reads as one.
  if (creases.on)
    std::erase_if(curves, [](const RawCurve& c) { return c.type == FeatureCurveType::sharp; });
  else
    drop_unsupported_sharps(mesh, faces, s, *closest, o, curves);
  for (const auto& c : chains.outlines) curves.push_back({c.points, c.closed, FeatureCurveType::outline, 0.0});
  for (auto& c : crease_curves(mesh, creases, o)) curves.push_back(std::move(c));

  // 4. Clean-up.
  finish_curves(curves, o, set, &*closest);
}

}  // namespace tapeline::geometry::feature_steps
