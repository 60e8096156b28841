// Module-internal: fluorescence (TOF_materials_fluorescence, docs/materials.md): the fluorescent
// Lambertian lobe, the exponential emission delay and the record of a path's fluorescent events.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

#include "sim/render/bsdf.h"
#include "sim/scene/scene.h"
#include "tof/conventions.h"

namespace tof::render {

// Fluorescent events of a path: their lifetimes (the phasor of a contribution is multiplied by
// prod_i 1 / (1 + j 2 pi f tau_i), the exact transform of the exponential delay density, thesis
// ch. 6) and the sum of their sampled delays as path length c * sum(delay_i) (histogram only).
inline constexpr int kMaxFluorEvents = 8;
struct FluorTrace {
  int count = 0;
  double tau[kMaxFluorEvents] = {};
  double delay_m = 0;
  bool full() const { return count >= kMaxFluorEvents; }
};

// Path length of an exponential delay of mean lifetime tau (s) drawn by the inverse CDF from
// u in [0, 1): c tau (-ln(1 - u)).
inline double fluorescence_delay_m(double tau, double u) { return kSpeedOfLight * tau * -std::log(1.0 - u); }

// Appends a fluorescent event of lifetime tau with its delay drawn from u (not full()).
inline void add_fluorescent_event(FluorTrace& fl, double tau, double u) {
  fl.tau[fl.count++] = tau;
  fl.delay_m += fluorescence_delay_m(tau, u);
}

// The fluorescent lobe f = albedo / pi on the front side: the fluorophore absorbs what the
// diffuse albedo does not reflect, 1 - mean(base), and re-emits the quantum yield of it.
struct FluorescentLobe {
  double albedo = 0;  // quantum_yield (1 - mean(base)), clamped to [0, 1]
  double tau = 0;     // lifetime, s
  bool active() const { return albedo > 0; }
  double eval(const glm::dvec3& wo, const glm::dvec3& wi) const { return wo.z > 0 && wi.z > 0 ? albedo / kPi : 0.0; }
  // s f, with the scale applied before the division by pi (the order of the renderer's NEE).
  double eval_scaled(const glm::dvec3& wo, const glm::dvec3& wi, double s) const {
    return wo.z > 0 && wi.z > 0 ? s * albedo / kPi : 0.0;
  }
  double pdf(const glm::dvec3& wo, const glm::dvec3& wi) const { return wo.z > 0 ? pdf_cosine_hemisphere(wi) : 0.0; }
  // Cosine-weighted re-emission: weight f cos / pdf = albedo; invalid for wo.z <= 0.
  BsdfSample sample(const glm::dvec3& wo, double u1, double u2) const;
};

// The fluorescent lobe of `m` over the (textured) base colour `base`; inactive without
// TOF_materials_fluorescence.
FluorescentLobe fluorescent_lobe(const scene::Material& m, const glm::dvec3& base);

// Throws std::invalid_argument naming the material when a lifetime lies outside
// [kMinLifetime, kMaxLifetime] of scene.h (the histogram's delay tail must stay finite).
void check_fluorescence(const scene::Scene& scene);

// The longest fluorescence lifetime of the scene's materials, s (0 without fluorescence).
double max_fluorescence_lifetime(const scene::Scene& scene);

}  // namespace tof::render
