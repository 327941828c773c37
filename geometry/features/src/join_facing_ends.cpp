// Curve pieces joined across short facing gaps (see join_facing_ends.hpp).
#include "join_facing_ends.hpp"

#include "chains.hpp"
#include "feature_common.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace tapeline::geometry::feature_steps {

namespace {

// Two ends face each other when each points within this of the line to the other, degrees.
constexpr double kFacingDeg = 25.0;

struct End {
  std::size_t piece;
  bool back;                     // the piece's last point (else its first)
  glm::dvec3 at{0.0}, out{0.0};  // mm; unit, pointing away from the piece
};

// End e's direction away from its piece over span_mm.
glm::dvec3 outward(const RawCurve& c, bool back, double span_mm) {
  const std::size_t i = back ? c.points.size() - 1 : 0, j = back ? i - 1 : 1;
  const glm::dvec3 edge = c.points[i] - c.points[j];
  const double l = glm::length(edge);
  return chain_tangent(c.points, false, i, span_mm, l > 0 ? edge / l : glm::dvec3(1.0, 0.0, 0.0));
}

}  // namespace

std::vector<RawCurve> join_facing_ends(std::vector<RawCurve> pieces, double max_gap_mm, double span_mm) {
  std::vector<End> ends;
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    const auto& c = pieces[p];
    if (c.closed || c.points.size() < 2) continue;
    for (const bool back : {false, true})
      ends.push_back({p, back, back ? c.points.back() : c.points.front(), outward(c, back, span_mm)});
  }
  // The facing pairs, nearest first (ties by index: deterministic).
  struct Pair {
    double gap;
    std::size_t a, b;  // indices into ends
  };
  std::vector<Pair> pairs;
  const double min_cos = std::cos(kFacingDeg * kPi / 180.0);
  for (std::size_t a = 0; a < ends.size(); ++a)
    for (std::size_t b = a + 1; b < ends.size(); ++b) {
      const glm::dvec3 v = ends[b].at - ends[a].at;
      const double gap = glm::length(v);
      if (gap > max_gap_mm || ends[a].piece == ends[b].piece) continue;
      // Facing: each points at the other, and they run on into each other (at a shared point, where chains were
      // split at a junction, only the latter: the straight way on through it).
      const bool on = glm::dot(ends[a].out, ends[b].out) <= -min_cos;
      if (on &&
          (!(gap > 0) || (glm::dot(ends[a].out, v) >= min_cos * gap && glm::dot(ends[b].out, -v) >= min_cos * gap)))
        pairs.push_back({gap, a, b});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.gap != y.gap ? x.gap < y.gap : x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  std::vector<std::ptrdiff_t> link(ends.size(), -1);  // the end each end is joined to
  for (const auto& pr : pairs)
    if (link[pr.a] < 0 && link[pr.b] < 0) {
      link[pr.a] = std::ptrdiff_t(pr.b);
      link[pr.b] = std::ptrdiff_t(pr.a);
    }
  // Walk the joined pieces: from an unjoined end through each piece and across each link (a loop of links: closed).
  std::vector<std::ptrdiff_t> end_of(2 * pieces.size(), -1);  // (piece, back) -> index into ends
  for (std::size_t e = 0; e < ends.size(); ++e) end_of[2 * ends[e].piece + (ends[e].back ? 1 : 0)] = std::ptrdiff_t(e);
  std::vector<char> used(pieces.size(), 0);
  std::vector<RawCurve> out;
  auto walk = [&](std::size_t start, bool closed) {
    RawCurve joined = pieces[ends[start].piece];
    joined.points.clear();
    std::size_t e = start;
    for (;;) {
      const End& in = ends[e];
      assert(!used[in.piece]);
      used[in.piece] = 1;
      const auto& pts = pieces[in.piece].points;
      if (in.back)
        joined.points.insert(joined.points.end(), pts.rbegin(), pts.rend());
      else
        joined.points.insert(joined.points.end(), pts.begin(), pts.end());
      const auto other = std::size_t(end_of[2 * in.piece + (in.back ? 0 : 1)]);
      if (link[other] < 0 || used[ends[std::size_t(link[other])].piece]) break;
      e = std::size_t(link[other]);
    }
    joined.closed = closed;
    out.push_back(std::move(joined));
  };
  // From a free first point where there is one (its piece keeps its direction), else from a free last one.
  for (const bool back : {false, true})
    for (std::size_t e = 0; e < ends.size(); ++e)
      if (ends[e].back == back && link[e] < 0 && !used[ends[e].piece]) walk(e, false);
  for (std::size_t e = 0; e < ends.size(); ++e)
    if (!used[ends[e].piece]) walk(e, true);  // every end joined: a loop
  for (std::size_t p = 0; p < pieces.size(); ++p)
    if (!used[p]) out.push_back(std::move(pieces[p]));  // closed, or a single point
  return out;
}

}  // namespace tapeline::geometry::feature_steps
