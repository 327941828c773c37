#include "tapeline/input/display_mapping.hpp"

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace tapeline::input {

Point2 DisplayMapping::map(Point2 n) const {
  double x0 = target.x, y0 = target.y, w = target.width, h = target.height;
  if (keep_aspect && tablet_width_mm > 0.0 && tablet_height_mm > 0.0) {
    const double tablet = tablet_width_mm / tablet_height_mm, screen = w / h;
    if (tablet > screen) {  // tablet wider: full width, letterboxed
      const double hh = w / tablet;
      y0 += 0.5 * (h - hh);
      h = hh;
    } else {
      const double ww = h * tablet;
      x0 += 0.5 * (w - ww);
      w = ww;
    }
  }
  const double px = x0 + n.x * w, py = y0 + n.y * h;
  const auto& c = calibration;
  return {c[0] * px + c[1] * py + c[2], c[3] * px + c[4] * py + c[5]};
}

tl::expected<CalibrationResult, std::string> calibrate(std::span<const CalibrationTap> taps) {
  if (taps.size() < 3) return tl::unexpected("calibration needs at least 3 taps, got " + std::to_string(taps.size()));
  // Normal equations of the two independent 3-parameter least-squares problems (shared matrix).
  double m[3][3] = {}, bx[3] = {}, by[3] = {};
  double cx = 0, cy = 0;
  for (const auto& t : taps) {
    cx += t.measured.x;
    cy += t.measured.y;
  }
  cx /= double(taps.size());
  cy /= double(taps.size());
  for (const auto& t : taps) {
    const double v[3] = {t.measured.x - cx, t.measured.y - cy, 1.0};  // centred: better conditioned
    for (int i = 0; i < 3; ++i) {
      bx[i] += v[i] * t.expected.x;
      by[i] += v[i] * t.expected.y;
      for (int j = 0; j < 3; ++j) m[i][j] += v[i] * v[j];
    }
  }
  auto det3 = [](const double a[3][3]) {
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  };
  const double det = det3(m);
  // Collinear taps: the scatter matrix of the centred taps is (nearly) singular.
  const double scale = m[0][0] + m[1][1];
  if (!(std::abs(det) > 1e-9 * scale * scale * double(taps.size())))
    return tl::unexpected(std::string("calibration taps are (nearly) collinear; tap the four corners"));
  auto solve = [&](const double b[3], double out[3]) {
    for (int c = 0; c < 3; ++c) {
      double t[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) t[i][j] = j == c ? b[i] : m[i][j];
      out[c] = det3(t) / det;
    }
  };
  double ax[3], ay[3];
  solve(bx, ax);
  solve(by, ay);
  CalibrationResult r;
  // Undo the centring: a*(x - cx) + b*(y - cy) + c.
  r.affine = {ax[0], ax[1], ax[2] - ax[0] * cx - ax[1] * cy, ay[0], ay[1], ay[2] - ay[0] * cx - ay[1] * cy};
  double sum2 = 0.0;
  for (const auto& t : taps) {
    const double px = r.affine[0] * t.measured.x + r.affine[1] * t.measured.y + r.affine[2];
    const double py = r.affine[3] * t.measured.x + r.affine[4] * t.measured.y + r.affine[5];
    const double e = std::hypot(px - t.expected.x, py - t.expected.y);
    sum2 += e * e;
    r.max_px = std::max(r.max_px, e);
  }
  r.rms_px = std::sqrt(sum2 / double(taps.size()));
  return r;
}

tl::expected<DisplayMapping, std::string> read_mapping(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return tl::unexpected(path + ": cannot open the display mapping file");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return tl::unexpected(path + ": not a JSON object");
  DisplayMapping m;
  try {
    const auto& t = j.at("target");
    m.target = {t.at("x").get<double>(), t.at("y").get<double>(), t.at("width").get<double>(),
                t.at("height").get<double>()};
    m.tablet_width_mm = j.at("tablet_mm").at(0).get<double>();
    m.tablet_height_mm = j.at("tablet_mm").at(1).get<double>();
    m.keep_aspect = j.at("keep_aspect").get<bool>();
    const auto& c = j.at("calibration");
    if (!c.is_array() || c.size() != 6) return tl::unexpected(path + ": \"calibration\" must have 6 numbers");
    for (std::size_t i = 0; i < 6; ++i) m.calibration[i] = c.at(i).get<double>();
  } catch (const nlohmann::json::exception& e) {
    return tl::unexpected(path + ": " + e.what());
  }
  if (!(m.target.width > 0 && m.target.height > 0))
    return tl::unexpected(path + ": target width and height must be > 0");
  return m;
}

tl::expected<void, std::string> write_mapping(const DisplayMapping& m, const std::string& path) {
  nlohmann::ordered_json j;
  j["target"] = {{"x", m.target.x}, {"y", m.target.y}, {"width", m.target.width}, {"height", m.target.height}};
  j["tablet_mm"] = {m.tablet_width_mm, m.tablet_height_mm};
  j["keep_aspect"] = m.keep_aspect;
  j["calibration"] = m.calibration;
  const std::string text = j.dump(2) + "\n";
  // Atomic: write a sibling temporary, flush it to disk, rename over the target.
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return tl::unexpected(path + ": cannot write (" + std::strerror(errno) + ")");
  const bool ok =
      std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  std::fclose(f);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return tl::unexpected(path + ": cannot write (" + std::strerror(errno) + ")");
  }
  return {};
}

}  // namespace tapeline::input
