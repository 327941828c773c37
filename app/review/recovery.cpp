// Crash recovery: the next start after an unclean exit offers the autosave.
//
// While the app runs with an autosave, a marker file "<autosave>.open" (the process id and start time) sits beside
// it; close() removes it after the last autosave. A start that finds the marker and the autosave (the previous run
// was killed or crashed) opens the panel as asked and *offers* the autosave: the ImGui dialog (and the replay's
// output) say when it was written and what it holds; "recover_autosave" takes it in as one undoable change,
// "discard_autosave" keeps it beside as "<autosave>.discarded.json" and goes on. Until one of the two is chosen
// nothing is autosaved (the offered file is never overwritten) and the pen does not draw. AppOptions::recover takes
// the autosave without asking (scripts).
// Does not support: an autosave made with other feature curves or another imaging plane than this start's (refused
// with the reason: start from it with --session), two app instances sharing one autosave.
#include "app.hpp"

#include "app_internal.hpp"

#include "tapeline/app/session_io.hpp"
#include "tapeline/geometry/core/atomic_file.hpp"

#include <imgui.h>
#include <sys/stat.h>
#include <unistd.h>

#include <ctime>
#include <filesystem>

namespace tapeline::app {

namespace fs = std::filesystem;

namespace {

// The file's last write, local time; "unknown" where it cannot be read.
std::string written_at(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "unknown";
  const std::time_t tt = st.st_mtime;
  std::tm tm{};
  localtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

bool same_plane(const geometry::ImagingPlane& a, const geometry::ImagingPlane& b) {
  return a.origin == b.origin && a.right == b.right && a.up == b.up && a.forward == b.forward;
}

}  // namespace

std::string App::marker_path() const {
  return m_options.autosave_path.empty() ? std::string() : m_options.autosave_path + ".open";
}

tl::expected<void, std::string> App::begin_autosaving() {
  if (m_options.autosave_path.empty()) return {};
  std::error_code ec;
  const bool unclean = fs::exists(marker_path(), ec) && fs::exists(m_options.autosave_path, ec);
  if (unclean && !m_recovered) {
    RecoveryOffer offer;
    offer.path = m_options.autosave_path;
    offer.written_at = written_at(offer.path);
    if (auto s = read_session(offer.path)) {
      offer.strokes = s->strokes.size();
      offer.cuts = s->cuts.size();
    } else {
      offer.problem = s.error();
    }
    m_offer = std::move(offer);
  }
  const std::string marker = "pid " + std::to_string(::getpid()) + "\n";
  if (auto ok = geometry::write_text_atomic(marker_path(), marker); !ok)
    return tl::unexpected("autosave: cannot mark the session open: " + ok.error());
  return {};
}

tl::expected<void, std::string> App::close() {
  finish_pending();
  if (m_options.autosave_path.empty() || m_offer) return {};  // an unanswered offer is offered again next time
  if (auto ok = flush_autosave(); !ok) return ok;
  std::error_code ec;
  fs::remove(marker_path(), ec);
  if (ec) return tl::unexpected(marker_path() + ": cannot remove: " + ec.message());
  return {};
}

tl::expected<void, std::string> App::answer_recovery(const std::string& answer) {
  if (!m_offer) return tl::unexpected(answer + ": there is no autosave on offer (the last run closed cleanly)");
  if (answer == "discard_autosave") {
    const std::string kept = m_offer->path + ".discarded.json";
    std::error_code ec;
    fs::rename(m_offer->path, kept, ec);
    if (ec)
      return tl::unexpected("discard_autosave: cannot keep " + m_offer->path + " as " + kept + ": " + ec.message());
    m_offer.reset();
    m_ui->message = "the autosave is kept as " + kept;
    return {};
  }
  auto doc = read_session(m_offer->path);
  if (!doc) return tl::unexpected("recover_autosave: " + doc.error());
  if (doc->mesh_sha256 != m_doc.mesh_sha256)
    return tl::unexpected("recover_autosave: " + m_offer->path + " is a session of another panel (" + doc->mesh_path +
                          ", SHA-256 " + doc->mesh_sha256.substr(0, 12) + "...); start with --session " +
                          m_offer->path);
  if (doc->curves_path != m_doc.curves_path || doc->mesh_units != m_doc.mesh_units ||
      doc->mesh_repair_weld_mm != m_doc.mesh_repair_weld_mm || !same_plane(doc->plane, m_doc.plane))
    return tl::unexpected("recover_autosave: " + m_offer->path +
                          " was made with other feature curves, unit, repair or view; start with --session " +
                          m_offer->path);
  doc->mesh_path = m_doc.mesh_path;  // the file as found at this start (same bytes)
  const std::string message = "recovered " + std::to_string(doc->strokes.size()) + " strokes and " +
                              std::to_string(doc->cuts.size()) + " cuts from " + m_offer->path;
  if (auto ok = change(std::move(*doc)); !ok) return tl::unexpected("recover_autosave: " + ok.error());
  // Sub-panels stand where they were (taken in at once; a recovery cut on the worker animates out instead).
  for (std::size_t k = 0; k < m_doc.cuts.size() && k < m_move_shown.size(); ++k)
    m_move_shown[k] = m_doc.cuts[k].move_out_mm;
  m_ui->message = message;
  m_offer.reset();
  m_recovered = true;
  return {};
}

// The offer, over everything, centred; the pen reaches only this until it is answered.
void App::build_recovery_offer() {
  if (!m_offer) return;
  const float s = m_options.ui_scale;
  auto run = [&](const char* name) { m_ui->deferred.push_back({name, {}}); };
  ImGui::SetNextWindowPos(ImVec2(0.5f * float(m_width), 0.5f * float(m_height)), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(kPanelWidthPx * 1.6f * s, 0.0f));
  ImGui::SetNextWindowFocus();
  ImGui::Begin("Recover unsaved work?", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoSavedSettings);
  ImGui::TextWrapped("Tapeline did not close cleanly last time.");
  if (m_offer->problem.empty())
    ImGui::TextWrapped("The autosave of %s holds %zu stroke%s and %zu cut%s.", m_offer->written_at.c_str(),
                       m_offer->strokes, m_offer->strokes == 1 ? "" : "s", m_offer->cuts,
                       m_offer->cuts == 1 ? "" : "s");
  else
    ImGui::TextWrapped("The autosave of %s cannot be read: %s", m_offer->written_at.c_str(), m_offer->problem.c_str());
  ImGui::TextDisabled("%s", fs::path(m_offer->path).filename().c_str());
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", m_offer->path.c_str());
  const float half = 0.5f * (ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x);
  ImGui::BeginDisabled(!m_offer->problem.empty());
  if (ImGui::Button("Recover", ImVec2(half, kTargetPx * s))) run("recover_autosave");
  keep_rect_of_last_item("recover");
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Start fresh", ImVec2(-FLT_MIN, kTargetPx * s))) run("discard_autosave");
  keep_rect_of_last_item("start_fresh");
  ImGui::TextDisabled("Start fresh keeps the autosave as %s.discarded.json",
                      fs::path(m_offer->path).filename().c_str());
  if (!m_last_error.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.75f, 0.05f, 0.05f, 1.0f));
    ImGui::TextWrapped("%s", m_last_error.c_str());
    ImGui::PopStyleColor();
  }
  ImGui::End();
}

void App::keep_rect_of_last_item(const char* name) {
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  m_ui->rects[name] = {{a.x, a.y}, {b.x, b.y}};
}

}  // namespace tapeline::app
