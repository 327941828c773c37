// The scan path's refined border points as curves (see cross_section.hpp, refined_curves).
#include "cross_section.hpp"

#include <algorithm>

namespace tapeline::geometry::feature_steps {

namespace {

// One chain's refined points, collected into curves: the run of good points (typed by majority), and its
// far boundary and plateau crossing, each flushed when a point fails or a gap opens.
class ChainCurveBuilder {
 public:
  ChainCurveBuilder(const FeatureOptions& o, std::vector<RawCurve>& out) : m_o(o), m_out(out) {}

  void add(const Refined& rr) {
    m_cur.points.push_back(rr.point);
    // Far points come where both fits agree: a miss leaves a gap, bridged up to bridge_gap_mm.
    if (rr.far_ok) {
      if (!m_far.points.empty() && glm::length(rr.far_point - m_far.points.back()) > m_o.bridge_gap_mm)
        flush_derived(m_far);
      m_far.points.push_back(rr.far_point);
    }
    if (rr.cross_ok) {
      if (!m_cross.points.empty() && glm::length(rr.cross_point - m_cross.points.back()) > m_o.bridge_gap_mm)
        flush_derived(m_cross);
      m_cross.points.push_back(rr.cross_point);
    }
    ++m_votes;
    m_sharp_votes += rr.sharp ? 1 : 0;
    if (!rr.sharp) m_radius_sum += rr.radius;
  }

  void flush(bool closed) {
    despike(m_cur);
    flush_derived(m_far);
    flush_derived(m_cross);
    if (m_cur.points.size() >= 2) {
      m_cur.closed = closed;
      m_cur.type = 2 * m_sharp_votes > m_votes ? FeatureCurveType::sharp : FeatureCurveType::fillet_boundary;
      m_cur.radius = m_votes - m_sharp_votes > 0 ? m_radius_sum / double(m_votes - m_sharp_votes) : 0.0;
      m_out.push_back(m_cur);
    }
    m_cur = {};
    m_sharp_votes = m_votes = 0;
    m_radius_sum = 0;
  }

 private:
  // Spikes: a refined point farther than spike_mm off the line through its neighbours (the cross-section fit
  // found the other side of a band, or noise) is dropped; twice, as a dropped point's neighbours see each
  // other then.
  void despike(RawCurve& rc) const {
    for (int pass = 0; pass < 2 && m_o.spike_mm > 0.0 && rc.points.size() >= 5; ++pass) {
      std::vector<glm::dvec3> kept;
      const std::size_t m = rc.points.size();
      for (std::size_t i = 0; i < m; ++i) {
        if (i < 2 || i + 2 >= m) {
          kept.push_back(rc.points[i]);
          continue;
        }
        const glm::dvec3 a = rc.points[i - 2], b = rc.points[i + 2], p = rc.points[i];
        const glm::dvec3 ab = b - a;
        const double l2 = glm::dot(ab, ab);
        const double t = l2 > 0 ? std::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
        if (glm::length(p - (a + t * ab)) <= m_o.spike_mm) kept.push_back(p);
      }
      rc.points = std::move(kept);
    }
  }
  void flush_derived(RawCurve& d) {
    despike(d);
    if (d.points.size() >= 2) {
      d.type = FeatureCurveType::fillet_boundary;
      m_out.push_back(d);
    }
    d = {};
  }

  const FeatureOptions& m_o;
  std::vector<RawCurve>& m_out;
  RawCurve m_cur, m_far, m_cross;
  int m_sharp_votes = 0, m_votes = 0;
  double m_radius_sum = 0;
};

}  // namespace

std::vector<RawCurve> refined_curves(const RefinedChains& chains, const FeatureOptions& o) {
  std::vector<RawCurve> curves;
  for (std::size_t ci = 0; ci < chains.resampled.size(); ++ci) {
    const Chain& c = chains.resampled[ci];
    if (!o.refine) {
      curves.push_back({c.points, c.closed, FeatureCurveType::fillet_boundary, 0.0});
      continue;
    }
    ChainCurveBuilder builder(o, curves);
    bool broken = false;
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const Refined& rr = chains.refined[chains.first_point[ci] + i];
      if (!rr.ok) {
        builder.flush(false);
        broken = true;
        continue;
      }
      builder.add(rr);
    }
    builder.flush(c.closed && !broken);
  }
  return curves;
}

}  // namespace tapeline::geometry::feature_steps
