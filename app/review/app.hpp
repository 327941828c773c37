// The review app (paper §3-5, Fig. 9-11): one object that owns the document and everything derived from it, takes
// the pen, keys, text and the named commands, and produces the frame the engine draws plus the ImGui frame. Two
// front-ends drive it — the window (window_front_end.cpp: GLFW, swapchain, tablets and mouse) and the headless
// replay (replay_front_end.cpp: events from a file, offscreen through lavapipe) — with the same calls.
//
// Supports: drawing in the driver's view (ink under the pen, every sample, width from pressure); on pen-up the
// stroke's ranked readings (templates, offsets, overlaps, connections) with the best shown; barrel button 1 click:
// next reading, barrel 2 click: previous; barrel 1 drag: orbit, barrel 2 drag: pan; the ImGui panel lists the
// readings (a tap picks), takes the offset distance (typed or stepped), closes and cuts; the next stroke accepts
// the shown reading; cuts, move-out (animated), put back, hide; undo/redo of every document change; sessions;
// autosave on change; after an unclean exit the next start offers the autosave (recovery.cpp).
// Does not support (yet): life-size mode, tablet calibration on screen, long work off the render thread.
#pragma once

#include "tapeline/app/document.hpp"
#include "tapeline/app/events.hpp"
#include "tapeline/engine/renderer.hpp"
#include "tapeline/input/display_mapping.hpp"

#include "derived_state.hpp"
#include "mesh_file.hpp"

#include <tl/expected.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace tapeline::app {

struct AppOptions {
  std::string mesh_path;             // the panel (PLY, OBJ, STL, OFF)
  MeshFileArgs mesh_file;            // its unit and repairs (a session keeps its own)
  std::string curves_path;           // feature curves JSON; empty: extracted from the mesh
  std::string session_path;          // start from this saved session instead (its mesh must match by SHA-256)
  std::string autosave_path;         // written (atomically) after every change; empty: no autosave
  double autosave_interval_s = 2.0;  // at most this often while changes keep coming, seconds
  bool recover = false;              // start from the autosave when one exists (after a crash)
  bool background_cuts = false;      // derive a change that cuts the panel on a worker thread (the window: it keeps
                                     //   drawing while a 4M-face scan is cut, ~3 s); false: at once (replay, tests)
  float ui_scale = 1.0f;             // ImGui scale (HiDPI / pen display), 1 = 100 %
  std::string mapping_path;  // the tablet-to-screen mapping and calibration (input/display_mapping.hpp); read when it
                             //   exists, written by the calibration; empty: the tablet's area onto the window
  double px_per_mm = 0.0;    // the display's pixels per millimetre of glass (life-size mode); 0: unknown
  // Called between the steps of open() (loading the panel, feature curves, visibility, the strokes) with the
  // step's name and the share done (0..1), from the thread open() runs on; returning false cancels open().
  std::function<bool(const char* step, double done)> progress;
};

enum class ViewMode { driver, orbit };

class App {
 public:
  static tl::expected<std::unique_ptr<App>, std::string> open(const AppOptions& options);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  // --- input (front-ends translate theirs into these); t_ms: the event's time, ms, non-decreasing
  void set_viewport(uint32_t width_px, uint32_t height_px);
  void pen(const PenInput& p, double t_ms);  // p.px must be set (pen_px() maps u_mm, v_mm)
  // Returns true when the key ran a shortcut (the window then drops the character the same key press typed).
  bool key(const KeyInput& k, double t_ms);
  void text(const TextInput& t, double t_ms);
  // Runs a named command (events.hpp lists them). On error the document is unchanged and the message is also
  // shown in the panel.
  tl::expected<void, std::string> command(const CommandInput& c, double t_ms);
  // One line of an events file: a pen (u_mm/v_mm mapped to pixels), key, text or command input, as the matching
  // call above; returns a refused command's reason. Shots are the front-end's (ignored here). Both front-ends play
  // events files through this.
  tl::expected<void, std::string> play(const TimedEvent& e, double t_ms);

  // --- frames
  // Advances animations to t_ms and builds the ImGui frame (NewFrame .. Render) for the current input.
  void ui_frame(double t_ms);
  // The scene for the engine (uploads changed meshes to `renderer` first); frame.ui is this frame's ImGui data.
  tl::expected<engine::Frame, std::string> scene(engine::Renderer& renderer);
  // Font atlas for the renderer's ImGui backend (call once a renderer exists).
  tl::expected<void, std::string> attach(engine::Renderer& renderer);

  // --- state, for front-ends and tests
  [[nodiscard]] const Document& document() const { return m_doc; }
  [[nodiscard]] const DerivedState& derived() const { return m_derived; }
  [[nodiscard]] const SketchInputs& inputs() const { return *m_inputs; }
  [[nodiscard]] glm::dvec2 plane_to_px(glm::dvec2 uv_mm) const;
  [[nodiscard]] std::optional<glm::dvec2> px_to_plane(glm::dvec2 px) const;  // driver's view only
  [[nodiscard]] ViewMode view_mode() const { return m_view.mode; }
  [[nodiscard]] const std::string& last_error() const { return m_last_error; }
  [[nodiscard]] bool recovered() const { return m_recovered; }  // started from the autosave
  [[nodiscard]] const input::DisplayMapping& display_mapping() const { return m_mapping; }
  [[nodiscard]] bool calibrating() const { return m_calibration_taps.has_value(); }
  // The calibration's targets (px), in the order they are shown: 10 % in from each corner of the window.
  [[nodiscard]] std::array<glm::dvec2, 4> calibration_targets() const;
  [[nodiscard]] std::size_t undo_depth() const { return m_history_pos; }
  [[nodiscard]] std::size_t redo_depth() const { return m_history.size() - 1 - m_history_pos; }
  [[nodiscard]] double shown_move_out_mm(std::size_t cut) const;  // the animated offset now, mm
  // The sub-panel that move_out, put_back and toggle_subpanel act on (select_subpanel; a new cut selects itself).
  [[nodiscard]] std::size_t selected_cut() const {
    return m_doc.cuts.empty() ? 0 : std::min(m_selected_cut, m_doc.cuts.size() - 1);
  }
  // Where a widget of the panel was in the last frame (px, top left and bottom right), for tests that tap it:
  // "readings", "offset_field", "offset_drag", "accept", "cut", "undo", "redo"; "recover", "start_fresh" (the
  // recovery offer).
  [[nodiscard]] std::optional<std::pair<glm::dvec2, glm::dvec2>> widget_rect(const std::string& name) const;
  // A change being derived on the worker (AppOptions::background_cuts): the pen does not draw and commands other than
  // the views are refused until it is taken in (by ui_frame, once it is ready, or finish_pending).
  [[nodiscard]] bool busy() const { return m_pending != nullptr; }
  void finish_pending();  // waits for the worker's change, then takes it in (or shows why it failed)
  // Writes the autosave now if the document changed since the last one (not while a recovery offer is open).
  tl::expected<void, std::string> flush_autosave();
  // A clean exit: the last autosave, then the autosave's "open" marker goes (recovery.cpp). Front-ends call it last.
  tl::expected<void, std::string> close();

  // The autosave a start after an unclean exit offers (recover_autosave / discard_autosave answer it).
  struct RecoveryOffer {
    std::string path;        // the autosave
    std::string written_at;  // local time of its last write, "YYYY-MM-DD HH:MM:SS"
    std::size_t strokes = 0, cuts = 0;
    std::string problem;  // why it cannot be read; empty: it can
  };
  [[nodiscard]] const std::optional<RecoveryOffer>& recovery_offer() const { return m_offer; }

  struct View {
    ViewMode mode = ViewMode::driver;
    float azimuth_deg = -30.0f, elevation_deg = 20.0f;
    float zoom = 1.0f;       // 1 frames the panel
    glm::vec2 pan_mm{0.0f};  // of the view centre on the plane
    bool life_size = false;  // driver's view at AppOptions::px_per_mm: a millimetre on the panel is one on the glass
  };

 private:
  App() = default;
  struct Ink;
  struct Ui;
  struct Gpu;

  // One document change: derive, then (only if that worked) keep it as a new undo step.
  // `replace_last`: the change continues the previous one (a drag of the offset) and takes its undo step.
  tl::expected<void, std::string> change(Document next, bool replace_last = false);
  enum class ChangeKind { push, continue_last, history };  // history: undo/redo to m_history[history_to]
  // background_change.cpp: derives `next` (on the worker where it cuts and background_cuts is on), then adopts it.
  tl::expected<void, std::string> derive_then_adopt(Document next, ChangeKind kind, std::size_t history_to);
  void adopt(Document next, ChangeKind kind, std::size_t history_to, DerivedState derived);
  void poll_pending();
  struct PendingChange;
  tl::expected<void, std::string> run_command(const CommandInput& c, double t_ms);
  void finish_stroke(double t_ms);
  void calibration_tap(glm::dvec2 measured_px);
  void add_ink(glm::dvec2 px, double pressure, double t_ms);
  void drag_view(int button, glm::dvec2 delta_px);  // 0: orbit, 1: pan
  void init_ui();
  void build_panel();
  void build_recovery_offer();
  void keep_rect_of_last_item(const char* name);
  [[nodiscard]] std::string marker_path() const;
  tl::expected<void, std::string> begin_autosaving();
  tl::expected<void, std::string> answer_recovery(const std::string& answer);
  [[nodiscard]] bool over_panel(glm::dvec2 px) const;
  [[nodiscard]] engine::Camera camera() const;
  void fail(const std::string& message);

  AppOptions m_options;
  std::unique_ptr<SketchInputs> m_inputs;
  Document m_doc;
  DerivedState m_derived;
  std::vector<Document> m_history;  // m_history[m_history_pos] == m_doc
  std::size_t m_history_pos = 0;
  View m_view;
  uint32_t m_width = 1280, m_height = 800;
  geometry::BoundingBox m_box;  // of the panel as loaded, mm (the views frame it)
  std::unique_ptr<Ink> m_ink;
  std::unique_ptr<Ui> m_ui;
  std::unique_ptr<Gpu> m_gpu;
  std::string m_last_error;
  double m_now_ms = 0.0;
  std::vector<double> m_move_shown;  // per cut, animated towards the document's move_out_mm
  bool m_autosave_dirty = false;
  bool m_recovered = false;
  std::optional<RecoveryOffer> m_offer;
  std::size_t m_selected_cut = SIZE_MAX;                                 // view state, not in the document
  input::DisplayMapping m_mapping;                                       // tablet -> window pixels
  std::optional<std::vector<input::CalibrationTap>> m_calibration_taps;  // while calibrating
  double m_last_autosave_ms = -1e300;
  uint64_t m_generation = 0;                 // bumps when the derived mesh changes
  std::unique_ptr<PendingChange> m_pending;  // last: destroyed first, waiting for its worker, which reads m_inputs
};

}  // namespace tapeline::app
