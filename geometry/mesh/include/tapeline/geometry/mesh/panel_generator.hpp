// Deterministic instrument-panel generator with exact ground truth.
//
// The panel is a depth field over the driver's view: x right, y up, the driver looks along forward = -z,
// and the surface point at (x, y) is (x, y, -panel_depth(x, y)); it faces +z, the driver. It is built from:
//   - a base profile in y: a knee face meeting the main face at a SHARP character line, the main
//     (vertical) face, and a fillet of known radius into the receding top pad;
//   - "steps" on the main face: rounded-rectangle plateaus and recesses whose walls are exact circular
//     fillets of known radius + a straight wall (cluster hood, cluster recess, centre stack). The
//     passenger side is left flat for the airbag door and glove box.
// Triangulations: CAD-like (regular grid whose rows follow the base profile; every feature curve and
// fillet strip embedded as a chain of mesh edges by exact level-set cuts) and scan-like (jittered
// irregular grid, optional Gaussian noise along the normal, small holes).
// Ground truth: the crease, both boundaries of every fillet, the outline and, on scans, each hole's rim as
// cut (an outline curve, source "hole_rim", through the rim's vertices without the noise).
// Does not model: overhangs (the surface is a height field), air vents, trim gaps.
#pragma once

#include "tapeline/geometry/mesh/mesh.hpp"

#include <glm/glm.hpp>
#include <tl/expected.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tapeline::geometry {

struct PanelStep {
  std::string name;              // "cluster_hood", …
  glm::dvec2 center{0.0};        // mm, (x, y)
  glm::dvec2 half_size{50.0};    // mm, of the outline at the foot of the wall
  double corner_radius = 20.0;   // mm, in plan view; must exceed the wall's plan width
  double rise = 20.0;            // mm, towards the driver (>0 plateau) or away (<0 recess)
  double wall_angle_deg = 65.0;  // slope of the straight wall from the face plane
  double outer_radius = 5.0;     // mm, fillet at the outline (foot of a plateau, rim of a recess); 0 = sharp
  double inner_radius = 5.0;     // mm, fillet at the inner edge (top of a plateau, floor of a recess); 0 = sharp
};

struct PanelDesign {
  double width = 1400.0;            // mm, x in [-width/2, width/2]
  double height = 420.0;            // mm, y in [0, height]
  double crease_y = 90.0;           // mm, sharp character line between knee face and main face
  double knee_angle_deg = 25.0;     // knee face tilts away from the driver below the crease
  double top_fillet_y = 330.0;      // mm, where the main face starts rolling into the top pad
  double top_fillet_radius = 25.0;  // mm
  double top_angle_deg = 45.0;      // top pad recedes at this angle from the main face
  std::vector<PanelStep> steps;
};

// The bundled design: cluster hood with the cluster recessed in it (driver side, left-hand drive),
// centre stack, flat passenger face.
PanelDesign default_panel_design();

// Surface depth (mm, along forward = -z) at (x, y). Exact.
double panel_depth(const PanelDesign& design, double x, double y);
// The surface point (x, y, -panel_depth(x, y)).
glm::dvec3 panel_point(const PanelDesign& design, double x, double y);
// Distance from p to the analytic surface (mm), by Gauss-Newton from the vertical foot point.
double distance_to_panel(const PanelDesign& design, const glm::dvec3& p);

enum class FeatureType { sharp, fillet_boundary, outline };
const char* to_string(FeatureType t);

struct TruthCurve {
  int id = 0;
  FeatureType type = FeatureType::sharp;
  bool closed = false;
  std::string source;              // "base:crease", "cluster_hood:outer_start", …
  double fillet_radius = 0.0;      // mm, for fillet boundaries
  std::vector<glm::dvec3> points;  // mm, dense (≤ 0.5 mm apart), exactly on the analytic surface
};

enum class Triangulation { cad, scan };

struct GenerateOptions {
  size_t target_faces = 60000;  // faces wanted (the result lands within a few percent)
  uint64_t seed = 1;            // scan-like jitter, noise and holes
  Triangulation triangulation = Triangulation::cad;
  double scan_noise_mm = 0.0;                 // σ of Gaussian noise along the normal (scan only), mm
  int scan_holes = 6;                         // small holes punched in a scan (scan only)
  double outline_chord_tolerance_mm = 0.004;  // max sagitta of the outline across the top fillet, mm
  double fillet_chord_tolerance_mm = 0.15;    // max sagitta of the fillet strips across step fillets (CAD-like), mm
  double feature_chord_tolerance_mm = 0.008;  // max plan-view sagitta of mesh edges along a curved feature, mm
                                              // (sets the radial ray spacing in rounded corners)
  double snap_fraction = 0.3;  // grid vertices closer than this × edge length to a feature are moved onto it
  bool relax_to_fit = true;    // CAD-like: relax the chord tolerances (×2, ×4, … ×16) until target_faces fits
};

struct GeneratedPanel {
  PanelMesh mesh;
  PanelDesign design;
  std::vector<TruthCurve> curves;
  size_t grid_columns = 0, grid_rows = 0;
  double grid_spacing_mm = 0.0;
  GenerateOptions used;  // the options actually used (tolerances after any relaxing)
};

tl::expected<GeneratedPanel, std::string> generate_panel(const PanelDesign& design, const GenerateOptions& options);

// Ground truth as JSON: { "units": "mm", "generator": {...}, "design": {...}, "curves": [ {id, type, closed,
// source, fillet_radius, points} ] } (the curves schema of `tapeline features`).
std::string ground_truth_json(const GeneratedPanel& panel, const GenerateOptions& options);
tl::expected<PanelDesign, std::string> design_from_json(const std::string& json_text);

// Writes DIR/panel.ply (binary) and DIR/ground_truth.json, atomically each.
tl::expected<void, std::string> write_generated_panel(const GeneratedPanel& panel, const GenerateOptions& options,
                                                      const std::string& dir);

}  // namespace tapeline::geometry
