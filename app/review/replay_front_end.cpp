// The headless front-end: events from a file into the App, in their order and at their times; an ImGui frame after
// every event (so a tap's press and release are two frames, as on screen); shots rendered offscreen.
#include "front_ends.hpp"

#include "tapeline/app/session_io.hpp"

#include "tapeline/input/replay.hpp"
#include "tapeline/input/wacom_hid.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>

namespace tapeline::app {

namespace {
int fail(const std::string& m) {
  std::cerr << "tapeline: " << m << "\n";
  return 1;
}
}  // namespace

Replay::~Replay() { m_renderer.reset(); }  // the renderer's ImGui backend goes before the App's ImGui context

namespace {

// The pen reports of a hid-recorder file through the live decoding path, as tablet positions (the app maps them
// onto the window through its display mapping), time from 0.
tl::expected<std::vector<TimedEvent>, std::string> pen_recording_events(const std::string& path) {
  auto source = input::ReplaySource::open(path, {.real_time = false});
  if (!source) return tl::unexpected(source.error());
  std::vector<input::PenEvent> raw;
  while (!(*source)->finished()) {
    (*source)->poll(raw);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  (*source)->poll(raw);
  std::vector<TimedEvent> out;
  uint64_t first_us = 0;
  bool started = false;
  for (const auto& e : raw) {
    if (e.kind != input::PenEventKind::sample && e.kind != input::PenEventKind::proximity_in &&
        e.kind != input::PenEventKind::proximity_out)
      continue;
    const auto& s = e.sample;
    if (!started) first_us = s.timestamp_us;
    started = true;
    PenInput p;
    p.tablet = glm::dvec2(s.x, s.y);
    p.pressure = std::clamp(s.pressure, 0.0, 1.0);
    p.tip = s.tip;
    p.barrel1 = s.barrel1;
    p.barrel2 = s.barrel2;
    p.in_range = e.kind != input::PenEventKind::proximity_out && s.in_range;
    out.push_back({double(s.timestamp_us - std::min(first_us, s.timestamp_us)) * 1e-3, p, 0});
  }
  return out;
}

}  // namespace

tl::expected<std::unique_ptr<Replay>, std::string> Replay::open(const ReplayArgs& args) {
  std::unique_ptr<Replay> r(new Replay());
  r->m_args = args;
  if (!args.events.empty()) {
    auto events = read_events(args.events);
    if (!events) return tl::unexpected(events.error());
    r->m_events = std::move(*events);
  }
  if (!args.pen_recording.empty()) {
    auto pen = pen_recording_events(args.pen_recording);
    if (!pen) return tl::unexpected(pen.error());
    r->m_events.insert(r->m_events.end(), pen->begin(), pen->end());
    std::stable_sort(r->m_events.begin(), r->m_events.end(),
                     [](const TimedEvent& a, const TimedEvent& b) { return a.t_ms < b.t_ms; });
  }
  if (!args.shots.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(args.shots, ec);
    if (ec) return tl::unexpected(args.shots + ": cannot create folder (" + ec.message() + ")");
  } else {
    for (const auto& e : r->m_events)
      if (std::holds_alternative<ShotInput>(e.event))
        return tl::unexpected(args.events + ":" + std::to_string(e.line) + ": a shot event needs --shots DIR");
  }
  auto app = App::open(args.app);
  if (!app) return tl::unexpected(app.error());
  r->m_app = std::move(*app);
  r->m_app->set_viewport(args.width, args.height);
  auto renderer = engine::Renderer::create(
      {.validation = args.validation, .device_filter = args.device_filter, .msaa_samples_on_cpu = kAppMsaaOnCpu});
  if (!renderer) return tl::unexpected(renderer.error());
  r->m_renderer = std::move(*renderer);
  if (auto ok = r->m_app->attach(*r->m_renderer); !ok) return tl::unexpected(ok.error());
  r->m_t = r->m_events.empty() ? 0.0 : r->m_events.front().t_ms;
  r->m_app->ui_frame(r->m_t);
  return r;
}

tl::expected<engine::Image, std::string> Replay::render() {
  m_app->ui_frame(m_t);
  auto frame = m_app->scene(*m_renderer);
  if (!frame) return tl::unexpected(frame.error());
  return m_renderer->render(*frame, m_args.width, m_args.height);
}

tl::expected<bool, std::string> Replay::step() {
  if (m_next >= m_events.size()) return false;
  const TimedEvent& e = m_events[m_next++];
  m_t = e.t_ms;
  if (m_args.realtime) {
    const double wall = double(input::monotonic_us()) * 1e-3, since = m_t - m_events.front().t_ms;
    if (m_wall_start_ms < 0.0) m_wall_start_ms = wall - since;
    const double due = m_wall_start_ms + since;
    if (due > wall) std::this_thread::sleep_for(std::chrono::microseconds(int64_t((due - wall) * 1e3)));
  }
  App& app = *m_app;
  app.finish_pending();  // a replay plays its events in order: a cut on the worker is taken in first
  if (const auto* s = std::get_if<ShotInput>(&e.event)) {
    auto image = render();
    if (!image) return tl::unexpected(image.error());
    const auto path = (std::filesystem::path(m_args.shots) / (s->name + ".png")).string();
    if (auto ok = engine::write_png(*image, path); !ok) return tl::unexpected(ok.error());
    ++m_shots;
  } else if (auto ok = app.play(e, m_t); !ok) {
    ++m_refused;
    std::cout << m_args.events << ":" << e.line << ": " << std::get<CommandInput>(e.event).name << ": " << ok.error()
              << "\n";
  }
  app.ui_frame(m_t);
  return true;
}

tl::expected<void, std::string> Replay::play_until_shot(const std::string& name) {
  while (m_next < m_events.size()) {
    const auto* s = std::get_if<ShotInput>(&m_events[m_next].event);
    const bool last = s && s->name == name;
    if (auto ok = step(); !ok) return tl::unexpected(ok.error());
    if (last) return {};
  }
  return tl::unexpected(m_args.events + ": no shot \"" + name + "\" left to play");
}

tl::expected<void, std::string> Replay::play_all() {
  for (;;) {
    auto more = step();
    if (!more) return tl::unexpected(more.error());
    if (!*more) return {};
  }
}

int run_replay(const ReplayArgs& args) {
  auto replay = Replay::open(args);
  if (!replay) return fail(replay.error());
  Replay& r = **replay;
  if (const auto& offer = r.app().recovery_offer())
    std::cout << "the last run did not close cleanly: its autosave " << offer->path << " (" << offer->written_at << ", "
              << offer->strokes << " strokes, " << offer->cuts << " cuts"
              << (offer->problem.empty() ? "" : ", unreadable")
              << ") is on offer and is not overwritten until answered (commands recover_autosave, "
                 "discard_autosave; --recover takes it without asking)\n";
  if (auto ok = r.play_all(); !ok) return fail(ok.error());
  App& app = r.app();
  if (app.recovered()) std::cout << "recovered the autosave " << args.app.autosave_path << "\n";
  if (!args.session_out.empty())
    if (auto ok = write_session(app.document(), args.session_out); !ok) return fail(ok.error());
  if (auto ok = app.close(); !ok) return fail(ok.error());
  const auto& doc = app.document();
  std::cout << "replayed " << r.events_played() << " events: " << doc.strokes.size() << " strokes, " << doc.cuts.size()
            << " cuts, " << r.shots() << " shots, " << r.refused() << " commands refused";
  for (std::size_t k = 0; k < app.derived().cuts.size(); ++k) {
    const auto& c = app.derived().cuts[k];
    std::cout << "; cut " << k << ": " << c.result.subpanel_faces << " faces, loop " << c.loop.area_mm2
              << " mm^2, sub-panel " << c.projected_area_mm2 << " mm^2";
  }
  if (!args.session_out.empty()) std::cout << "; wrote " << args.session_out;
  std::cout << "\n";
  const auto messages = r.renderer().validation_messages();
  if (args.validation && !messages.empty())
    return fail("validation: " + std::to_string(messages.size()) + " messages, first: " + messages.front());
  return 0;
}

}  // namespace tapeline::app
