#include "tools/video/tone_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "tof/conventions.h"

namespace tof::video {

double tone(ToneMap m, double x, double exposure, const ToneShape& shape) {
  if (!(x > 0) || !(exposure > 0) || std::isnan(x)) return 0;
  const double r = x / exposure;
  switch (m) {
    case ToneMap::Gamma: return r >= 1 ? 1.0 : std::pow(r, 1.0 / shape.gamma);
    case ToneMap::Log: {
      if (r >= 1) return 1;
      const double y = 1 + std::log10(r) / shape.decades;
      return y <= 0 ? 0.0 : y;
    }
    case ToneMap::Filmic: return std::isinf(r) ? 1.0 : r / (1 + r);
  }
  return 0;
}

double inverse_tone(ToneMap m, double y, double exposure, const ToneShape& shape) {
  if (!(y > 0)) return 0;
  y = std::min(y, 1.0);
  switch (m) {
    case ToneMap::Gamma: return exposure * std::pow(y, shape.gamma);
    case ToneMap::Log: return exposure * std::pow(10.0, shape.decades * (y - 1));
    case ToneMap::Filmic: return y >= 1 ? std::numeric_limits<double>::infinity() : exposure * y / (1 - y);
  }
  return 0;
}

const char* tone_map_name(ToneMap m) {
  switch (m) {
    case ToneMap::Gamma: return "gamma";
    case ToneMap::Log: return "log";
    case ToneMap::Filmic: return "filmic";
  }
  return "?";
}

std::string describe(ToneMap m, const ToneShape& shape) {
  char buf[64];
  switch (m) {
    case ToneMap::Gamma: std::snprintf(buf, sizeof buf, "gamma tone map, gamma %.3g", shape.gamma); break;
    case ToneMap::Log: std::snprintf(buf, sizeof buf, "log tone map, %.3g decades", shape.decades); break;
    case ToneMap::Filmic: std::snprintf(buf, sizeof buf, "filmic tone map (Reinhard)"); break;
  }
  return buf;
}

void ToneSettings::validate(const std::string& who) const {
  if (!(shape.gamma > 0 && shape.gamma <= 10))
    throw std::invalid_argument(who + " gamma (--gamma): expected a number in (0, 10]");
  if (!(shape.decades > 0 && shape.decades <= 30))
    throw std::invalid_argument(who + " decades (--decades): expected a number in (0, 30]");
  if (!(exposure >= 0 && std::isfinite(exposure)))
    throw std::invalid_argument(who + " exposure (--exposure): expected a finite number > 0 (0: from the percentile)");
  if (!(exposure_percentile > 0 && exposure_percentile <= 100))
    throw std::invalid_argument(who + " exposure_percentile (--exposure-percentile): expected a number in (0, 100]");
}

double percentile_of_positive(std::vector<float> v, double pct) {
  v.erase(std::remove_if(v.begin(), v.end(), [](float x) { return !(x > 0) || std::isinf(x); }), v.end());
  if (v.empty()) return 1;
  const auto k = static_cast<std::size_t>(std::clamp(pct / 100.0, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

void colormap(Colormap m, double v, std::uint8_t rgb[3]) {
  v = std::clamp(v, 0.0, 1.0);
  double c[3] = {v, v, v};
  if (m == Colormap::Cubehelix) {
    // Green 2011 eq. 2: start s = 0.5, rotations r = -1.5, hue h = 1.2, gamma 1.
    const double phi = 2 * kPi * (0.5 / 3 + 1 - 1.5 * v), a = 1.2 * v * (1 - v) / 2;
    const double cp = std::cos(phi), sp = std::sin(phi);
    c[0] = v + a * (-0.14861 * cp + 1.78277 * sp);
    c[1] = v + a * (-0.29227 * cp - 0.90649 * sp);
    c[2] = v + a * (1.97294 * cp);
  }
  for (int i = 0; i < 3; ++i) rgb[i] = static_cast<std::uint8_t>(std::lround(255 * std::clamp(c[i], 0.0, 1.0)));
}

}  // namespace tof::video
