#include "sim/render/medium.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "tof/conventions.h"

namespace tof::render {

glm::dvec3 Medium::transmittance(double l) const {
  const glm::dvec3 s = glm::dvec3(sigma_t()) + sigma_rgb;
  return {std::exp(-s.x * l), std::exp(-s.y * l), std::exp(-s.z * l)};
}

glm::dvec3 Medium::rgb_transmittance(double l) const {
  return {std::exp(-sigma_rgb.x * l), std::exp(-sigma_rgb.y * l), std::exp(-sigma_rgb.z * l)};
}

namespace {

// A medium coefficient is 0 or in [kMinSigma, kMaxSigma] (scene.h): the loader refuses others
// with their JSON pointer; a hand-built scene is refused here.
void check_sigma(double v, const scene::Material& m, const char* what) {
  if (v == 0.0 || (v >= scene::kMinSigma && v <= scene::kMaxSigma)) return;
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  throw std::invalid_argument(m.loc.str() + ": " + what + " must be 0 or in [1e-06, 1e+09] 1/m, got " + buf);
}

}  // namespace

MediaTable build_media(const scene::Scene& scene) {
  MediaTable t;
  t.index.assign(scene.materials.size(), -1);
  for (std::size_t i = 0; i < scene.materials.size(); ++i) {
    const scene::Material& m = scene.materials[i];
    const bool solid = m.transmission && m.transmission->factor > 0 && !m.transmission->thin_walled;
    if (!solid && !m.subsurface) continue;
    Medium md;
    md.ior = std::max(1.0, static_cast<double>(m.transmission ? m.transmission->ior : m.ior));
    if (m.transmission && !m.transmission->thin_walled) {
      const double d = m.transmission->attenuation_distance;
      if (!(d >= scene::kMinAttenuationDistance))
        throw std::invalid_argument(m.loc.str() + ": attenuation distance must be >= 1e-09 m");
      if (std::isfinite(d))
        for (int c = 0; c < 3; ++c) {
          // Beer-Lambert: attenuationColor is the transmittance after attenuationDistance.
          const double col =
              std::clamp(static_cast<double>(m.transmission->attenuation_color[c]), kMinAttenuationColor, 1.0);
          md.sigma_rgb[c] = -std::log(col) / d;
        }
    }
    if (m.subsurface) {
      check_sigma(m.subsurface->sigma_s_per_m, m, "sigma_s");
      check_sigma(m.subsurface->sigma_a_per_m, m, "sigma_a");
      md.sigma_s = m.subsurface->sigma_s_per_m;
      md.sigma_a = m.subsurface->sigma_a_per_m;
      md.g = std::clamp(m.subsurface->g, -kMaxHgAsymmetry, kMaxHgAsymmetry);
      if (md.scatters()) t.any_scattering = true;
    }
    t.index[i] = static_cast<int>(t.media.size());
    t.media.push_back(md);
  }
  return t;
}

double hg_phase(double cos_theta, double g) {
  const double d = 1.0 + g * g - 2.0 * g * cos_theta;
  return (1.0 - g * g) / (4.0 * kPi * d * std::sqrt(d));
}

double hg_sample_cos(double g, double u) {
  if (std::abs(g) < kHgIsotropicG) return 1.0 - 2.0 * u;
  // Inverse CDF of HG in cos: cos = (1 + g^2 - ((1 - g^2) / (1 - g + 2 g u))^2) / (2 g).
  const double s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
  return std::clamp((1.0 + g * g - s * s) / (2.0 * g), -1.0, 1.0);
}

glm::dvec3 hg_sample(const glm::dvec3& dir, double g, double u1, double u2) {
  const double c = hg_sample_cos(g, u1);
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  const double phi = kTwoPi * u2;
  // Orthonormal basis around dir (Duff et al. 2017).
  const double sign = std::copysign(1.0, dir.z);
  const double a = -1.0 / (sign + dir.z);
  const double b = dir.x * dir.y * a;
  const glm::dvec3 t1(1.0 + sign * dir.x * dir.x * a, sign * b, -sign * dir.x);
  const glm::dvec3 t2(b, sign + dir.y * dir.y * a, -dir.y);
  return glm::normalize(s * std::cos(phi) * t1 + s * std::sin(phi) * t2 + c * dir);
}

}  // namespace tof::render
