// The load report's lines (see mesh_file.hpp).
#include "mesh_file.hpp"

namespace tapeline::app {

std::vector<std::string> load_warning_lines(const std::string& path, const geometry::MeshReport& r, bool offer_repair) {
  std::vector<std::string> out;
  for (const auto& w : r.warnings) out.push_back("tapeline: " + path + ": warning: " + w);
  for (const auto& w : r.repairs) out.push_back("tapeline: " + path + ": repaired: " + w);
  // What the repair changes (mesh_repair.hpp): it welds, drops bad faces and orients; it does not unfold faces.
  const bool repairable = r.degenerate_faces + r.duplicate_faces + r.duplicate_vertices + r.nonfinite_vertices +
                              r.inconsistent_edges + r.faces_on_duplicated_vertices >
                          0;
  if (repairable && offer_repair)
    out.push_back("tapeline: " + path +
                  ": --repair welds duplicate vertices, drops degenerate, duplicate and non-finite faces and orients "
                  "the faces consistently (tapeline info --repair --out FILE writes a repaired copy)");
  return out;
}

}  // namespace tapeline::app
