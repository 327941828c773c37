// Face and edge tables of the extraction (see face_tables.hpp).
#include "face_tables.hpp"

#include "feature_common.hpp"
#include "parallel_blocks.hpp"

#include <algorithm>
#include <cmath>

namespace tapeline::geometry::feature_steps {

using detail::parallel_blocks;
using detail::worker_count;

namespace {
// Interior edges sampled (evenly) for the reported median dihedral angle.
}  // namespace

FaceTables face_tables(const PanelMesh& mesh, int threads) {
  const std::size_t nf = mesh.n_faces();
  FaceTables t;
  t.normal.assign(nf, glm::dvec3(0.0));
  t.area.assign(nf, 0.0);
  t.vertices.assign(nf, {0, 0, 0});
  t.alive.assign(nf, 0);
  auto& fn = t.normal;
  auto& fa = t.area;
  auto& fv = t.vertices;
  auto& alive = t.alive;
  parallel_blocks(nf, threads, kFaceBlock, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const PanelMesh::FaceHandle f{int(i)};
      if (mesh.status(f).deleted()) continue;
      uint32_t vi[3] = {0, 0, 0};
      int k = 0;
      for (auto v : mesh.fv_range(f)) {
        if (k < 3) vi[k] = uint32_t(v.idx());
        ++k;
      }
      if (k != 3) continue;
      const glm::dvec3 p0 = g(mesh.point(PanelMesh::VertexHandle(int(vi[0]))));
      const glm::dvec3 n = glm::cross(g(mesh.point(PanelMesh::VertexHandle(int(vi[1])))) - p0,
                                      g(mesh.point(PanelMesh::VertexHandle(int(vi[2])))) - p0);
      const double a2 = glm::length(n);
      fv[i] = {vi[0], vi[1], vi[2]};
      fa[i] = 0.5 * a2;
      fn[i] = a2 > 0 ? n / a2 : glm::dvec3(0.0);
      alive[i] = a2 > 0;
    }
  });
  return t;
}

std::array<PanelMesh::FaceHandle, 2> interior_faces(const PanelMesh& mesh, const std::vector<char>& alive,
                                                    PanelMesh::EdgeHandle e) {
  const std::array<PanelMesh::FaceHandle, 2> none{PanelMesh::FaceHandle(), PanelMesh::FaceHandle()};
  if (mesh.status(e).deleted()) return none;
  const auto h = mesh.halfedge_handle(e, 0);
  const PanelMesh::FaceHandle f0 = mesh.face_handle(h), f1 = mesh.opposite_face_handle(h);
  if (!f0.is_valid() || !f1.is_valid() || !alive[std::size_t(f0.idx())] || !alive[std::size_t(f1.idx())]) return none;
  return {f0, f1};
}

EdgeDihedrals edge_dihedrals(const PanelMesh& mesh, const FaceTables& faces, const FeatureOptions& o) {
  const auto& fn = faces.normal;
  EdgeDihedrals out;
  const std::size_t ne = mesh.n_edges();
  out.cos.assign(ne, 1.0);
  auto& dihedral_cos = out.cos;
  const double exact_cos = std::cos(o.exact_median_dihedral_deg * kPi / 180.0);
  // Per worker: interior edges, and those under exact_median_dihedral_deg.
  const double flat_cos = std::cos(kFlatToRoundingDeg * kPi / 180.0);
  std::vector<std::array<std::size_t, 3>> edge_counts(worker_count(ne, o.threads, kFaceBlock), {0, 0, 0});
  parallel_blocks(ne, o.threads, kFaceBlock, [&](std::size_t worker, std::size_t begin, std::size_t end) {
    // Counted here and added once per block (the workers' counters share a cache line).
    std::array<std::size_t, 3> counts{0, 0, 0};
    for (std::size_t i = begin; i < end; ++i) {
      const auto [f0, f1] = interior_faces(mesh, faces.alive, PanelMesh::EdgeHandle{int(i)});
      if (!f0.is_valid()) continue;
      const double c = std::clamp(glm::dot(fn[std::size_t(f0.idx())], fn[std::size_t(f1.idx())]), -1.0, 1.0);
      dihedral_cos[i] = c;
      ++counts[0];
      counts[1] += c > exact_cos;
      counts[2] += c > flat_cos;
    }
    for (std::size_t k = 0; k < 3; ++k) edge_counts[worker][k] += counts[k];
  });
  for (const auto& c : edge_counts) {
    out.interior += c[0];
    out.below_exact += c[1];
    out.flat += c[2];
  }
  // The median for the report, from an even sample of the interior edges (the decision counts them all).
  {
    std::vector<double> sample;
    const std::size_t stride = std::max<std::size_t>(1, out.interior / kMedianSample);
    std::size_t seen = 0;
    for (std::size_t i = 0; i < ne; ++i)
      if (interior_faces(mesh, faces.alive, PanelMesh::EdgeHandle{int(i)})[0].is_valid() && seen++ % stride == 0)
        sample.push_back(std::acos(dihedral_cos[i]));
    if (!sample.empty()) {
      std::nth_element(sample.begin(), sample.begin() + std::ptrdiff_t(sample.size() / 2), sample.end());
      out.median_deg = sample[sample.size() / 2] * 180.0 / kPi;
    }
  }
  return out;
}

double median_edge_length(const PanelMesh& mesh, const FaceTables& faces) {
  const std::size_t nf = faces.normal.size();
  auto point = [&](std::size_t i, std::size_t k) {
    return g(mesh.point(PanelMesh::VertexHandle(int(faces.vertices[i][k]))));
  };
  std::vector<double> edge_lengths;
  for (std::size_t i = 0; i < nf && edge_lengths.size() < 200'000; ++i)
    if (!mesh.status(PanelMesh::FaceHandle(int(i))).deleted())
      edge_lengths.push_back(glm::length(point(i, 1) - point(i, 0)));
  std::nth_element(edge_lengths.begin(), edge_lengths.begin() + std::ptrdiff_t(edge_lengths.size() / 2),
                   edge_lengths.end());
  return edge_lengths.empty() ? 1.0 : edge_lengths[edge_lengths.size() / 2];
}

}  // namespace tapeline::geometry::feature_steps
