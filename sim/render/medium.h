// Homogeneous media inside closed meshes (refractive solids with Beer-Lambert absorption,
// subsurface scattering) and the Henyey-Greenstein phase function. Directions are unit
// vectors; the phase function is normalised over the sphere (1/sr).
#pragma once

#include <cmath>
#include <vector>

#include <glm/glm.hpp>

#include "sim/scene/scene.h"

namespace tof::render {

// A black attenuationColor is clamped to this transmittance, so that sigma = -ln(c) / d stays
// finite (~69 / d: nothing passes in practice).
inline constexpr double kMinAttenuationColor = 1e-30;
// |g| of the Henyey-Greenstein phase function is clamped to this: at |g| = 1 it is a delta
// and its density (1 - g^2) / (1 + g^2 - 2 g cos)^(3/2) is 0 / 0 in the peak.
inline constexpr double kMaxHgAsymmetry = 0.999;
// Below this |g| HG sampling uses the isotropic inverse CDF (the general one divides by g).
inline constexpr double kHgIsotropicG = 1e-3;

// The interior of a solid: index of refraction, scalar scattering / absorption of the
// subsurface extension (free-flight sampled) and the rgb Beer-Lambert absorption of
// KHR_materials_volume (applied deterministically), docs/materials.md.
struct Medium {
  double ior = 1.5;
  double sigma_s = 0;         // 1/m
  double sigma_a = 0;         // 1/m (scalar, part of the free-flight sigma_t)
  glm::dvec3 sigma_rgb{0.0};  // 1/m, -ln(attenuationColor) / attenuationDistance
  double g = 0;               // HG asymmetry
  double sigma_t() const { return sigma_s + sigma_a; }
  bool scatters() const { return sigma_s + sigma_a > 0; }
  // Transmittance (rgb) of a straight segment of length l inside: exp(-(sigma_t + sigma_rgb) l).
  glm::dvec3 transmittance(double l) const;
  // The KHR_materials_volume part alone: exp(-sigma_rgb l).
  glm::dvec3 rgb_transmittance(double l) const;
  // Free-flight distance drawn from the density sigma_t exp(-sigma_t t) by the inverse CDF,
  // u in [0, 1) (scatters() must hold).
  double sample_distance(double u) const { return -std::log(1.0 - u) / sigma_t(); }
  // Throughput factor of a scattering event sampled at distance t: the rgb absorption
  // exp(-sigma_rgb t) times the single-scattering albedo sigma_s / sigma_t (the free-flight
  // pdf cancels the scalar transmittance exp(-sigma_t t)).
  glm::dvec3 scattering_weight(double t) const { return rgb_transmittance(t) * (sigma_s / sigma_t()); }
};

// Media of a scene, indexed by material: `index[m]` = -1 for a material without a solid
// interior, else an index into `media`. A material has a medium when it is a smooth solid
// (KHR_materials_transmission with factor > 0 and KHR_materials_volume thicknessFactor > 0) or
// carries TOF_materials_subsurface.
struct MediaTable {
  std::vector<int> index;
  std::vector<Medium> media;
  bool any_scattering = false;  // some medium has sigma_t > 0 (free-flight code is entered)
};
// Throws std::invalid_argument naming the material when a coefficient is outside the ranges
// of scene.h (kMinSigma / kMaxSigma, kMinAttenuationDistance).
MediaTable build_media(const scene::Scene& scene);

// Henyey-Greenstein phase function p(cos) = (1 - g^2) / (4 pi (1 + g^2 - 2 g cos)^(3/2)),
// cos = dot(w_in_travel, w_out_travel) (forward scattering for g > 0). Integrates to 1.
double hg_phase(double cos_theta, double g);
// Samples cos_theta from hg_phase by the inverse CDF (Pharr et al., PBRT 3 eq. 15.6 area),
// u in [0, 1).
double hg_sample_cos(double g, double u);
// Direction scattered from travel direction `dir` by HG (u1 for cos, u2 for the azimuth).
// Its density is hg_phase(dot(dir, result), g).
glm::dvec3 hg_sample(const glm::dvec3& dir, double g, double u1, double u2);

}  // namespace tof::render
