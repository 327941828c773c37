// Document changes derived off the calling thread (AppOptions::background_cuts), and taking a derived change in.
//
// A change whose derivation cuts the panel (derivation_cuts: a copy of the mesh, its visibility index and the
// scissor — about 1 s at 1M faces and 3 s at 4M here) runs on a worker with copies of the document and derived
// state it starts from, so the window goes on drawing; the inputs it reads (the loaded panel, the targets) never
// change after open(). Until it is taken in, the pen does not draw and commands other than the views are refused
// (App::command); ui_frame takes it in once it is ready, finish_pending waits for it. A failed derivation leaves the
// document as it was and shows why. Every other change is derived at once, as before.
// Does not support: cancelling a cut under way (it finishes, then may be undone), more than one change in flight.
#include "app.hpp"

#include "app_internal.hpp"

#include "tapeline/geometry/core/format.hpp"

#include <chrono>

namespace tapeline::app {

tl::expected<void, std::string> App::derive_then_adopt(Document next, ChangeKind kind, std::size_t history_to) {
  if (m_pending) return tl::unexpected(std::string("wait, the panel is being cut"));
  if (m_options.background_cuts && derivation_cuts(next, &m_doc, &m_derived)) {
    auto p = std::make_unique<PendingChange>();
    p->next = next;
    p->kind = kind;
    p->history_to = history_to;
    p->started = std::chrono::steady_clock::now();
    p->result =
        std::async(std::launch::async, [inputs = m_inputs.get(), next = std::move(next), doc = m_doc,
                                        derived = m_derived] { return derive_state(*inputs, next, &doc, &derived); });
    m_pending = std::move(p);
    m_last_error.clear();
    return {};
  }
  auto derived = derive_state(*m_inputs, next, &m_doc, &m_derived);
  if (!derived) {
    fail(derived.error());
    return tl::unexpected(derived.error());
  }
  adopt(std::move(next), kind, history_to, std::move(*derived));
  return {};
}

void App::adopt(Document next, ChangeKind kind, std::size_t history_to, DerivedState derived) {
  const std::size_t cuts_before = m_doc.cuts.size();
  m_doc = std::move(next);
  m_derived = std::move(derived);
  if (kind == ChangeKind::history) {
    m_history_pos = history_to;
  } else {
    m_history.resize(m_history_pos + 1);
    if (kind == ChangeKind::continue_last && m_history_pos > 0) m_history.pop_back();
    m_history.push_back(m_doc);
    m_history_pos = m_history.size() - 1;
    if (m_doc.cuts.size() > cuts_before) m_selected_cut = m_doc.cuts.size() - 1;  // a new sub-panel is moved next
  }
  m_move_shown.resize(m_doc.cuts.size(), 0.0);
  m_autosave_dirty = true;
  m_last_error.clear();
  ++m_generation;
}

void App::poll_pending() {
  if (m_pending && m_pending->result.wait_for(std::chrono::seconds(0)) == std::future_status::ready) finish_pending();
}

void App::finish_pending() {
  if (!m_pending) return;
  auto derived = m_pending->result.get();
  const std::unique_ptr<PendingChange> p = std::move(m_pending);
  if (!derived) return fail(derived.error());
  adopt(std::move(p->next), p->kind, p->history_to, std::move(*derived));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - p->started).count();
  m_ui->message = geometry::detail::fmt("cut in %.2f s", s);
}

}  // namespace tapeline::app
