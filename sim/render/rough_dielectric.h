// Rough dielectric BSDF (KHR_materials_transmission with roughness > 0): Walter, Marschner, Li,
// Torrance 2007, "Microfacet Models for Refraction through Rough Surfaces" (EGSR), with the GGX
// distribution (their eq. 33), separable Smith masking-shadowing G = G1(wo) G1(wi) (their
// eq. 23, G1 of GGX their eq. 34) and visible-normal sampling (Heitz 2018, sample_ggx_vndf).
//
// Directions are unit vectors in the local frame of the macro-surface (normal +z), both pointing
// away from the surface, on either side. wo is the direction towards the camera-side end of the
// path (renderer: -ray direction), wi the direction towards the light (NEE, sampled). The value
// f includes neither cos(theta_i) nor any choice probability. Derivation and units:
// docs/materials.md, "Rough dielectric".
//
// Two models:
// - solid interface (thin = false): one interface between the medium above (+z, index n_a)
//   and below (-z, index n_b), eta = n_b / n_a. Reflection f_r = F D G / (4 |cos_o| |cos_i|)
//   (Walter eq. 20) about h_r = normalize(wo + wi); refraction through the generalized half
//   vector h_t = -(n_o wo + n_i wi) (Walter eq. 16) with the *basic-radiance* BTDF
//     f~_t(wo, wi) = |wi.h| |wo.h| / (|cos_o| |cos_i|) n_i^2 (1 - F(wo.h)) D(h) G / (n_o wo.h + n_i wi.h)^2,
//   n_o, n_i the indices on the sides of wo and wi. This is Walter's radiance BTDF (eq. 21, with
//   his o = our wo and i = our wi) times (n_i / n_o)^2: the renderer's throughput is basic
//   radiance L / n^2, L~_o = L_o / n_o^2 = int f_t (n_i / n_o)^2 L~_i |cos_i| dwi. Reciprocity
//   (Veach 1997, thesis sec. 5.2: f(i->o) / n_o^2 = f(o->i) / n_i^2) becomes
//     f~(wo, wi) / n_i^2 = f~(wi, wo) / n_o^2
//   (both equal the symmetric kernel of eq. 21 without n_o^2). As alpha -> 0, f~_t integrates
//   to 1 - F, the smooth interface's basic-radiance weight (lobes.h, SpecularLobe).
// - thin-walled sheet (thin = true): the glTF KHR_materials_transmission thin-walled model: a
//   microfacet lobe whose transmitted part is the reflection lobe mirrored through the surface
//   plane (centred on the straight-through direction -wo). Per microfacet h the split is the
//   smooth thin sheet's, R_slab(wo.h) reflected and (1 - R_slab(wo.h)) tint transmitted
//   (thin_slab_reflectance, eta = the sheet's index). No change of medium, no n^2 factor.
//
// Sampling: h from the visible normals of wo (the side of wo taken as "up"), reflect with
// probability F(wo.h) (solid) or R_slab(wo.h) (sheet), else refract (Snell at h) or mirror;
// the sample weight is then G1(wi) (times tint when transmitted), the pdf the visible-normal
// density G1(wo) max(0, wo.h) D(h) / |cos_o| (Heitz 2018 eq. 3) times the lobe probability and
// the Jacobian of Walter eq. 14 (reflection, 1 / (4 |wo.h|)) or eq. 17 (refraction).
#pragma once

#include <glm/glm.hpp>

#include "sim/render/bsdf.h"

namespace tof::render {

// Below this index excess (n - 1) a solid interface is treated as smooth by the renderer: the
// index-matched rough interface is invisible (F = 0, no deviation) and its BTDF tends to a delta.
inline constexpr double kRoughMinIorExcess = 1e-3;

struct RoughDielectric {
  double alpha = 0.25;   // GGX alpha = max(roughness^2, kMinAlpha) (rough_alpha)
  double eta = 1.5;      // solid: n_below / n_above (> 0, != 1); sheet: its index (>= 1)
  bool thin = false;     // thin-walled sheet
  glm::dvec3 tint{1.0};  // transmitted-lobe tint (sheet: base colour; solid: 1)
  // The lobe interface of lobes.h: the free functions below.
  glm::dvec3 eval(const glm::dvec3& wo, const glm::dvec3& wi) const;
  double pdf(const glm::dvec3& wo, const glm::dvec3& wi) const;
  BsdfSample sample(const glm::dvec3& wo, double u_lobe, double u1, double u2) const;
};

// GGX alpha of a perceptual roughness, clamped like the BRDF's (bsdf.h, kMinAlpha).
double rough_alpha(double roughness);

// Smith G1 of GGX, 1 / (1 + Lambda(cos_t)) (Heitz 2014 eq. 43 with eq. 72).
double ggx_g1(double cos_t, double alpha);

// BSDF value f(wo, wi) (rgb, 1/sr): reflection when wo.z and wi.z have the same sign, else
// transmission (basic radiance for solids, see above). 0 for wo.z == 0 or wi.z == 0, for
// back-facing microfacets, and for degenerate half vectors.
glm::dvec3 rough_dielectric_eval(const RoughDielectric& p, const glm::dvec3& wo, const glm::dvec3& wi);

// Solid-angle density with which rough_dielectric_sample draws wi given wo (reflection and
// transmission together on the sphere). Integrates to the probability of a valid sample (< 1:
// reflections below the horizon and refractions above it are invalid).
double rough_dielectric_pdf(const RoughDielectric& p, const glm::dvec3& wo, const glm::dvec3& wi);

// Draws wi: u_lobe for the reflect / transmit choice, u1, u2 for the visible normal (all in
// [0, 1)). weight = f |cos_i| / pdf = G1(wi) (x tint when transmitted), computed in closed form.
BsdfSample rough_dielectric_sample(const RoughDielectric& p, const glm::dvec3& wo, double u_lobe, double u1, double u2);

inline glm::dvec3 RoughDielectric::eval(const glm::dvec3& wo, const glm::dvec3& wi) const {
  return rough_dielectric_eval(*this, wo, wi);
}
inline double RoughDielectric::pdf(const glm::dvec3& wo, const glm::dvec3& wi) const {
  return rough_dielectric_pdf(*this, wo, wi);
}
inline BsdfSample RoughDielectric::sample(const glm::dvec3& wo, double u_lobe, double u1, double u2) const {
  return rough_dielectric_sample(*this, wo, u_lobe, u1, u2);
}

}  // namespace tof::render
