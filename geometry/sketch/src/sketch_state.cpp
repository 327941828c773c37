// The sketch state (see sketch.hpp). Steps of beautifying a stroke against it: offsets and overlaps of the targets
// and of the accepted curves, connections between the curves its ends lie near, all scored with the template
// readings in one list. Accepting a reading trims what a connection joins; closing hands the curves to close_loop.
#include "tapeline/geometry/sketch/sketch.hpp"

#include "tapeline/geometry/core/format.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tapeline::geometry {

namespace {

std::vector<glm::dvec2> positions(const Stroke& s) {
  std::vector<glm::dvec2> out;
  out.reserve(s.samples.size());
  for (const auto& q : s.samples) out.push_back(q.position);
  return out;
}

// A candidate's points: every `spacing` mm, at most about kMaxCandidatePoints (a huge drawing: coarser).
constexpr double kMaxCandidatePoints = 4096.0;
std::vector<glm::dvec2> sampled(const PlanarCurve& c, double spacing) {
  auto pts = c.sample(std::max(spacing, c.length() / kMaxCandidatePoints));
  if (c.closed && !pts.empty()) pts.push_back(pts.front());
  return pts;
}

// An offset search result as a candidate of the ranked list.
ExtraCandidate offset_reading(const OffsetCandidate& oc, const CurveRef& ref, const std::vector<CurveRef>& also,
                              const SketchOptions& o) {
  Candidate c;
  c.kind = oc.overlap ? CandidateKind::overlap : CandidateKind::offset;
  c.label = oc.overlap
                ? "overlap with " + ref.name()
                : detail::fmt("offset %.1f mm %s of ", oc.offset_mm, oc.side > 0 ? "left" : "right") + ref.name();
  if (oc.same_curve_as) c.label += ", same curve";  // as the better reading of also.front()
  c.closed = oc.curve.closed;
  c.params = {{"curve_id", double(ref.id)}, {"side", double(oc.side)},
              {"offset_mm", oc.offset_mm},  {"mean_distance_mm", oc.mean_distance_mm},
              {"spread_mm", oc.spread_mm},  {"direction_cos", oc.direction_cos}};
  c.exact = oc.curve;
  c.target = ref;
  c.alternatives = also;
  c.points = sampled(oc.curve, o.candidate_spacing_mm);
  ExtraCandidate e{std::move(c), o.constrained_penalty + o.constrained_rank_weight * oc.score, {}};
  if (oc.overlap) e.scoring_points = oc.beside;
  return e;
}

// The curves a stroke may refer to: the accepted ones first (named by stroke), then the targets (by feature,
// searched through their index).
struct Referable {
  std::vector<PlanarCurve> accepted;
  const OffsetTargets* targets = nullptr;
  std::vector<CurveRef> refs;  // accepted then targets
};

Referable referable(const std::vector<AcceptedCurve>& accepted, const std::vector<TargetCurve>& targets,
                    const OffsetTargets& index) {
  Referable r;
  r.targets = &index;
  for (const auto& a : accepted) {
    r.accepted.push_back(a.curve);
    r.refs.push_back({CurveRef::Kind::stroke, int(a.stroke)});
  }
  for (const auto& t : targets) r.refs.push_back({CurveRef::Kind::feature, t.feature_id});
  return r;
}

std::optional<ExtraCandidate> connection_reading(const std::vector<glm::dvec2>& stroke, const Referable& r,
                                                 const SketchOptions& o) {
  const auto conn = tangent_connection(stroke, r.accepted, r.targets, o.connection);
  if (!conn || conn->max_deviation_mm > o.connection_max_deviation_mm) return std::nullopt;
  if (conn->start && conn->end && conn->start->curve == conn->end->curve) return std::nullopt;  // an offset's ends
  Candidate c;
  c.kind = CandidateKind::connection;
  const CurveRef from = conn->start ? r.refs[conn->start->curve] : CurveRef{};
  const CurveRef to = conn->end ? r.refs[conn->end->curve] : CurveRef{};
  c.label = "connection " + (conn->start ? from.name() : std::string("(free)")) + " to " +
            (conn->end ? to.name() : std::string("(free)"));
  c.params = {{"from_curve", double(from.id)},
              {"to_curve", double(to.id)},
              {"joint_angle_deg", std::max(conn->start_angle_deg, conn->end_angle_deg)},
              {"max_deviation_mm", conn->max_deviation_mm}};
  if (conn->start) c.joints.push_back({from, conn->start->s, conn->start->along_curve, true, conn->start_angle_deg});
  if (conn->end) c.joints.push_back({to, conn->end->s, conn->end->along_curve, false, conn->end_angle_deg});
  c.exact = conn->curve;
  c.points = sampled(conn->curve, o.candidate_spacing_mm);
  const double penalty = conn->start && conn->end ? o.connection_penalty : o.connection_one_end_penalty;
  return ExtraCandidate{std::move(c), penalty};
}

}  // namespace

SketchState::SketchState(ImagingPlane plane, std::vector<TargetCurve> targets)
    : m_plane(plane), m_targets(std::move(targets)) {
  std::vector<PlanarCurve> curves;
  for (const auto& t : m_targets) curves.push_back(t.curve);
  m_target_index = std::make_unique<OffsetTargets>(std::move(curves));
}

tl::expected<CandidateList, std::string> SketchState::beautify(const Stroke& stroke, const SketchOptions& o) const {
  if (auto ok = check_stroke(stroke); !ok) return tl::unexpected(ok.error());
  const auto pts = positions(stroke);
  std::vector<ExtraCandidate> extra;
  auto feature = [&](std::size_t t) { return CurveRef{CurveRef::Kind::feature, m_targets[t].feature_id}; };
  auto stroke_ref = [&](std::size_t a) { return CurveRef{CurveRef::Kind::stroke, int(m_accepted[a].stroke)}; };
  auto refs = [](const std::vector<std::size_t>& ids, auto&& f) {
    std::vector<CurveRef> out;
    for (auto i : ids) out.push_back(f(i));
    return out;
  };
  // An alternative reference of a better reading names that reading's curve.
  auto also = [&](const std::vector<OffsetCandidate>& found, const OffsetCandidate& oc, auto&& f) {
    return oc.same_curve_as ? std::vector<CurveRef>{f(found[*oc.same_curve_as].target)} : refs(oc.same_as, f);
  };
  if (auto found = offset_candidates(pts, *m_target_index, o.offset))
    for (const auto& oc : *found) extra.push_back(offset_reading(oc, feature(oc.target), also(*found, oc, feature), o));
  const Referable r = referable(m_accepted, m_targets, *m_target_index);
  if (!r.accepted.empty())
    if (auto found = offset_candidates(pts, r.accepted, o.offset))
      for (const auto& oc : *found)
        extra.push_back(offset_reading(oc, stroke_ref(oc.target), also(*found, oc, stroke_ref), o));
  if (auto conn = connection_reading(pts, r, o)) {
    if (!extra.empty()) conn->complexity += o.connection_beside_penalty;
    extra.push_back(std::move(*conn));
  }
  return geometry::beautify(stroke, o.beautify, extra);
}

tl::expected<Candidate, std::string> SketchState::set_offset(const Stroke& stroke, const Candidate& c, double mm,
                                                             const SketchOptions& o) const {
  if (c.kind != CandidateKind::offset && c.kind != CandidateKind::overlap)
    return tl::unexpected("a " + std::string(to_string(c.kind)) + " has no offset distance to set");
  // The curve it refers to (a feature seen in several runs: the run nearest the reading).
  const PlanarCurve* target = nullptr;
  double nearest = std::numeric_limits<double>::infinity();
  const glm::dvec2 mid = c.exact ? c.exact->point(0.5 * c.exact->length()) : glm::dvec2(0.0);
  auto consider = [&](const PlanarCurve& curve) {
    if (const double d = curve.closest(mid).distance; d < nearest) {
      nearest = d;
      target = &curve;
    }
  };
  for (const auto& t : m_targets)
    if (c.target.kind == CurveRef::Kind::feature && t.feature_id == c.target.id) consider(t.curve);
  for (const auto& a : m_accepted)
    if (c.target.kind == CurveRef::Kind::stroke && int(a.stroke) == c.target.id) consider(a.curve);
  if (!target) return tl::unexpected(c.target.name() + " is no longer a curve of the sketch");
  const auto pts = positions(stroke);
  const auto found = offset_candidates(pts, std::span<const PlanarCurve>(target, 1), o.offset);
  if (!found) return tl::unexpected(found.error());
  if (found->empty()) return tl::unexpected("the stroke no longer runs beside " + c.target.name());
  const int side = int(c.param("side"));
  const auto same =
      std::find_if(found->begin(), found->end(), [&](const auto& f) { return side == 0 || f.side == side; });
  auto typed = geometry::set_offset(same != found->end() ? *same : found->front(), *target, mm);
  if (!typed) return tl::unexpected(typed.error());
  Candidate out = offset_reading(*typed, c.target, c.alternatives, o).candidate;
  out.score = c.score;
  out.quality = c.quality;
  return out;
}

tl::expected<void, std::string> SketchState::accept(std::size_t stroke, const Candidate& c) {
  PlanarCurve curve = candidate_curve(c);
  if (curve.pieces.empty()) return tl::unexpected("stroke " + std::to_string(stroke) + ": the reading has no geometry");
  // Trims of the accepted curves a connection joins, made on copies first (nothing changes on error).
  std::vector<std::pair<std::size_t, PlanarCurve>> trims;
  for (const auto& j : c.joints) {
    if (j.curve.kind != CurveRef::Kind::stroke) continue;
    const auto it = std::find_if(m_accepted.begin(), m_accepted.end(),
                                 [&](const AcceptedCurve& a) { return int(a.stroke) == j.curve.id; });
    if (it == m_accepted.end())
      return tl::unexpected("stroke " + std::to_string(stroke) + ": the connection joins " + j.curve.name() +
                            ", which is not an accepted curve");
    const Joint joint{.curve = 0, .s = j.s_mm, .point = {}, .tangent = {}, .along_curve = j.along_curve};
    PlanarCurve trimmed = trim_at_joint(it->curve, joint, j.at_start);
    if (trimmed.pieces.empty())
      return tl::unexpected("stroke " + std::to_string(stroke) + ": the connection leaves nothing of " +
                            j.curve.name());
    trims.emplace_back(std::size_t(it - m_accepted.begin()), std::move(trimmed));
  }
  for (auto& [i, t] : trims) m_accepted[i].curve = std::move(t);
  m_accepted.push_back({.stroke = stroke, .candidate = c, .curve = std::move(curve), .exact = candidate_is_exact(c)});
  return {};
}

std::string SketchState::curve_name(std::size_t i) const {
  const auto& a = m_accepted.at(i);
  return "stroke " + std::to_string(a.stroke) + " (" + std::string(to_string(a.candidate.kind)) + ")";
}

tl::expected<ClosedLoop, std::string> SketchState::close(const LoopClosingOptions& o) const {
  std::vector<LoopCurve> curves;
  for (std::size_t i = 0; i < m_accepted.size(); ++i)
    curves.push_back({.curve = m_accepted[i].curve, .exact = m_accepted[i].exact, .name = curve_name(i)});
  return close_loop(curves, o);
}

}  // namespace tapeline::geometry
