// How a mesh file is read (its unit and the safe repairs), and the lines that say what its load found: shared by
// every command that reads a mesh and by the review app.
#pragma once

#include "tapeline/geometry/mesh/mesh_io.hpp"

#include <string>
#include <vector>

namespace tapeline::app {

// --units, --repair, --weld-tolerance.
struct MeshFileArgs {
  std::string units = "mm";  // the file's unit: mm | cm | m | in (the mesh is in mm after loading)
  bool repair = false;       // weld, drop degenerate / duplicate / non-finite faces, orient consistently
  double weld_mm = geometry::LoadOptions{}.weld_tolerance_mm;  // --repair's weld distance, mm
};

// The load report's lines for stderr, each naming the file: every warning ("tapeline: PATH: warning: ..."), what the
// repair changed ("... repaired: ..."), and, with `offer_repair`, where the repair would change the mesh, one line
// saying what --repair does.
std::vector<std::string> load_warning_lines(const std::string& path, const geometry::MeshReport& report,
                                            bool offer_repair);

}  // namespace tapeline::app
