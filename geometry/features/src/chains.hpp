// Chains of mesh edges: tracing them from an edge set, pruning short spurs, even re-sampling.
// Supports: open and closed chains, junctions (chains split there), any vertex numbering (results in sorted
// vertex order, deterministic). Does not support: deleted edges in the adjacency (callers leave them out).
#pragma once

#include "tapeline/geometry/mesh/mesh.hpp"

#include <glm/glm.hpp>

#include <unordered_map>
#include <vector>

namespace tapeline::geometry::feature_steps {

// Vertex -> the chain edges at it.
using EdgeAdjacency = std::unordered_map<int, std::vector<int>>;

struct Chain {
  std::vector<int> vertices;  // mesh vertices along the chain
  std::vector<int> edges;     // edges[i] joins vertices[i] and vertices[i + 1] (closed: last joins to first)
  std::vector<glm::dvec3> points;
  std::vector<glm::dvec3> into_curved;  // per point: unit direction from the flat side into the curved side
  std::vector<glm::dvec3> normal;       // per point: the flat side's surface normal
  bool closed = false;
  bool outline = false;
};

// Even re-sampling of a 3-D polyline (closed: around the loop) every `spacing` mm at most, keeping
// per-point attributes by nearest.
Chain resample_chain(const Chain& c, double spacing);

// Chains of edges through vertices, split where a vertex has a number of chain edges other than two (ends
// and junctions); the rest are closed loops.
std::vector<Chain> trace_chains(const PanelMesh& mesh, EdgeAdjacency& adj);

// A chain's direction at point i over about ±span_mm of it (not its own, zig-zagging, mesh edge's), unit, the
// way edge_direction (unit) points; edge_direction where the chain is too short to tell.
glm::dvec3 chain_tangent(const std::vector<glm::dvec3>& points, bool closed, std::size_t i, double span_mm,
                         const glm::dvec3& edge_direction);

// Spurs: a branch that leaves a junction and ends within max_length_mm would become a fragment shorter than
// min_length once chains split at the junction, and would split the curve it hangs off for nothing. They are
// removed (repeatedly: removing one can turn a junction into a plain point of a longer spur). Isolated
// chains are left for the length filter.
void prune_spurs(const PanelMesh& mesh, EdgeAdjacency& adj, double max_length_mm);

}  // namespace tapeline::geometry::feature_steps
