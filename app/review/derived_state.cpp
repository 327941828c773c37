// derive_state in its steps: read the strokes of each loop against a fresh sketch (the feature targets and the
// loop's own accepted curves), cut each closed loop out of the panel the earlier cuts left, and keep the loop
// being drawn open with its closing state.
#include "derived_state.hpp"

#include "tapeline/geometry/core/format.hpp"

namespace tapeline::app {

namespace g = geometry;

namespace {

// Reads strokes [first, end) into `readings`; accepted ones join `state`.
tl::expected<void, std::string> read_strokes(const SketchInputs& in, const Document& doc, std::size_t first,
                                             std::size_t end, g::SketchState& state,
                                             std::vector<StrokeReading>& readings) {
  for (std::size_t i = first; i < end; ++i) {
    const DocStroke& s = doc.strokes[i];
    const std::string who = "stroke " + std::to_string(i);
    auto list = state.beautify(s.stroke, in.options);
    if (!list) return tl::unexpected(who + ": " + list.error());
    if (s.choice >= list->candidates.size())
      return tl::unexpected(who + ": reading " + std::to_string(s.choice) + " chosen, but the stroke has " +
                            std::to_string(list->candidates.size()) + " readings");
    list->current = s.choice;
    g::Candidate shown = list->candidates[s.choice];
    if (s.offset_mm) {
      auto typed = state.set_offset(s.stroke, shown, *s.offset_mm, in.options);
      if (!typed)
        return tl::unexpected(who + ": offset " + g::detail::fmt("%.3f", *s.offset_mm) + " mm: " + typed.error());
      shown = std::move(*typed);
    }
    if (s.accepted)
      if (auto ok = state.accept(i, shown); !ok) return tl::unexpected(who + ": " + ok.error());
    readings.push_back({std::move(*list), std::move(shown)});
  }
  return {};
}

// Cuts the closed loop of `state` out of `mesh`.
tl::expected<CutState, std::string> make_cut(const SketchInputs& in, const Document& doc, const DocCut& c,
                                             const g::SketchState& state, g::PanelMesh& mesh,
                                             g::VisibilityIndex& index) {
  const std::string who = "cut of strokes " + std::to_string(c.first_stroke) + "-" + std::to_string(c.end_stroke - 1);
  auto loop = state.close(in.options.loop);
  if (!loop) return tl::unexpected(who + ": " + loop.error());
  const g::Loop polygon{doc.plane, loop->curve.polygon(kLoopChordToleranceMm)};
  auto cut = g::scissor(mesh, index, polygon);
  if (!cut) return tl::unexpected(who + ": " + cut.error().message);
  CutState out;
  out.first_stroke = c.first_stroke;
  out.end_stroke = c.end_stroke;
  out.loop = std::move(*loop);
  out.projected_area_mm2 = g::region_projected_area(mesh, cut->subpanel_region, doc.plane);
  for (auto v : cut->seam) out.seam.push_back(g::to_glm(mesh.point(v)));
  out.result = std::move(*cut);
  return out;
}

// The previous state's cuts up to the first whose strokes or range changed.
std::size_t reusable_cuts(const Document& doc, const Document* prev_doc, const DerivedState* prev) {
  if (!prev_doc || !prev || !prev->mesh) return 0;
  std::size_t k = 0;
  for (; k < doc.cuts.size() && k < prev_doc->cuts.size() && k < prev->cuts.size(); ++k) {
    const DocCut &a = doc.cuts[k], &b = prev_doc->cuts[k];
    if (a.first_stroke != b.first_stroke || a.end_stroke != b.end_stroke) break;
    bool same = true;
    for (std::size_t i = a.first_stroke; i < a.end_stroke && same; ++i) same = doc.strokes[i] == prev_doc->strokes[i];
    if (!same) break;
  }
  // A partial reuse would need the mesh as it was after cut k; only the whole set is kept.
  return k == prev->cuts.size() ? k : 0;
}

}  // namespace

bool derivation_cuts(const Document& doc, const Document* previous_doc, const DerivedState* previous) {
  return reusable_cuts(doc, previous_doc, previous) < doc.cuts.size();
}

tl::expected<DerivedState, std::string> derive_state(const SketchInputs& in, const Document& doc,
                                                     const Document* previous_doc, const DerivedState* previous) {
  DerivedState out;
  const std::size_t kept = reusable_cuts(doc, previous_doc, previous);
  std::shared_ptr<g::PanelMesh> mesh;
  std::optional<g::VisibilityIndex> index;
  if (kept > 0) {
    out.cuts.assign(previous->cuts.begin(), previous->cuts.begin() + std::ptrdiff_t(kept));
    out.readings.assign(previous->readings.begin(),
                        previous->readings.begin() + std::ptrdiff_t(previous->cuts[kept - 1].end_stroke));
  }
  if (kept < doc.cuts.size()) {
    mesh = std::make_shared<g::PanelMesh>(kept > 0 ? *previous->mesh : *in.mesh);
    index.emplace(*mesh, doc.plane);
  }
  for (std::size_t k = kept; k < doc.cuts.size(); ++k) {
    const DocCut& c = doc.cuts[k];
    g::SketchState state(doc.plane, in.targets);
    if (auto ok = read_strokes(in, doc, c.first_stroke, c.end_stroke, state, out.readings); !ok)
      return tl::unexpected(ok.error());
    auto cut = make_cut(in, doc, c, state, *mesh, *index);
    if (!cut) return tl::unexpected(cut.error());
    out.cuts.push_back(std::move(*cut));
  }
  if (mesh) {
    g::update_normals(*mesh);  // the seam's new vertices and faces get their normals (drawing only)
    out.mesh = std::move(mesh);
  } else if (kept > 0)
    out.mesh = previous->mesh;
  else
    out.mesh = in.mesh;
  // The loop being drawn.
  g::SketchState state(doc.plane, in.targets);
  if (auto ok = read_strokes(in, doc, doc.open_loop_start(), doc.strokes.size(), state, out.readings); !ok)
    return tl::unexpected(ok.error());
  out.open_curves = state.accepted();
  for (std::size_t i = 0; i < out.open_curves.size(); ++i) out.open_curve_names.push_back(state.curve_name(i));
  if (!out.open_curves.empty()) {
    auto loop = state.close(in.options.loop);
    if (loop)
      out.open_loop = std::move(*loop);
    else
      out.open_loop_problem = loop.error();
  }
  return out;
}

}  // namespace tapeline::app
