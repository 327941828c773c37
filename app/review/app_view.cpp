// The App's views (driver's view on the imaging plane, orbit) and the scene it hands the engine: the panel and its
// sub-panels (moved out by their animated offsets), the feature curves, the accepted curves, the shown reading,
// the ink, the loop and the seams.
#include "app.hpp"

#include "app_internal.hpp"

#include <imgui.h>

#include <algorithm>

namespace tapeline::app {

namespace g = geometry;

namespace {

// Colours (sRGB + alpha) and widths (px at 100 %) of what is drawn over the panel.
constexpr glm::vec4 kFeatureColor{0.25f, 0.45f, 0.75f, 0.8f};
constexpr glm::vec4 kAcceptedColor{0.05f, 0.15f, 0.55f, 1.0f};
constexpr glm::vec4 kShownColor{0.95f, 0.45f, 0.05f, 1.0f};
constexpr glm::vec4 kRawInkColor{0.35f, 0.35f, 0.38f, 0.45f};
constexpr glm::vec4 kInkColor{0.10f, 0.10f, 0.12f, 1.0f};
constexpr glm::vec4 kLoopColor{0.10f, 0.60f, 0.20f, 1.0f};
constexpr glm::vec4 kSeamColor{0.65f, 0.10f, 0.10f, 1.0f};
constexpr glm::vec4 kGapColor{0.85f, 0.10f, 0.10f, 1.0f};
// A free end of an open loop is marked by a ring of this radius on the plane, mm, drawn with this many sides.
constexpr double kGapMarkMm = 4.0;
constexpr int kGapMarkSides = 24;
constexpr glm::vec3 kSubpanelAlbedo{0.80f, 0.66f, 0.52f};
// Curves on the plane are drawn this far in front of the panel's nearest point, so the driver's view shows them
// over the surface, mm.
constexpr double kOverlayLeadMm = 5.0;
// Ink width: at pressure 0 and 1, px at 100 %; samples per drawn piece (each piece has one width).
constexpr float kInkMinPx = 1.5f, kInkMaxPx = 6.0f;
constexpr std::size_t kInkPieceSamples = 6;

std::vector<glm::vec3> lifted(const g::ImagingPlane& plane, double depth, const std::vector<glm::dvec2>& uv) {
  std::vector<glm::vec3> out;
  out.reserve(uv.size());
  for (const auto& p : uv) out.emplace_back(plane.from_plane(p) + depth * plane.forward);
  return out;
}

// The ends of the open loop's curves that no other curve comes within the gap tolerance of: where it does not close.
std::vector<glm::dvec2> free_ends(const std::vector<g::AcceptedCurve>& curves, double tolerance_mm) {
  std::vector<glm::dvec2> out;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const auto& c = curves[i].curve;
    if (c.closed || c.pieces.empty()) continue;
    for (const glm::dvec2 end : {c.pieces.front().a, c.pieces.back().b}) {
      bool near = false;
      for (std::size_t j = 0; j < curves.size() && !near; ++j)
        near = j != i && !curves[j].curve.pieces.empty() && curves[j].curve.closest(end).distance <= tolerance_mm;
      if (!near) out.push_back(end);
    }
  }
  return out;
}

std::vector<glm::dvec2> ring(glm::dvec2 c, double r) {
  std::vector<glm::dvec2> out;
  for (int k = 0; k < kGapMarkSides; ++k) {
    const double a = 2.0 * 3.14159265358979323846 * k / kGapMarkSides;
    out.push_back(c + r * glm::dvec2(std::cos(a), std::sin(a)));
  }
  return out;
}

}  // namespace

engine::Camera App::camera() const {
  const auto& plane = m_doc.plane;
  const engine::Bounds b{glm::vec3(m_box.min), glm::vec3(m_box.max)};
  const float aspect = float(m_width) / float(std::max(m_height, 1u));
  const glm::vec3 right(plane.right), up(plane.up), forward(plane.forward);
  glm::vec3 c = 0.5f * (b.min + b.max);
  glm::vec3 half = 0.5f * (b.max - b.min) / std::max(m_view.zoom, 1e-3f);
  if (m_view.mode == ViewMode::orbit)
    return engine::orbit_camera({c - half, c + half}, m_view.azimuth_deg, m_view.elevation_deg, up, forward, aspect);
  // The panel fills the part of the window left of the ImGui panel: the framed box is widened to the right by
  // the panel's share of the window (a copy of the box shifted along `right`).
  c += m_view.pan_mm.x * right + m_view.pan_mm.y * up;
  if (m_view.life_size && m_options.px_per_mm > 0.0) {
    // The window's pixels at the display's own density: the view is as many mm wide as the glass it covers.
    engine::Camera cam = engine::imaging_plane_camera({c - half, c + half}, right, up, forward, aspect);
    cam.proj[0][0] = float(2.0 * m_options.px_per_mm / double(m_width));
    cam.proj[1][1] = -float(2.0 * m_options.px_per_mm / double(m_height));  // Vulkan's y points down
    return cam;
  }
  engine::Bounds framed{c - half, c + half};
  const float panel_px = (kPanelWidthPx + 2.0f * kPanelMarginPx) * m_options.ui_scale;
  const float free_px = float(m_width) - panel_px;
  if (free_px > 0.25f * float(m_width)) {
    float extent = 0.0f;  // of the box along right
    for (int i = 0; i < 8; ++i) {
      const glm::vec3 corner(i & 1 ? framed.max.x : framed.min.x, i & 2 ? framed.max.y : framed.min.y,
                             i & 4 ? framed.max.z : framed.min.z);
      extent = std::max(extent, std::abs(glm::dot(corner - c, right)));
    }
    const glm::vec3 shift = right * (2.0f * extent * (float(m_width) / free_px - 1.0f));
    framed = {glm::min(framed.min, framed.min + shift), glm::max(framed.max, framed.max + shift)};
  }
  return engine::imaging_plane_camera(framed, right, up, forward, aspect);
}

glm::dvec2 App::plane_to_px(glm::dvec2 uv) const {
  const engine::Camera cam = camera();
  const glm::vec4 clip = cam.proj * cam.view * glm::vec4(glm::vec3(m_doc.plane.from_plane(uv)), 1.0f);
  const glm::dvec2 ndc(clip.x / clip.w, clip.y / clip.w);
  return {(ndc.x + 1.0) * 0.5 * m_width, (ndc.y + 1.0) * 0.5 * m_height};
}

std::optional<glm::dvec2> App::px_to_plane(glm::dvec2 px) const {
  if (m_view.mode != ViewMode::driver) return std::nullopt;
  const engine::Camera cam = camera();
  const glm::mat4 inv = glm::inverse(cam.proj * cam.view);
  const glm::vec4 ndc(float(2.0 * px.x / m_width - 1.0), float(2.0 * px.y / m_height - 1.0), 0.5f, 1.0f);
  const glm::vec4 w = inv * ndc;
  return m_doc.plane.to_plane(glm::dvec3(glm::vec3(w) / w.w));
}

void App::set_viewport(uint32_t width, uint32_t height) {
  m_width = std::max(width, 1u);
  m_height = std::max(height, 1u);
  m_mapping.target = {0.0, 0.0, double(m_width), double(m_height)};  // the tablet's area onto the window
}

tl::expected<engine::Frame, std::string> App::scene(engine::Renderer& renderer) {
  auto& gpu = *m_gpu;
  if (gpu.renderer != &renderer) {
    gpu = Gpu{};
    gpu.renderer = &renderer;
  }
  const g::PanelMesh& mesh = *m_derived.mesh;
  if (gpu.generation != m_generation) {
    // Re-upload the panel and every sub-panel (the derived mesh changes only with the document).
    if (gpu.panel) renderer.release_mesh(gpu.panel);
    for (auto id : gpu.subpanels) renderer.release_mesh(id);
    gpu.subpanels.clear();
    auto upload = [&](int region) -> tl::expected<engine::MeshId, std::string> {
      const auto buf = g::render_buffers(mesh, region);
      return renderer.upload_mesh(buf.positions, buf.normals, buf.indices);
    };
    auto panel = upload(m_derived.cuts.empty() ? -1 : 0);
    if (!panel) return tl::unexpected(panel.error());
    gpu.panel = *panel;
    for (const auto& c : m_derived.cuts) {
      auto id = upload(c.result.subpanel_region);
      if (!id) return tl::unexpected(id.error());
      gpu.subpanels.push_back(*id);
    }
    gpu.generation = m_generation;
  }
  engine::Frame f;
  f.camera = camera();
  f.meshes.push_back({.mesh = gpu.panel});
  for (std::size_t k = 0; k < m_derived.cuts.size(); ++k) {
    if (m_doc.cuts[k].hidden) continue;
    const glm::dvec3 off = m_derived.cuts[k].result.average_normal * shown_move_out_mm(k);
    f.meshes.push_back({.mesh = gpu.subpanels[k], .albedo = kSubpanelAlbedo, .offset = glm::vec3(off)});
  }
  const float s = m_options.ui_scale;
  for (const auto& c : m_inputs->features.curves)
    f.curves.push_back({std::vector<glm::vec3>(c.points.begin(), c.points.end()), kFeatureColor, 1.5f * s, c.closed});
  for (const auto& c : m_derived.cuts)
    f.curves.push_back({std::vector<glm::vec3>(c.seam.begin(), c.seam.end()), kSeamColor, 2.5f * s, true});
  // On the plane, in front of the panel.
  const auto& plane = m_doc.plane;
  const auto& box = m_box;
  double nearest = 1e300;
  for (int i = 0; i < 8; ++i)
    nearest = std::min(nearest, plane.depth({i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y,
                                             i & 4 ? box.max.z : box.min.z}));
  const double depth = nearest - kOverlayLeadMm;
  if (m_derived.open_loop) {
    f.curves.push_back(
        {lifted(plane, depth, m_derived.open_loop->curve.polygon(kLoopChordToleranceMm)), kLoopColor, 4.0f * s, true});
  } else {
    for (const auto& a : m_derived.open_curves)
      f.curves.push_back(
          {lifted(plane, depth, a.curve.polygon(kLoopChordToleranceMm)), kAcceptedColor, 3.0f * s, a.curve.closed});
    // Where the loop does not close yet (with two or more curves: one alone is still being drawn).
    if (m_derived.open_curves.size() >= 2)
      for (const auto& e : free_ends(m_derived.open_curves, m_inputs->options.loop.gap_tolerance_mm))
        f.curves.push_back({lifted(plane, depth, ring(e, kGapMarkMm)), kGapColor, 2.5f * s, true});
  }
  if (!m_doc.strokes.empty() && !m_doc.strokes.back().accepted) {
    std::vector<glm::dvec2> raw;
    for (const auto& q : m_doc.strokes.back().stroke.samples) raw.push_back(q.position);
    f.curves.push_back({lifted(plane, depth, raw), kRawInkColor, 2.0f * s, false});
    const auto& shown = m_derived.readings.back().shown;
    f.curves.push_back({lifted(plane, depth, shown.points), kShownColor, 4.0f * s, shown.closed});
  }
  // The ink under the pen, its width from the pressure.
  const auto& ink = m_ink->samples;
  for (std::size_t i = 0; i + 1 < ink.size(); i += kInkPieceSamples) {
    const std::size_t end = std::min(ink.size(), i + kInkPieceSamples + 1);
    std::vector<glm::dvec2> piece;
    double pressure = 0.0;
    for (std::size_t j = i; j < end; ++j) {
      piece.push_back(ink[j].position);
      pressure += ink[j].pressure;
    }
    pressure /= double(end - i);
    f.curves.push_back(
        {lifted(plane, depth, piece), kInkColor, s * (kInkMinPx + float(pressure) * (kInkMaxPx - kInkMinPx)), false});
  }
  ImGui::SetCurrentContext(m_ui->context);
  f.ui = ImGui::GetDrawData();
  return f;
}

}  // namespace tapeline::app
