// Separating the sub-panel along the seam (see separate_region.hpp).
#include "separate_region.hpp"

#include <cassert>

namespace tapeline::geometry::scissor_steps {

namespace {

// Inside: flood fill from the first seam edge's inside face, marking faces with the region id as it goes
// (O(enclosed faces), no other bookkeeping).
void flood_fill(PanelMesh& mesh, FH start, int region, const std::unordered_set<int>& constrained) {
  std::vector<FH> stack{start};
  assert(stack[0].is_valid());
  mesh.set_region(stack[0], region);
  while (!stack.empty()) {
    const FH f = stack.back();
    stack.pop_back();
    for (auto he : mesh.fh_range(f)) {
      // Every seam edge carries kEdgeSeam (recover_seam sets it, edge splits copy it): the flag first, so the
      // set is asked only at seam edges (and at edges of earlier seams).
      const EH e = mesh.edge_handle(he);
      if ((mesh.feature(e) & kEdgeSeam) && constrained.count(e.idx())) continue;
      const FH g = mesh.face_handle(mesh.opposite_halfedge_handle(he));
      if (g.is_valid() && mesh.region(g) != region) {
        mesh.set_region(g, region);
        stack.push_back(g);
      }
    }
  }
}

}  // namespace

Separated separate_region(PanelMesh& mesh, const std::vector<VH>& seam, const std::unordered_set<int>& constrained) {
  // Inside: the left of the seam (the loop runs counter-clockwise on the plane).
  const int region = mesh.allocate_region();
  const size_t n_seam = seam.size();
  std::vector<HH> h_in(n_seam), h_out(n_seam);
  for (size_t k = 0; k < n_seam; ++k) {
    h_in[k] = mesh.find_halfedge(seam[k], seam[(k + 1) % n_seam]);
    assert(h_in[k].is_valid());
    h_out[k] = mesh.opposite_halfedge_handle(h_in[k]);
  }
  flood_fill(mesh, mesh.face_handle(h_in[0]), region, constrained);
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
  return {region, copy};
}

}  // namespace tapeline::geometry::scissor_steps
