// The generator's 2-D domain mesh and its level-set cuts: a feature curve (an isoline of a signed distance, a
// corner's radial ray) is embedded by snapping nearby unlocked vertices onto it and splitting the triangles it
// crosses, so that the curve runs along mesh edges exactly. Internal to geometry/mesh.
// Supports: cuts restricted to a region (neighbours split too, so the mesh stays conformal), candidate lists for
// local cuts. Does not support: a level set crossing one triangle edge twice (the grid spacing is capped so that
// it cannot).
#pragma once

#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace tapeline::geometry::mesh_steps {

struct Domain {
  std::vector<glm::dvec2> p;
  std::vector<std::array<uint32_t, 3>> t;  // counter-clockwise in (x, y)
  std::vector<uint8_t> locked;
};

// Embeds the zero set of phi. Only triangles whose centroid satisfies `region` are cut (null = all); edges
// split for them are split in their neighbours too, so the mesh stays conformal. With `candidates`, only
// those triangles are examined (they must include every region triangle and its neighbours); triangles
// the cut creates are appended to it. snap_fraction, h_max: vertices closer than snap_fraction × h_max (and
// × their shortest edge) to the level set move onto it; h_max in mm.
void cut_level_set(Domain& D, const std::function<double(glm::dvec2)>& phi, double snap_fraction, double h_max,
                   const std::function<bool(glm::dvec2)>& region = nullptr,
                   std::vector<uint32_t>* candidates = nullptr);

}  // namespace tapeline::geometry::mesh_steps
