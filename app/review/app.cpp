// The App in its steps: open (mesh, curves, session), the document changes with undo/redo, the named commands,
// and the pen (ink, barrel-button clicks and drags, taps on the panel).
#include "app.hpp"

#include "app_internal.hpp"
#include "export_document.hpp"
#include "feature_set.hpp"

#include "tapeline/app/session_io.hpp"
#include "tapeline/geometry/core/format.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"

#include <iostream>

#include <imgui.h>

#include <cmath>
#include <filesystem>

namespace tapeline::app {

namespace g = geometry;

namespace {

bool is_offset(const g::Candidate& c) {
  return c.kind == g::CandidateKind::offset || c.kind == g::CandidateKind::overlap;
}

}  // namespace

App::~App() {
  if (m_ui && m_ui->context) ImGui::DestroyContext(m_ui->context);
}

tl::expected<std::unique_ptr<App>, std::string> App::open(const AppOptions& options) {
  std::unique_ptr<App> app(new App());
  app->m_options = options;
  AppOptions& o = app->m_options;
  if (o.recover && o.session_path.empty() && !o.autosave_path.empty() && std::filesystem::exists(o.autosave_path)) {
    o.session_path = o.autosave_path;
    app->m_recovered = true;
  }
  auto step = [&o](const char* name, double done) { return !o.progress || o.progress(name, done); };
  const auto cancelled = [] { return tl::unexpected(std::string("cancelled")); };
  Document doc;
  if (!step("reading the session", 0.0)) return cancelled();
  if (!o.session_path.empty()) {
    auto s = read_session(o.session_path);
    if (!s) return tl::unexpected(s.error());
    doc = std::move(*s);
    if (!o.mesh_path.empty() && o.mesh_path != doc.mesh_path) doc.mesh_path = o.mesh_path;
    // A session opens its panel as it was saved (unit and repair are its own): say so where --repair asks otherwise.
    if (o.mesh_file.repair && !doc.mesh_repair_weld_mm)
      std::cerr << "tapeline: " << o.session_path
                << ": warning: the session's panel was opened without --repair; it opens so again (--repair is "
                   "ignored)\n";
    // Relative paths in a session are tried from the working folder, then from the session's own folder.
    for (std::string* p : {&doc.mesh_path, &doc.curves_path}) {
      if (p->empty() || std::filesystem::path(*p).is_absolute() || std::filesystem::exists(*p)) continue;
      const auto beside = std::filesystem::path(o.session_path).parent_path() / *p;
      if (std::filesystem::exists(beside)) *p = beside.lexically_normal().string();
    }
  } else {
    if (options.mesh_path.empty()) return tl::unexpected(std::string("no mesh given (--mesh or --session)"));
    doc.mesh_path = options.mesh_path;
    doc.mesh_units = options.mesh_file.units;
    if (options.mesh_file.repair) doc.mesh_repair_weld_mm = options.mesh_file.weld_mm;
    doc.curves_path = options.curves_path;
  }
  auto unit = g::parse_mesh_unit(doc.mesh_units);
  if (!unit) return tl::unexpected(unit.error());
  if (!step("hashing the panel", 0.02)) return cancelled();
  auto hash = sha256_file(doc.mesh_path);
  if (!hash) return tl::unexpected(hash.error());
  if (!o.session_path.empty() && *hash != doc.mesh_sha256)
    return tl::unexpected(o.session_path + ": the session's panel " + doc.mesh_path +
                          " has changed since it was saved (SHA-256 " + hash->substr(0, 12) + "..., the session has " +
                          doc.mesh_sha256.substr(0, 12) + "...)");
  doc.mesh_sha256 = *hash;
  if (!step("loading the panel", 0.1)) return cancelled();
  auto mesh = std::make_shared<g::PanelMesh>();
  auto loaded =
      g::load_mesh_into(doc.mesh_path, *mesh,
                        {.unit = *unit,
                         .repair = doc.mesh_repair_weld_mm.has_value(),
                         .weld_tolerance_mm = doc.mesh_repair_weld_mm.value_or(g::LoadOptions{}.weld_tolerance_mm)});
  if (!loaded) return tl::unexpected(loaded.error());
  // Every warning of the load, and what --repair changed.
  for (const auto& line : load_warning_lines(doc.mesh_path, *loaded, /*offer_repair=*/false)) std::cerr << line << "\n";
  if (!step(doc.curves_path.empty() ? "extracting feature curves" : "reading feature curves", 0.4)) return cancelled();
  auto inputs = std::make_unique<SketchInputs>();
  auto features = load_feature_set(doc.curves_path, doc.mesh_path, mesh.get());
  if (!features) return tl::unexpected(features.error());
  inputs->features = std::move(*features);
  if (!step("building the visibility index", 0.75)) return cancelled();
  {
    const g::VisibilityIndex index(*mesh, doc.plane);
    inputs->targets = g::visible_targets(inputs->features, doc.plane, mesh.get(), &index);
  }
  app->m_box = g::bounding_box(*mesh);
  inputs->mesh = std::move(mesh);
  app->m_inputs = std::move(inputs);
  if (!step("reading the strokes", 0.9)) return cancelled();
  auto derived = derive_state(*app->m_inputs, doc, nullptr, nullptr);
  if (!step("ready", 1.0)) return cancelled();
  if (!derived)
    return tl::unexpected((o.session_path.empty() ? doc.mesh_path : o.session_path) + ": " + derived.error());
  app->m_doc = std::move(doc);
  app->m_derived = std::move(*derived);
  app->m_history = {app->m_doc};
  app->m_move_shown.assign(app->m_doc.cuts.size(), 0.0);
  for (std::size_t k = 0; k < app->m_doc.cuts.size(); ++k) app->m_move_shown[k] = app->m_doc.cuts[k].move_out_mm;
  if (!o.mapping_path.empty() && std::filesystem::exists(o.mapping_path)) {
    auto mapping = input::read_mapping(o.mapping_path);
    if (!mapping) return tl::unexpected(mapping.error());
    app->m_mapping = *mapping;
  }
  app->m_ink = std::make_unique<Ink>();
  app->m_ui = std::make_unique<Ui>();
  app->m_gpu = std::make_unique<Gpu>();
  app->init_ui();
  if (auto ok = app->begin_autosaving(); !ok) return tl::unexpected(ok.error());
  return app;
}

tl::expected<void, std::string> App::change(Document next, bool replace_last) {
  return derive_then_adopt(std::move(next), replace_last ? ChangeKind::continue_last : ChangeKind::push, 0);
}

void App::fail(const std::string& message) { m_last_error = message; }

tl::expected<void, std::string> App::command(const CommandInput& c, double t_ms) {
  m_now_ms = std::max(m_now_ms, t_ms);
  if (auto ok = check_command(c); !ok) {
    fail(ok.error());
    return ok;
  }
  const bool view =
      c.name == "orbit" || c.name == "driver_view" || c.name == "life_size" || c.name == "select_subpanel";
  if (m_pending && !view) {
    const std::string busy = c.name + ": wait, the panel is being cut";
    fail(busy);
    return tl::unexpected(busy);
  }
  auto ok = run_command(c, t_ms);
  if (!ok) fail(ok.error());
  return ok;
}

tl::expected<void, std::string> App::play(const TimedEvent& e, double t_ms) {
  if (const auto* p = std::get_if<PenInput>(&e.event)) {
    PenInput q = *p;
    if (q.uv_mm) q.px = plane_to_px(*q.uv_mm);
    pen(q, t_ms);
  } else if (const auto* k = std::get_if<KeyInput>(&e.event)) {
    key(*k, t_ms);
  } else if (const auto* x = std::get_if<TextInput>(&e.event)) {
    text(*x, t_ms);
  } else if (const auto* c = std::get_if<CommandInput>(&e.event)) {
    return command(*c, t_ms);
  }
  return {};
}

tl::expected<void, std::string> App::run_command(const CommandInput& c, double /*t_ms*/) {
  const std::string& n = c.name;
  const double* number = std::get_if<double>(&c.value);
  const bool pending = !m_doc.strokes.empty() && !m_doc.strokes.back().accepted;
  auto needs_pending = [&]() -> tl::expected<void, std::string> {
    if (!pending) return tl::unexpected(n + ": no stroke is waiting for its reading (draw one first)");
    return {};
  };
  if (n == "next_candidate" || n == "previous_candidate" || n == "choose") {
    if (auto ok = needs_pending(); !ok) return ok;
    const std::size_t count = m_derived.readings.back().list.candidates.size();
    Document next = m_doc;
    auto& s = next.strokes.back();
    if (n == "choose") {
      const auto k = std::size_t(*number);
      if (k >= count)
        return tl::unexpected("choose " + std::to_string(k) + ": the stroke has " + std::to_string(count) +
                              " readings (0 to " + std::to_string(count - 1) + ")");
      s.choice = k;
    } else {
      s.choice = n == "next_candidate" ? (s.choice + 1) % count : (s.choice + count - 1) % count;
    }
    s.offset_mm.reset();  // a typed distance belongs to the reading it was typed for
    return change(std::move(next));
  }
  if (n == "set_offset") {
    if (auto ok = needs_pending(); !ok) return ok;
    if (!is_offset(m_derived.readings.back().shown))
      return tl::unexpected("set_offset: the shown reading (" + m_derived.readings.back().shown.label +
                            ") is not an offset or overlap");
    Document next = m_doc;
    next.strokes.back().offset_mm = *number;
    // A drag of the distance is one undo step: its first change makes it, the others replace it.
    const bool continues = m_ui->offset_drag == Ui::Drag::continuing;
    if (m_ui->offset_drag == Ui::Drag::started) m_ui->offset_drag = Ui::Drag::continuing;
    return change(std::move(next), continues);
  }
  if (n == "edit_offset") {
    if (auto ok = needs_pending(); !ok) return ok;
    if (!is_offset(m_derived.readings.back().shown))
      return tl::unexpected(std::string("edit_offset: the shown reading is not an offset or overlap"));
    m_ui->focus_offset = true;
    return {};
  }
  if (n == "accept") {
    if (auto ok = needs_pending(); !ok) return ok;
    Document next = m_doc;
    next.strokes.back().accepted = true;
    return change(std::move(next));
  }
  if (n == "discard") {
    if (auto ok = needs_pending(); !ok) return ok;
    Document next = m_doc;
    next.strokes.pop_back();
    return change(std::move(next));
  }
  if (n == "cut") {
    Document next = m_doc;
    if (pending) next.strokes.back().accepted = true;
    const std::size_t first = next.open_loop_start();
    if (next.strokes.size() == first)
      return tl::unexpected(std::string("cut: draw the loop first (no curve since the last cut)"));
    next.cuts.push_back({first, next.strokes.size(), 0.0, false});
    return change(std::move(next));  // (adopting it selects the new sub-panel)
  }
  if (n == "move_out" || n == "put_back" || n == "toggle_subpanel") {
    if (m_doc.cuts.empty()) return tl::unexpected(n + ": nothing is cut yet");
    Document next = m_doc;
    auto& cut = next.cuts[selected_cut()];
    if (n == "move_out") cut.move_out_mm += *number;
    if (n == "put_back") cut.move_out_mm = 0.0;
    if (n == "toggle_subpanel") cut.hidden = !cut.hidden;
    return change(std::move(next));
  }
  if (n == "select_subpanel") {
    const auto k = std::size_t(*number);
    if (k >= m_doc.cuts.size())
      return tl::unexpected("select_subpanel " + std::to_string(k) + ": there are " +
                            std::to_string(m_doc.cuts.size()) + " sub-panels (0 to " +
                            std::to_string(m_doc.cuts.size()) + " - 1)");
    m_selected_cut = k;
    return {};
  }
  if (n == "undo" || n == "redo") {
    if (n == "undo" ? m_history_pos == 0 : m_history_pos + 1 >= m_history.size())
      return tl::unexpected(n + ": nothing to " + n);
    const std::size_t to = n == "undo" ? m_history_pos - 1 : m_history_pos + 1;
    if (auto ok = derive_then_adopt(m_history[to], ChangeKind::history, to); !ok)
      return tl::unexpected(n + ": " + ok.error());
    return {};
  }
  if (n == "save") {
    const auto& path = std::get<std::string>(c.value);
    if (auto ok = write_session(m_doc, path); !ok) return ok;
    m_ui->message = "saved " + path;
    return {};
  }
  if (n == "export") {
    const auto& dir = std::get<std::string>(c.value);
    const uint32_t w = m_width, h = m_height;
    auto report = export_document(*this, dir, m_gpu->renderer);
    set_viewport(w, h);
    if (!report) return tl::unexpected(report.error());
    m_ui->message = "exported " + std::to_string(report->files.size()) + " files to " + dir;
    return {};
  }
  if (n == "recover_autosave" || n == "discard_autosave") return answer_recovery(n);
  if (n == "driver_view") {
    m_view = View{};
    return {};
  }
  if (n == "calibrate") {
    m_calibration_taps.emplace();  // the targets are shown; the next four taps measure them
    m_ink->drawing = false;
    m_ink->samples.clear();
    return {};
  }
  if (n == "life_size") {
    if (!(m_options.px_per_mm > 0.0))
      return tl::unexpected(std::string(
          "life_size: the display's physical size is unknown (the monitor reports none; give --px-per-mm)"));
    const bool on = !m_view.life_size;
    m_view = View{};
    m_view.life_size = on;
    return {};
  }
  if (n == "orbit") {
    m_view.mode = ViewMode::orbit;
    return {};
  }
  return tl::unexpected("unknown command \"" + n + "\"");
}

double App::shown_move_out_mm(std::size_t cut) const { return cut < m_move_shown.size() ? m_move_shown[cut] : 0.0; }

tl::expected<void, std::string> App::flush_autosave() {
  if (m_options.autosave_path.empty() || !m_autosave_dirty) return {};
  if (m_offer) return {};  // the offered autosave is not overwritten before it is answered
  if (auto ok = write_session(m_doc, m_options.autosave_path); !ok) return ok;
  m_autosave_dirty = false;
  m_last_autosave_ms = m_now_ms;
  return {};
}

// --- the pen

void App::pen(const PenInput& p, double t_ms) {
  ImGui::SetCurrentContext(m_ui->context);
  m_now_ms = std::max(m_now_ms, t_ms);
  // A tablet position goes through the display mapping and its calibration; the calibration itself measures where
  // the uncalibrated mapping puts the tip.
  glm::dvec2 measured = p.px.value_or(m_ink->pointer.px);
  glm::dvec2 px = measured;
  if (p.tablet) {
    input::DisplayMapping raw = m_mapping;
    raw.calibration = {1, 0, 0, 0, 1, 0};
    const auto m = raw.map({p.tablet->x, p.tablet->y});
    const auto c = m_mapping.map({p.tablet->x, p.tablet->y});
    measured = {m.x, m.y};
    px = {c.x, c.y};
  }
  Pointer& prev = m_ink->pointer;
  Pointer now{px, p.tip && p.in_range, p.barrel1 && p.in_range, p.barrel2 && p.in_range, p.in_range};
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = p.in_range ? ImVec2(float(px.x), float(px.y)) : ImVec2(-FLT_MAX, -FLT_MAX);

  // Barrel buttons: a click cycles the readings, a drag moves the view.
  for (int b = 0; b < 2; ++b) {
    const bool was = b == 0 ? prev.barrel1 : prev.barrel2, is = b == 0 ? now.barrel1 : now.barrel2;
    auto& press = m_ink->barrel_press[std::size_t(b)];
    if (is && !was) press = {px, t_ms, false};
    if (is && was) {
      if (glm::length(px - press.at) > kClickSlopPx) press.dragged = true;
      if (press.dragged) drag_view(b, px - prev.px);
    }
    if (!is && was && !press.dragged) {
      const bool previous = b == 1 || t_ms - press.t_ms >= kLongPressMs;
      (void)command({previous ? "previous_candidate" : "next_candidate", {}}, t_ms);
    }
  }

  // While calibrating, a tip-down is a tap on the target shown.
  if (m_calibration_taps) {
    if (now.tip && !prev.tip) calibration_tap(measured);
    prev = now;
    return;
  }
  // The tip: on the panel it draws (driver's view) or orbits; on the ImGui panel it is the ImGui mouse.
  if (now.tip && !prev.tip) {
    // An open recovery offer or a cut being made takes every tap (nothing is drawn meanwhile).
    m_ink->ui_captured = over_panel(px) || m_offer.has_value() || m_pending != nullptr;
    if (m_ink->ui_captured) {
      io.MouseDown[0] = true;
    } else if (m_view.mode == ViewMode::driver) {
      m_ink->drawing = true;
      m_ink->samples.clear();
    }
  }
  if (now.tip && m_ink->drawing) add_ink(px, p.pressure, t_ms);
  if (now.tip && prev.tip && !m_ink->ui_captured && !m_ink->drawing) drag_view(0, px - prev.px);
  if (!now.tip && prev.tip) {
    if (m_ink->ui_captured) io.MouseDown[0] = false;
    m_ink->ui_captured = false;
    if (m_ink->drawing) finish_stroke(t_ms);
  }
  prev = now;
}

std::array<glm::dvec2, 4> App::calibration_targets() const {
  const double w = double(m_width), h = double(m_height);
  return {glm::dvec2(0.1 * w, 0.1 * h), glm::dvec2(0.9 * w, 0.1 * h), glm::dvec2(0.9 * w, 0.9 * h),
          glm::dvec2(0.1 * w, 0.9 * h)};
}

void App::calibration_tap(glm::dvec2 measured) {
  auto& taps = *m_calibration_taps;
  const auto targets = calibration_targets();
  const glm::dvec2 expected = targets[taps.size()];
  taps.push_back({{expected.x, expected.y}, {measured.x, measured.y}});
  if (taps.size() < targets.size()) return;
  auto result = input::calibrate(taps);
  m_calibration_taps.reset();
  if (!result) return fail("calibration: " + result.error());
  m_mapping.calibration = result->affine;
  m_ui->message = geometry::detail::fmt("calibrated: %.2f px rms, %.2f px at most", result->rms_px, result->max_px);
  if (!m_options.mapping_path.empty())
    if (auto ok = input::write_mapping(m_mapping, m_options.mapping_path); !ok) fail("calibration: " + ok.error());
}

void App::add_ink(glm::dvec2 px, double pressure, double t_ms) {
  const auto uv = px_to_plane(px);
  if (!uv) return;
  auto& s = m_ink->samples;
  if (!s.empty() && s.back().position == *uv) return;
  g::StrokeSample q;
  q.t_ms = t_ms;
  q.position = *uv;
  q.pressure = std::clamp(pressure, 0.0, 1.0);
  s.push_back(q);
}

void App::finish_stroke(double /*t_ms*/) {
  m_ink->drawing = false;
  g::Stroke stroke{std::move(m_ink->samples)};
  m_ink->samples.clear();
  if (!g::check_stroke(stroke)) return;  // a tap on the panel draws nothing
  Document next = m_doc;
  if (!next.strokes.empty()) next.strokes.back().accepted = true;  // the next stroke accepts the shown reading
  next.strokes.push_back({std::move(stroke), 0, std::nullopt, false});
  (void)change(std::move(next));
}

void App::drag_view(int button, glm::dvec2 delta_px) {
  if (button == 1) {  // pan, in the plane's millimetres
    const auto a = px_to_plane(glm::dvec2(0.0)), b = px_to_plane(delta_px);
    if (a && b) m_view.pan_mm -= glm::vec2(*b - *a);
    return;
  }
  m_view.mode = ViewMode::orbit;
  m_view.azimuth_deg += float(delta_px.x) * kOrbitDegPerPx;
  m_view.elevation_deg = std::clamp(m_view.elevation_deg + float(delta_px.y) * kOrbitDegPerPx, -85.0f, 85.0f);
}

// --- keys and text

bool App::key(const KeyInput& k, double t_ms) {
  ImGui::SetCurrentContext(m_ui->context);
  m_now_ms = std::max(m_now_ms, t_ms);
  ImGuiIO& io = ImGui::GetIO();
  const int code = key_code(k.key);
  io.KeyCtrl = k.ctrl;
  io.KeyShift = k.shift;
  io.KeyAlt = k.alt;
  if (code >= 0) {
    io.KeysDown[code] = true;
    m_ui->keys_to_release.push_back(code);
  }
  if (io.WantTextInput || m_ui->editing_text) return false;  // typing into a field: no shortcuts
  auto run = [&](const char* name, CommandValue v = {}) {
    (void)command({name, std::move(v)}, t_ms);
    return true;
  };
  if (k.ctrl && k.key == "Z") return k.shift ? run("redo") : run("undo");
  if (k.ctrl && k.key == "Y") return run("redo");
  if (k.ctrl && k.key == "S" && !m_options.autosave_path.empty()) return run("save", m_options.autosave_path);
  if (k.ctrl || k.alt) return false;
  if (k.key == "N" || k.key == "Space") return run("next_candidate");
  if (k.key == "P") return run("previous_candidate");
  if (k.key == "Enter") return run("accept");
  if (k.key == "Delete" || k.key == "Backspace") return run("discard");
  if (k.key == "C") return run("cut");
  if (k.key == "D") return run("driver_view");
  if (k.key == "O") return run("orbit");
  if (k.key == "E") return run("edit_offset");
  if (k.key == "L") return run("life_size");
  return false;
}

void App::text(const TextInput& t, double t_ms) {
  ImGui::SetCurrentContext(m_ui->context);
  m_now_ms = std::max(m_now_ms, t_ms);
  ImGui::GetIO().AddInputCharactersUTF8(t.text.c_str());
}

}  // namespace tapeline::app
