// Module-internal: the BSDF of one surface point, composed of the lobes of its material
// (lobes.h, fluorescence.h, rough_dielectric.h). The integrator calls it without looking at
// material features: eval for next-event estimation, sample to extend a path, and the delta
// part (delta_probability, sample_delta, delta_branch). The mixture (docs/materials.md):
//   delta part (mirror / smooth sheet / smooth interface) with probability p_delta, else
//   (1 - rough_t) [fluorescent lobe with probability p_f, else
//                  elastic: diffuse transmission with probability p_t, else the BRDF]
//   + rough_t rough dielectric,
// each choice made with its own uniform and its weight divided by the choice probability.
// Directions in eval / sample are in the local shading frame of the oriented surface; `cur` is
// the medium on the side of wo (-1 = air), `n_cur` its index.
#pragma once

#include <algorithm>

#include <glm/glm.hpp>

#include "sim/render/fluorescence.h"
#include "sim/render/lobes.h"
#include "sim/render/rough_dielectric.h"
#include "sim/render/sampler.h"

namespace tof::render {

// A sampled continuation of the path (non-delta part).
struct ScatterSample {
  bool valid = false;        // false: no continuation, the path ends here
  glm::dvec3 wi{0.0};        // world direction
  glm::dvec3 weight{0.0};    // throughput factor, divided by the lobe choice probabilities
  bool through = false;      // leaves on the back side of the surface
  int medium_after = -1;     // medium of the continuation
  bool fluorescent = false;  // a fluorescent re-emission (lifetime FluorescentLobe::tau)
};

struct SurfaceBsdf {
  MetallicRoughnessLobe brdf;
  DiffuseTransmissionLobe diffuse_t;
  FluorescentLobe fluor;
  // The smooth part. Also for a rough surface (kind None then), its ior and medium describe the
  // interface of the rough lobe.
  SpecularLobe specular;
  RoughDielectric rough;  // alpha, thin, tint (and eta of a sheet); solids get eta per side
  double rough_t = 0;     // mixture weight of the rough lobe (0 = none)

  const glm::dvec3& base_color() const { return brdf.p.base_color; }
  double delta_probability() const { return specular.weight; }
  // Light from behind the surface reaches wo (diffuse transmission or a rough dielectric).
  bool transmits() const { return diffuse_t.active() || rough_t > 0; }
  // The rough lobe seen from medium `cur`.
  RoughDielectric rough_lobe(int cur, double n_cur) const;

  // f of the elastic non-delta part; `through`: wi on the geometric back side. `cur_after`
  // becomes the medium on the side of wi (changed only through a rough interface).
  glm::dvec3 eval(const glm::dvec3& wo, const glm::dvec3& wi, bool through, int cur, double n_cur,
                  int& cur_after) const;
  // s f of the fluorescent lobe (0 when none or wi behind), times fluorescent_share().
  double fluorescent_eval(const glm::dvec3& wo, const glm::dvec3& wi, bool through, double s) const {
    return !through && fluor.active() ? fluor.eval_scaled(wo, wi, s) : 0.0;
  }
  // Share of the non-rough rest in the mixture (1 - rough_t).
  double fluorescent_share() const { return 1.0 - rough_t; }

  // Solid-angle density with which sample() draws wi (local; the shading and geometric normals
  // taken equal): the mixture of the lobes' densities with the choice probabilities.
  double pdf(const glm::dvec3& wo, const glm::dvec3& wi, int cur, double n_cur) const;

  // Extends the path from the oriented surface (frame, geometric normal ng facing wo):
  // uniforms from `u`; `fluor_room` false when the path can take no further fluorescent event.
  ScatterSample sample(const glm::dvec3& wo, const Frame& frame, const glm::dvec3& ng, const VertexSampler& u, int cur,
                       double n_cur, bool fluor_room) const;

  // The delta part, once chosen: reflect or transmit with probability R / 1 - R (a mirror
  // only reflects), weight divided by that choice. World directions, oriented normals.
  DeltaBranch sample_delta(const glm::dvec3& wo, const glm::dvec3& ns, const glm::dvec3& ng, const VertexSampler& u,
                           int cur, double n_cur) const;
  DeltaBranch delta_branch(const glm::dvec3& wo, const glm::dvec3& ns, const glm::dvec3& ng, bool reflect, int cur,
                           double n_cur) const {
    return specular.branch(wo, ns, ng, reflect, cur, n_cur);
  }

  // Probability of the fluorescent lobe against the elastic rest (heuristic: its albedo
  // against the base albedo), and of diffuse transmission against the BRDF.
  double fluorescent_probability() const {
    return std::clamp(fluor.albedo / (fluor.albedo + mean3(base_color())), kMinLobeProbability, kMaxLobeProbability);
  }
  double transmit_probability() const {
    const double at = mean3(diffuse_t.rgb);
    return std::clamp(at / (at + brdf.albedo_estimate()), kMinLobeProbability, kMaxLobeProbability);
  }

 private:
  bool sample_elastic(const glm::dvec3& wo, const Frame& frame, const glm::dvec3& ng, const VertexSampler& u,
                      ScatterSample& s) const;
  ScatterSample sample_rough(const glm::dvec3& wo, const Frame& frame, const glm::dvec3& ng, const VertexSampler& u,
                             int cur, double n_cur) const;
};

// The hot paths of eval / sample, inline for the integrator's loop.

inline glm::dvec3 SurfaceBsdf::eval(const glm::dvec3& wo, const glm::dvec3& wi, bool through, int cur, double n_cur,
                                    int& cur_after) const {
  const glm::dvec3 rest = through ? diffuse_t.eval(wo, wi) : brdf.eval(wo, wi);
  if (!(rough_t > 0)) return rest;
  if (through && specular.medium >= 0) cur_after = cur != specular.medium ? specular.medium : -1;
  return (1.0 - rough_t) * rest + rough_t * rough_dielectric_eval(rough_lobe(cur, n_cur), wo, wi);
}

inline bool SurfaceBsdf::sample_elastic(const glm::dvec3& wo, const Frame& frame, const glm::dvec3& ng,
                                        const VertexSampler& u, ScatterSample& s) const {
  double pt = 0;  // probability of the diffuse transmission lobe
  if (diffuse_t.active()) {
    pt = transmit_probability();
    if (u.vertex(DimBlock::DiffuseTransmission, dims::kTransmitChoice) < pt) {
      const glm::dvec2 ud = u.bounce_2d(dims::kDir1);
      const BsdfSample bs = diffuse_t.sample(wo, ud.x, ud.y);
      s.wi = frame.to_world(bs.wi);
      if (glm::dot(s.wi, ng) >= 0) return false;
      s.weight = bs.weight / pt;
      s.through = true;
      return true;
    }
  }
  const glm::dvec2 ud = u.bounce_2d(dims::kDir1);
  const BsdfSample bs = brdf.sample(wo, u.bounce(dims::kLobe), ud.x, ud.y);
  if (!bs.valid) return false;
  s.wi = frame.to_world(bs.wi);
  if (glm::dot(s.wi, ng) <= 0) return false;  // shading normal sent it through the surface
  s.weight = pt > 0 ? bs.weight / (1.0 - pt) : bs.weight;
  return true;
}

inline ScatterSample SurfaceBsdf::sample(const glm::dvec3& wo, const Frame& frame, const glm::dvec3& ng,
                                         const VertexSampler& u, int cur, double n_cur, bool fluor_room) const {
  ScatterSample s;
  s.medium_after = cur;
  // The rough lobe with probability rough_t, else the rest: each choice probability equals its
  // mixture weight and cancels in the sample weight.
  if (rough_t > 0 && (rough_t >= 1.0 || u.vertex(DimBlock::Delta, dims::kDeltaChoice) < rough_t))
    return sample_rough(wo, frame, ng, u, cur, n_cur);
  if (fluor.active()) {
    const double pf = fluorescent_probability();
    if (u.vertex(DimBlock::Fluorescence, dims::kFluorChoice) < pf) {
      if (!fluor_room) return s;
      const glm::dvec2 ud = u.bounce_2d(dims::kDir1);
      const BsdfSample bs = fluor.sample(wo, ud.x, ud.y);
      if (!bs.valid) return s;
      s.wi = frame.to_world(bs.wi);
      if (glm::dot(s.wi, ng) <= 0) return s;
      s.weight = glm::dvec3(fluor.albedo / pf);
      s.fluorescent = true;
      s.valid = true;
      return s;
    }
    if (!sample_elastic(wo, frame, ng, u, s)) return s;
    s.weight = s.weight / (1.0 - pf);
    s.valid = true;
    return s;
  }
  s.valid = sample_elastic(wo, frame, ng, u, s);
  return s;
}

}  // namespace tof::render
