// The App's ImGui layer: the context (fonts, stylus-sized style, the key map), the per-frame step (animations,
// autosave, the panel) and the panel itself: the readings of the shown stroke (a tap picks one), the offset
// distance (typed, Enter applies; or stepped), the loop's state, cut / move out / put back / hide, undo / redo,
// the views, save.
#include "app.hpp"

#include "app_internal.hpp"

#include "tapeline/geometry/core/format.hpp"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <cmath>
#include <filesystem>

namespace tapeline::app {

namespace g = geometry;

namespace {

// Where Debian's fonts-dejavu-core puts its sans font; ImGui's built-in font is used where it is missing.
constexpr const char* kFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct KeyName {
  const char* name;
  int code;
};
constexpr KeyName kKeys[] = {
    {"Enter", GLFW_KEY_ENTER},   {"Escape", GLFW_KEY_ESCAPE}, {"Backspace", GLFW_KEY_BACKSPACE},
    {"Delete", GLFW_KEY_DELETE}, {"Tab", GLFW_KEY_TAB},       {"Left", GLFW_KEY_LEFT},
    {"Right", GLFW_KEY_RIGHT},   {"Up", GLFW_KEY_UP},         {"Down", GLFW_KEY_DOWN},
    {"Home", GLFW_KEY_HOME},     {"End", GLFW_KEY_END},       {"Space", GLFW_KEY_SPACE},
    {"Minus", GLFW_KEY_MINUS},   {"Period", GLFW_KEY_PERIOD}};

bool is_offset(const g::Candidate& c) {
  return c.kind == g::CandidateKind::offset || c.kind == g::CandidateKind::overlap;
}

}  // namespace

int key_code(const std::string& name) {
  if (name.size() == 1 && name[0] >= 'A' && name[0] <= 'Z') return GLFW_KEY_A + (name[0] - 'A');
  if (name.size() == 1 && name[0] >= '0' && name[0] <= '9') return GLFW_KEY_0 + (name[0] - '0');
  for (const auto& k : kKeys)
    if (name == k.name) return k.code;
  return -1;
}

void App::init_ui() {
  m_ui->context = ImGui::CreateContext();
  ImGui::SetCurrentContext(m_ui->context);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is fixed; nothing is written beside the session
  io.LogFilename = nullptr;
  const float s = m_options.ui_scale;
  if (std::filesystem::exists(kFontPath))
    m_ui->font_loaded = io.Fonts->AddFontFromFileTTF(kFontPath, kFontPx * s) != nullptr;
  if (!m_ui->font_loaded) {
    ImFontConfig config;
    config.SizePixels = kFontPx * s;
    io.Fonts->AddFontDefault(&config);
  }
  ImGui::StyleColorsLight();
  ImGuiStyle& style = ImGui::GetStyle();
  style.FramePadding = ImVec2(10.0f, (kTargetPx - kFontPx) * 0.5f);
  style.ItemSpacing = ImVec2(10.0f, 8.0f);
  style.WindowRounding = 6.0f;
  style.FrameRounding = 4.0f;
  style.ScaleAllSizes(s);
  io.KeyMap[ImGuiKey_Tab] = GLFW_KEY_TAB;
  io.KeyMap[ImGuiKey_LeftArrow] = GLFW_KEY_LEFT;
  io.KeyMap[ImGuiKey_RightArrow] = GLFW_KEY_RIGHT;
  io.KeyMap[ImGuiKey_UpArrow] = GLFW_KEY_UP;
  io.KeyMap[ImGuiKey_DownArrow] = GLFW_KEY_DOWN;
  io.KeyMap[ImGuiKey_Home] = GLFW_KEY_HOME;
  io.KeyMap[ImGuiKey_End] = GLFW_KEY_END;
  io.KeyMap[ImGuiKey_Delete] = GLFW_KEY_DELETE;
  io.KeyMap[ImGuiKey_Backspace] = GLFW_KEY_BACKSPACE;
  io.KeyMap[ImGuiKey_Space] = GLFW_KEY_SPACE;
  io.KeyMap[ImGuiKey_Enter] = GLFW_KEY_ENTER;
  io.KeyMap[ImGuiKey_Escape] = GLFW_KEY_ESCAPE;
  io.KeyMap[ImGuiKey_KeyPadEnter] = GLFW_KEY_KP_ENTER;
  io.KeyMap[ImGuiKey_A] = GLFW_KEY_A;
  io.KeyMap[ImGuiKey_C] = GLFW_KEY_C;
  io.KeyMap[ImGuiKey_V] = GLFW_KEY_V;
  io.KeyMap[ImGuiKey_X] = GLFW_KEY_X;
  io.KeyMap[ImGuiKey_Y] = GLFW_KEY_Y;
  io.KeyMap[ImGuiKey_Z] = GLFW_KEY_Z;
  io.Fonts->Build();
}

tl::expected<void, std::string> App::attach(engine::Renderer& renderer) {
  ImGui::SetCurrentContext(m_ui->context);
  return renderer.init_ui();
}

std::optional<std::pair<glm::dvec2, glm::dvec2>> App::widget_rect(const std::string& name) const {
  auto it = m_ui->rects.find(name);
  if (it == m_ui->rects.end()) return std::nullopt;
  return it->second;
}

bool App::over_panel(glm::dvec2 px) const {
  const double s = double(m_options.ui_scale), margin = double(kPanelMarginPx) * s;
  const double x0 = double(m_width) - double(kPanelWidthPx) * s - margin;
  return px.x >= x0 && px.x <= double(m_width) - margin && px.y >= margin && px.y <= double(m_height) - margin;
}

void App::ui_frame(double t_ms) {
  ImGui::SetCurrentContext(m_ui->context);
  m_now_ms = std::max(m_now_ms, t_ms);
  poll_pending();
  const double dt_ms = m_ui->last_frame_ms < 0.0 ? 16.0 : std::max(m_now_ms - m_ui->last_frame_ms, 0.0);
  m_ui->last_frame_ms = m_now_ms;
  // The sub-panels travel to their places.
  for (std::size_t k = 0; k < m_move_shown.size() && k < m_doc.cuts.size(); ++k) {
    const double target = m_doc.cuts[k].move_out_mm, step = kMoveOutSpeedMmPerS * dt_ms * 1e-3;
    double& shown = m_move_shown[k];
    shown = std::abs(target - shown) <= step ? target : shown + std::copysign(step, target - shown);
  }
  if (m_autosave_dirty && m_now_ms - m_last_autosave_ms >= m_options.autosave_interval_s * 1e3)
    if (auto ok = flush_autosave(); !ok) fail("autosave: " + ok.error());
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(float(m_width), float(m_height));
  io.DeltaTime = float(std::max(dt_ms, 1.0) * 1e-3);  // ImGui asserts a positive step
  // A focus request takes a frame to reach the field and one more for the field to take typed text: run both now,
  // so that text typed after a tap on the field (or edit_offset) goes in.
  const int passes = m_ui->focus_offset ? 3 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    ImGui::NewFrame();
    build_panel();
    build_recovery_offer();
    ImGui::Render();
  }
  for (int code : m_ui->keys_to_release) io.KeysDown[code] = false;
  m_ui->keys_to_release.clear();
  io.KeyCtrl = io.KeyShift = io.KeyAlt = false;  // a key event is a tap with its modifiers
  auto deferred = std::move(m_ui->deferred);
  m_ui->deferred.clear();
  for (const auto& c : deferred) (void)command(c, m_now_ms);
}

void App::build_panel() {
  const float s = m_options.ui_scale;
  const float w = kPanelWidthPx * s, margin = kPanelMarginPx * s;
  ImGui::SetNextWindowPos(ImVec2(float(m_width) - w - margin, margin));
  ImGui::SetNextWindowSize(ImVec2(w, float(m_height) - 2.0f * margin));
  ImGui::Begin("Tapeline", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoSavedSettings);
  const ImVec2 full(-FLT_MIN, 0.0f);
  m_ui->rects.clear();
  auto keep_rect = [&](const char* name) {
    const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    m_ui->rects[name] = {{a.x, a.y}, {b.x, b.y}};
  };
  // Commands run after the frame: they replace the state this frame is reading.
  auto run = [&](const char* name, CommandValue v = {}) { m_ui->deferred.push_back({name, std::move(v)}); };
  ImGui::TextWrapped("%s", std::filesystem::path(m_doc.mesh_path).filename().c_str());
  ImGui::TextDisabled("%zu faces, %zu feature curves", size_t(m_inputs->mesh->n_faces()),
                      m_inputs->features.curves.size());
  ImGui::Separator();
  if (busy()) ImGui::TextColored(ImVec4(0.1f, 0.3f, 0.8f, 1.0f), "Cutting the panel ...");

  const bool pending = !m_doc.strokes.empty() && !m_doc.strokes.back().accepted;
  m_ui->editing_text = false;
  if (pending) {
    const std::size_t si = m_doc.strokes.size() - 1;
    const auto& reading = m_derived.readings.back();
    ImGui::Text("Stroke %zu: reading %zu of %zu", si + 1, reading.list.current + 1, reading.list.candidates.size());
    ImGui::BeginChild("readings", ImVec2(0.0f, 6.5f * kTargetPx * s), true);
    for (std::size_t k = 0; k < reading.list.candidates.size(); ++k) {
      ImGui::PushID(int(k));
      const bool selected = k == reading.list.current;
      // The chosen reading as shown (at the typed distance when one was typed).
      const std::string label =
          std::to_string(k + 1) + ". " + (selected ? reading.shown.label : reading.list.candidates[k].label);
      if (ImGui::Selectable(label.c_str(), selected, 0, ImVec2(0.0f, kTargetPx * 0.8f * s)) && !selected)
        run("choose", double(k));
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", label.c_str());  // (long labels are cut at the edge)
      ImGui::PopID();
    }
    ImGui::EndChild();
    keep_rect("readings");
    if (is_offset(reading.shown)) {
      if (m_ui->offset_field_for != si || m_ui->offset_field_generation != m_generation) {
        m_ui->offset_field = m_doc.strokes.back().offset_mm.value_or(reading.shown.param("offset_mm"));
        if (!std::isfinite(m_ui->offset_field)) m_ui->offset_field = 0.0;
        m_ui->offset_field_for = si;
        m_ui->offset_field_generation = m_generation;
      }
      ImGui::Text("Offset distance (mm)");
      if (m_ui->focus_offset) {
        ImGui::SetKeyboardFocusHere();
        m_ui->focus_offset = false;
      }
      ImGui::SetNextItemWidth(-FLT_MIN);
      if (ImGui::InputDouble("##offset", &m_ui->offset_field, 0.5, 5.0, "%.2f",
                             ImGuiInputTextFlags_EnterReturnsTrue | ImGuiInputTextFlags_CharsScientific |
                                 ImGuiInputTextFlags_AutoSelectAll) ||
          ImGui::IsItemDeactivatedAfterEdit())
        run("set_offset", m_ui->offset_field);
      keep_rect("offset_field");
      m_ui->editing_text = ImGui::IsItemActive();
      // Or dragged with the stylus: the curve follows as the distance changes (one undo step per drag).
      if (m_ui->offset_drag == Ui::Drag::none) m_ui->offset_drag_value = m_ui->offset_field;
      ImGui::SetNextItemWidth(-FLT_MIN);
      if (ImGui::DragScalar("##offset_drag", ImGuiDataType_Double, &m_ui->offset_drag_value, 0.05f, nullptr, nullptr,
                            "drag: %.2f mm"))
        run("set_offset", m_ui->offset_drag_value);
      keep_rect("offset_drag");
      if (ImGui::IsItemActivated()) m_ui->offset_drag = Ui::Drag::started;
      if (ImGui::IsItemDeactivated()) m_ui->offset_drag = Ui::Drag::none;
    }
    if (ImGui::Button("Accept", ImVec2(0.48f * w, 0.0f))) run("accept");
    keep_rect("accept");
    ImGui::SameLine();
    if (ImGui::Button("Discard", ImVec2(-FLT_MIN, 0.0f))) run("discard");
  } else {
    ImGui::TextWrapped("Draw a stroke on the panel.");
  }
  ImGui::Separator();

  const std::size_t curves = m_derived.open_curves.size() + (pending ? 1 : 0);
  if (m_derived.open_loop)
    ImGui::TextWrapped("Loop closed: %zu curves, %.0f mm\u00b2", m_derived.open_loop->order.size(),
                       m_derived.open_loop->area_mm2);
  else if (!m_derived.open_loop_problem.empty())
    ImGui::TextWrapped("Open: %s", m_derived.open_loop_problem.c_str());
  else
    ImGui::TextWrapped("%zu curve(s) accepted in this loop", m_derived.open_curves.size());
  ImGui::BeginDisabled(curves < 1);
  if (ImGui::Button("Cut", full)) run("cut");
  keep_rect("cut");
  ImGui::EndDisabled();
  // Every sub-panel: a tap selects it; the buttons act on the selected one.
  for (std::size_t k = 0; k < m_doc.cuts.size(); ++k) {
    const auto& c = m_doc.cuts[k];
    ImGui::PushID(int(k) + 1000);
    const std::string row = "Sub-panel " + std::to_string(k + 1) + ": out " +
                            geometry::detail::fmt("%.1f", c.move_out_mm) + " mm" + (c.hidden ? " (hidden)" : "");
    if (ImGui::Selectable(row.c_str(), k == selected_cut(), 0, ImVec2(0.0f, kTargetPx * 0.8f * s)) &&
        k != selected_cut())
      run("select_subpanel", double(k));
    ImGui::PopID();
  }
  if (!m_doc.cuts.empty()) {
    const auto& c = m_doc.cuts[selected_cut()];
    if (ImGui::Button("Move out 20 mm", ImVec2(0.48f * w, 0.0f))) run("move_out", 20.0);
    ImGui::SameLine();
    if (ImGui::Button("Put back", ImVec2(-FLT_MIN, 0.0f))) run("put_back");
    if (ImGui::Button(c.hidden ? "Show sub-panel" : "Hide sub-panel", full)) run("toggle_subpanel");
  }
  ImGui::Separator();
  ImGui::BeginDisabled(undo_depth() == 0);
  if (ImGui::Button("Undo", ImVec2(0.48f * w, 0.0f))) run("undo");
  keep_rect("undo");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(redo_depth() == 0);
  if (ImGui::Button("Redo", ImVec2(-FLT_MIN, 0.0f))) run("redo");
  keep_rect("redo");
  ImGui::EndDisabled();
  if (ImGui::Button(m_view.mode == ViewMode::driver ? "Orbit view" : "Driver's view", ImVec2(0.48f * w, 0.0f)))
    run(m_view.mode == ViewMode::driver ? "orbit" : "driver_view");
  ImGui::SameLine();
  ImGui::BeginDisabled(!(m_options.px_per_mm > 0.0));
  if (ImGui::Button(m_view.life_size ? "Fit panel" : "Life size", ImVec2(-FLT_MIN, 0.0f))) run("life_size");
  ImGui::EndDisabled();
  if (!m_options.autosave_path.empty() && ImGui::Button("Save", full)) run("save", m_options.autosave_path);
  if (m_calibration_taps) {
    // The target to tap, over everything.
    const auto target = calibration_targets()[m_calibration_taps->size()];
    ImDrawList* d = ImGui::GetForegroundDrawList();
    const ImVec2 c(float(target.x), float(target.y));
    const float r = 18.0f * s;
    const ImU32 red = IM_COL32(200, 30, 30, 255);
    d->AddCircle(c, r, red, 32, 3.0f * s);
    d->AddLine(ImVec2(c.x - 1.6f * r, c.y), ImVec2(c.x + 1.6f * r, c.y), red, 2.0f * s);
    d->AddLine(ImVec2(c.x, c.y - 1.6f * r), ImVec2(c.x, c.y + 1.6f * r), red, 2.0f * s);
    ImGui::TextWrapped("Calibration: tap the centre of target %zu of 4 with the pen.", m_calibration_taps->size() + 1);
  }
  if (ImGui::Button("Calibrate pen", full)) run("calibrate");
  if (!m_last_error.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.75f, 0.05f, 0.05f, 1.0f));
    ImGui::TextWrapped("%s", m_last_error.c_str());
    ImGui::PopStyleColor();
  } else if (!m_ui->message.empty()) {
    ImGui::TextWrapped("%s", m_ui->message.c_str());
  }
  ImGui::End();
}

}  // namespace tapeline::app
