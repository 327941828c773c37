// Line, circle (Hyper + geometric) and ellipse (Halíř–Flusser + geometric) fits.
#include "tapeline/geometry/sketch/primitive_fit.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <vector>

namespace tapeline::geometry {

namespace {

constexpr double kPi = std::numbers::pi;
// Relative step below which Levenberg–Marquardt stops: far below any drawing precision.
constexpr double kConvergedRelativeStep = 1e-9;
// Points whose spread (RMS distance to their centroid) is below this fraction of their coordinates'
// magnitude carry no shape: treat them as degenerate rather than amplify rounding.
constexpr double kDegenerateSpread = 1e-12;
// Foot-point parameter precision, radians: 1e-10 rad moves the foot by 1e-10 * a, far below drawing precision.
constexpr double kFootParamTolerance = 1e-10;
// Levenberg–Marquardt also stops when an accepted step lowers the cost by less than this fraction.
constexpr double kConvergedRelativeCost = 1e-10;

double wrap(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

struct Frame {
  glm::dvec2 mean{0.0};
  double scale = 1.0;  // RMS distance of the points to their mean
};

Frame normalising_frame(std::span<const glm::dvec2> pts) {
  Frame f;
  for (const auto& p : pts) f.mean += p;
  f.mean /= double(pts.size());
  double s2 = 0.0;
  for (const auto& p : pts) s2 += glm::dot(p - f.mean, p - f.mean);
  f.scale = std::sqrt(s2 / double(pts.size()));
  return f;
}

bool degenerate(const Frame& f) {
  return !(f.scale > kDegenerateSpread * std::max(1.0, std::abs(f.mean.x) + std::abs(f.mean.y)));
}

// Fit quality from n (signed) distances to the fitted curve, distance_at(i) for i < n, mm.
template <typename DistanceAt>
FitQuality quality_from(std::size_t n, const FitOptions& o, DistanceAt&& distance_at) {
  FitQuality q;
  double sum2 = 0.0;
  std::size_t on = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::abs(distance_at(i));
    sum2 += d * d;
    q.max_mm = std::max(q.max_mm, d);
    if (d <= o.coverage_tolerance_mm) ++on;
  }
  q.rms_mm = std::sqrt(sum2 / double(n));
  q.coverage = double(on) / double(n);
  return q;
}

template <typename Distance>
FitQuality quality_of(std::span<const glm::dvec2> pts, const FitOptions& o, Distance&& distance) {
  return quality_from(pts.size(), o, [&](std::size_t i) { return distance(pts[i]); });
}

// Signed angular travel of the points about c, following their order.
double unwrapped_sweep(std::span<const glm::dvec2> pts, glm::dvec2 c, double* start) {
  double prev = std::atan2(pts[0].y - c.y, pts[0].x - c.x);
  *start = prev;
  double total = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double a = std::atan2(pts[i].y - c.y, pts[i].x - c.x);
    total += wrap(a - prev);
    prev = a;
  }
  return total;
}

}  // namespace

glm::dvec2 CircleFit::point(double angle_rad) const {
  return center + radius_mm * glm::dvec2(std::cos(angle_rad), std::sin(angle_rad));
}

glm::dvec2 EllipseFit::point(double t) const {
  const double c = std::cos(rotation_rad), s = std::sin(rotation_rad);
  const glm::dvec2 local(semi_major_mm * std::cos(t), semi_minor_mm * std::sin(t));
  return center + glm::dvec2(c * local.x - s * local.y, s * local.x + c * local.y);
}

tl::expected<LineFit, std::string> fit_line(std::span<const glm::dvec2> pts, const FitOptions& o) {
  if (pts.size() < 2) return tl::unexpected(std::string("a line needs at least 2 points"));
  const Frame f = normalising_frame(pts);
  if (degenerate(f)) return tl::unexpected(std::string("the points have no extent"));
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (const auto& p : pts) {
    const glm::dvec2 d = p - f.mean;
    sxx += d.x * d.x;
    sxy += d.x * d.y;
    syy += d.y * d.y;
  }
  // Principal direction of the 2x2 scatter matrix.
  const double angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  const glm::dvec2 dir(std::cos(angle), std::sin(angle));
  const glm::dvec2 normal(-dir.y, dir.x);
  LineFit fit;
  fit.start = f.mean + glm::dot(pts.front() - f.mean, dir) * dir;
  fit.end = f.mean + glm::dot(pts.back() - f.mean, dir) * dir;
  fit.length_mm = glm::length(fit.end - fit.start);
  fit.direction = glm::dot(pts.back() - pts.front(), dir) < 0.0 ? -dir : dir;
  fit.quality = quality_of(pts, o, [&](glm::dvec2 p) { return glm::dot(p - f.mean, normal); });
  return fit;
}

tl::expected<CircleFit, std::string> fit_circle(std::span<const glm::dvec2> pts, const FitOptions& o) {
  if (pts.size() < 3) return tl::unexpected(std::string("a circle needs at least 3 points"));
  const Frame f = normalising_frame(pts);
  if (degenerate(f)) return tl::unexpected(std::string("the points have no extent"));
  // Hyper fit on normalised coordinates: minimise A^T M A subject to A^T N A = 1 (Al-Sharadqah & Chernov).
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  double zmean = 0.0;
  for (const auto& p : pts) {
    const glm::dvec2 q = (p - f.mean) / f.scale;
    const double z = glm::dot(q, q);
    const Eigen::Vector4d row(z, q.x, q.y, 1.0);
    m += row * row.transpose();
    zmean += z;
  }
  const double n = double(pts.size());
  m /= n;
  zmean /= n;
  Eigen::Matrix4d nmat;
  nmat << 8.0 * zmean, 0, 0, 2, 0, 1, 0, 0, 0, 0, 1, 0, 2, 0, 0, 0;
  Eigen::EigenSolver<Eigen::Matrix4d> es(nmat.inverse() * m);
  if (es.info() != Eigen::Success) return tl::unexpected(std::string("circle fit did not converge"));
  // The solution is the eigenvector of the smallest non-negative eigenvalue.
  int best = -1;
  double best_value = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    const auto ev = es.eigenvalues()[i];
    if (std::abs(ev.imag()) > 1e-9 * (1.0 + std::abs(ev.real()))) continue;
    if (ev.real() < -1e-12 || ev.real() >= best_value) continue;
    best_value = ev.real();
    best = i;
  }
  if (best < 0) return tl::unexpected(std::string("circle fit found no solution"));
  const Eigen::Vector4d a = es.eigenvectors().col(best).real();
  CircleFit fit;
  if (std::abs(a[0]) < 1e-10 * a.norm()) return tl::unexpected(std::string("the points are collinear"));
  glm::dvec2 c(-a[1] / (2.0 * a[0]), -a[2] / (2.0 * a[0]));
  double r2 = (a[1] * a[1] + a[2] * a[2] - 4.0 * a[0] * a[3]) / (4.0 * a[0] * a[0]);
  if (!(r2 > 0.0)) return tl::unexpected(std::string("circle fit found no real circle"));
  double r = std::sqrt(r2);

  // Levenberg–Marquardt on the orthogonal distances (normalised coordinates).
  std::vector<glm::dvec2> q(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) q[i] = (pts[i] - f.mean) / f.scale;
  auto cost = [&](glm::dvec2 cc, double rr) {
    double s = 0.0;
    for (const auto& p : q) {
      const double d = glm::length(p - cc) - rr;
      s += d * d;
    }
    return s;
  };
  double lambda = 1e-3, current = cost(c, r);
  for (int it = 0; it < o.max_iterations; ++it) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (const auto& p : q) {
      const glm::dvec2 d = p - c;
      const double len = std::max(glm::length(d), 1e-300);
      const Eigen::Vector3d j(-d.x / len, -d.y / len, -1.0);
      jtj += j * j.transpose();
      jtr += j * (len - r);
    }
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::Matrix3d a3 = jtj;
      a3.diagonal() *= 1.0 + lambda;
      const Eigen::Vector3d step = a3.ldlt().solve(-jtr);
      const glm::dvec2 nc = c + glm::dvec2(step[0], step[1]);
      const double nr = r + step[2];
      const double next = cost(nc, nr);
      if (next <= current && nr > 0.0) {
        const bool done = step.norm() < kConvergedRelativeStep * (1.0 + r);
        c = nc;
        r = nr;
        current = next;
        lambda = std::max(lambda * 0.3, 1e-12);
        improved = true;
        if (done) it = o.max_iterations;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  fit.center = f.mean + c * f.scale;
  fit.radius_mm = r * f.scale;
  fit.sweep_rad = unwrapped_sweep(pts, fit.center, &fit.start_rad);
  fit.closed = std::abs(fit.sweep_rad) >= o.closed_sweep_turns * 2.0 * kPi;
  fit.quality = quality_of(pts, o, [&](glm::dvec2 p) { return glm::length(p - fit.center) - fit.radius_mm; });
  return fit;
}

namespace {

// Newton on the foot-point condition, from parameter t0 (NaN: from the point's own angle).
EllipseFoot foot_from(const EllipseFit& e, glm::dvec2 p, double t0) {
  const double c = std::cos(e.rotation_rad), s = std::sin(e.rotation_rad);
  const glm::dvec2 d = p - e.center;
  const glm::dvec2 q(c * d.x + s * d.y, -s * d.x + c * d.y);
  const double a = e.semi_major_mm, b = e.semi_minor_mm;
  double t = std::isnan(t0) ? std::atan2(a * q.y, b * q.x) : t0;
  double st = std::sin(t), ct = std::cos(t);
  for (int it = 0; it < 24; ++it) {
    const double g = (b * b - a * a) * st * ct + a * q.x * st - b * q.y * ct;
    const double h = (b * b - a * a) * (ct * ct - st * st) + a * q.x * ct + b * q.y * st;
    double step = h > 1e-300 ? -g / h : -g / (std::abs(h) + a * a);
    step = std::clamp(step, -0.5, 0.5);
    t += step;
    st = std::sin(t);
    ct = std::cos(t);
    if (std::abs(step) < kFootParamTolerance) break;
  }
  const glm::dvec2 foot(a * ct, b * st);
  const double dist = glm::length(q - foot);
  const double inside = (q.x * q.x) / (a * a) + (q.y * q.y) / (b * b);
  return {.distance_mm = inside >= 1.0 ? dist : -dist, .param_rad = t};
}

}  // namespace

EllipseFoot ellipse_foot(const EllipseFit& e, glm::dvec2 p) {
  return foot_from(e, p, std::numeric_limits<double>::quiet_NaN());
}

tl::expected<EllipseFit, std::string> fit_ellipse(std::span<const glm::dvec2> pts, const FitOptions& o) {
  if (pts.size() < 5) return tl::unexpected(std::string("an ellipse needs at least 5 points"));
  const Frame f = normalising_frame(pts);
  if (degenerate(f)) return tl::unexpected(std::string("the points have no extent"));
  // Halíř & Flusser (1998): numerically stable direct least squares, on normalised coordinates.
  Eigen::Matrix3d s1 = Eigen::Matrix3d::Zero(), s2 = Eigen::Matrix3d::Zero(), s3 = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) {
    const glm::dvec2 q = (p - f.mean) / f.scale;
    const Eigen::Vector3d d1(q.x * q.x, q.x * q.y, q.y * q.y), d2(q.x, q.y, 1.0);
    s1 += d1 * d1.transpose();
    s2 += d1 * d2.transpose();
    s3 += d2 * d2.transpose();
  }
  const Eigen::Matrix3d t = -s3.inverse() * s2.transpose();
  const Eigen::Matrix3d m0 = s1 + s2 * t;
  Eigen::Matrix3d m;
  m.row(0) = m0.row(2) / 2.0;
  m.row(1) = -m0.row(1);
  m.row(2) = m0.row(0) / 2.0;
  Eigen::EigenSolver<Eigen::Matrix3d> es(m);
  if (es.info() != Eigen::Success) return tl::unexpected(std::string("ellipse fit did not converge"));
  int pick = -1;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d v = es.eigenvectors().col(i).real();
    if (4.0 * v[0] * v[2] - v[1] * v[1] > 0.0) pick = i;
  }
  if (pick < 0) return tl::unexpected(std::string("the points are not elliptic (best conic is not an ellipse)"));
  const Eigen::Vector3d a1 = es.eigenvectors().col(pick).real();
  const Eigen::Vector3d a2 = t * a1;
  const double A = a1[0], B = a1[1], C = a1[2], D = a2[0], E = a2[1], F = a2[2];
  const double det = 4.0 * A * C - B * B;
  glm::dvec2 c((B * E - 2.0 * C * D) / det, (B * D - 2.0 * A * E) / det);
  const double fc = A * c.x * c.x + B * c.x * c.y + C * c.y * c.y + D * c.x + E * c.y + F;
  const Eigen::Matrix2d q2{{A, B / 2.0}, {B / 2.0, C}};
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> qs(q2);
  const double l0 = qs.eigenvalues()[0], l1 = qs.eigenvalues()[1];
  if (!(-fc / l0 > 0.0 && -fc / l1 > 0.0)) return tl::unexpected(std::string("the points are not elliptic"));
  // The smaller eigenvalue belongs to the major axis.
  double ea = std::sqrt(-fc / l0), eb = std::sqrt(-fc / l1);
  Eigen::Vector2d major = qs.eigenvectors().col(0);
  if (ea < eb) {
    std::swap(ea, eb);
    major = qs.eigenvectors().col(1);
  }
  EllipseFit e{.center = c, .semi_major_mm = ea, .semi_minor_mm = eb, .rotation_rad = std::atan2(major[1], major[0])};

  // Levenberg–Marquardt on orthogonal distances, parameters (cx, cy, a, b, theta), normalised coordinates.
  // Foot-point parameters are warm-started from the previous evaluation.
  std::vector<glm::dvec2> q(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) q[i] = (pts[i] - f.mean) / f.scale;
  std::vector<double> t_cur(q.size(), std::numeric_limits<double>::quiet_NaN()), t_try(q.size());
  std::vector<double> d_cur(q.size());
  auto evaluate = [&](const EllipseFit& x, const std::vector<double>& t0, std::vector<double>& t_out,
                      std::vector<double>& d_out) {
    double sum = 0.0;
    for (std::size_t i = 0; i < q.size(); ++i) {
      const auto foot = foot_from(x, q[i], t0[i]);
      t_out[i] = foot.param_rad;
      d_out[i] = foot.distance_mm;
      sum += foot.distance_mm * foot.distance_mm;
    }
    return sum;
  };
  std::vector<double> d_try(q.size());
  double lambda = 1e-3, current = evaluate(e, t_cur, t_try, d_cur);
  t_cur = t_try;
  using Vec5 = Eigen::Matrix<double, 5, 1>;
  using Mat5 = Eigen::Matrix<double, 5, 5>;
  for (int it = 0; it < o.max_iterations; ++it) {
    Mat5 jtj = Mat5::Zero();
    Vec5 jtr = Vec5::Zero();
    const double cr = std::cos(e.rotation_rad), sr = std::sin(e.rotation_rad);
    for (std::size_t i = 0; i < q.size(); ++i) {
      const double ct = std::cos(t_cur[i]), st = std::sin(t_cur[i]);
      // Outward unit normal at the foot point, world frame.
      glm::dvec2 nl(e.semi_minor_mm * ct, e.semi_major_mm * st);
      nl /= std::max(glm::length(nl), 1e-300);
      const glm::dvec2 nw(cr * nl.x - sr * nl.y, sr * nl.x + cr * nl.y);
      // d(point)/d(params) at fixed parameter: the distance derivative is -n . dX/dp.
      const glm::dvec2 da(cr * ct, sr * ct), db(-sr * st, cr * st);
      const glm::dvec2 local(e.semi_major_mm * ct, e.semi_minor_mm * st);
      const glm::dvec2 dth(-sr * local.x - cr * local.y, cr * local.x - sr * local.y);
      Vec5 j;
      j << -nw.x, -nw.y, -glm::dot(nw, da), -glm::dot(nw, db), -glm::dot(nw, dth);
      jtj += j * j.transpose();
      jtr += j * d_cur[i];
    }
    bool improved = false, done = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Mat5 a5 = jtj;
      a5.diagonal() *= 1.0 + lambda;
      a5.diagonal().array() += 1e-15;
      const Vec5 step = a5.ldlt().solve(-jtr);
      EllipseFit next = e;
      next.center += glm::dvec2(step[0], step[1]);
      next.semi_major_mm += step[2];
      next.semi_minor_mm += step[3];
      next.rotation_rad += step[4];
      if (next.semi_major_mm > 0.0 && next.semi_minor_mm > 0.0) {
        const double value = evaluate(next, t_cur, t_try, d_try);
        if (value <= current) {
          done = step.norm() < kConvergedRelativeStep * (1.0 + e.semi_major_mm) ||
                 current - value <= kConvergedRelativeCost * current;
          e = next;
          current = value;
          std::swap(t_cur, t_try);
          std::swap(d_cur, d_try);
          lambda = std::max(lambda * 0.3, 1e-12);
          improved = true;
          continue;
        }
      }
      lambda *= 10.0;
    }
    if (!improved || done) break;
  }
  if (e.semi_major_mm < e.semi_minor_mm) {
    std::swap(e.semi_major_mm, e.semi_minor_mm);
    e.rotation_rad += kPi / 2.0;
  }
  e.rotation_rad = wrap(e.rotation_rad);
  if (e.rotation_rad > kPi / 2.0) e.rotation_rad -= kPi;
  if (e.rotation_rad <= -kPi / 2.0) e.rotation_rad += kPi;
  // Back to millimetres.
  e.center = f.mean + e.center * f.scale;
  e.semi_major_mm *= f.scale;
  e.semi_minor_mm *= f.scale;
  // Parameter sweep following the points: the last evaluation's foot parameters (swapping the axes or
  // turning the ellipse by a half turn shifts every parameter alike, so differences stay), and its
  // distances (scaled back to millimetres) for the quality.
  e.start_param = wrap(ellipse_foot(e, pts[0]).param_rad);
  double total = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) total += wrap(t_cur[i] - t_cur[i - 1]);
  e.sweep_param = total;
  e.closed = std::abs(total) >= o.closed_sweep_turns * 2.0 * kPi;
  e.quality = quality_from(d_cur.size(), o, [&](std::size_t i) { return d_cur[i] * f.scale; });
  return e;
}

}  // namespace tapeline::geometry
