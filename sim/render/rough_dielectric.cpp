#include "sim/render/rough_dielectric.h"

#include <algorithm>
#include <cmath>

namespace tof::render {

namespace {

// Length below which a generalized half vector is degenerate (wo and wi nearly collinear with
// the index ratio making them cancel): no refraction pair.
constexpr double kMinHalfLength = 1e-12;

// The model seen from the side of wo: directions mirrored through the surface plane when
// wo.z < 0 (an isotropic BSDF is invariant under the mirror), and e = n_(other side) / n_(wo
// side) the relative index the interface presents to wo.
struct Canonical {
  glm::dvec3 wo, wi;
  double e = 1;
  bool flipped = false;
};

Canonical canonical(const RoughDielectric& p, const glm::dvec3& wo, const glm::dvec3& wi) {
  Canonical c{wo, wi, p.eta, false};
  if (wo.z < 0) {
    c.wo.z = -wo.z;
    c.wi.z = -wi.z;
    c.e = 1.0 / p.eta;
    c.flipped = true;
  }
  return c;
}

// Reflectance of one microfacet with cosine c = wo.h: exact dielectric Fresnel at relative
// index e (1 under total internal reflection), or the thin slab's R_slab.
double facet_reflectance(const RoughDielectric& p, double c, double e) {
  return p.thin ? thin_slab_reflectance(c, p.eta) : fresnel_dielectric(c, e);
}

// Generalized half vector of a refraction pair (Walter eq. 16 with relative indices n_o = 1,
// n_i = e), oriented to +z; false when degenerate.
bool refraction_half(const glm::dvec3& wo, const glm::dvec3& wi, double e, glm::dvec3& h) {
  h = -(wo + e * wi);
  const double len = glm::length(h);
  if (!(len > kMinHalfLength)) return false;
  h /= len;
  if (h.z < 0) h = -h;
  return true;
}

// Thin-sheet transmission: the mirror image of wi through the surface plane.
glm::dvec3 mirror_z(const glm::dvec3& w) { return {w.x, w.y, -w.z}; }

glm::dvec3 eval_canonical(const RoughDielectric& p, const Canonical& c) {
  const glm::dvec3& wo = c.wo;
  const glm::dvec3& wi = c.wi;
  if (!(wo.z > 0) || wi.z == 0.0) return glm::dvec3(0.0);
  const double g = ggx_g1(wo.z, p.alpha) * ggx_g1(wi.z, p.alpha);  // separable, Walter eq. 23
  if (wi.z > 0 || p.thin) {
    // Reflection (Walter eq. 20) or the sheet's mirrored reflection lobe.
    const glm::dvec3 wr = wi.z > 0 ? wi : mirror_z(wi);
    const glm::dvec3 h = glm::normalize(wo + wr);
    const double oh = glm::dot(wo, h);
    if (!(oh > 0)) return glm::dvec3(0.0);
    const double R = facet_reflectance(p, oh, c.e);
    const double common = ggx_d(h.z, p.alpha) * g / (4.0 * wo.z * std::abs(wi.z));
    if (wi.z > 0) return glm::dvec3(R * common);
    return (1.0 - R) * common * p.tint;
  }
  // Refraction (Walter eq. 21 times e^2, basic radiance; header).
  glm::dvec3 h;
  if (!refraction_half(wo, wi, c.e, h)) return glm::dvec3(0.0);
  const double oh = glm::dot(wo, h), ih = glm::dot(wi, h);
  if (!(oh > 0) || !(ih < 0)) return glm::dvec3(0.0);  // back-facing microfacet (chi+ in G)
  const double F = fresnel_dielectric(oh, c.e);
  const double denom = oh + c.e * ih;
  const double f =
      std::abs(ih) * oh / (wo.z * std::abs(wi.z)) * c.e * c.e * (1.0 - F) * ggx_d(h.z, p.alpha) * g / (denom * denom);
  return f * p.tint;
}

double pdf_canonical(const RoughDielectric& p, const Canonical& c) {
  const glm::dvec3& wo = c.wo;
  const glm::dvec3& wi = c.wi;
  if (!(wo.z > 0) || wi.z == 0.0) return 0.0;
  const double g1o = ggx_g1(wo.z, p.alpha);
  if (wi.z > 0 || p.thin) {
    // Visible-normal density G1 (wo.h) D / cos_o times the reflection Jacobian 1 / (4 wo.h)
    // (Walter eq. 14; the mirror through the plane preserves solid angle).
    const glm::dvec3 wr = wi.z > 0 ? wi : mirror_z(wi);
    const glm::dvec3 h = glm::normalize(wo + wr);
    const double oh = glm::dot(wo, h);
    if (!(oh > 0)) return 0.0;
    const double R = facet_reflectance(p, oh, c.e);
    const double base = g1o * ggx_d(h.z, p.alpha) / (4.0 * wo.z);
    return (wi.z > 0 ? R : 1.0 - R) * base;
  }
  glm::dvec3 h;
  if (!refraction_half(wo, wi, c.e, h)) return 0.0;
  const double oh = glm::dot(wo, h), ih = glm::dot(wi, h);
  if (!(oh > 0) || !(ih < 0)) return 0.0;
  const double F = fresnel_dielectric(oh, c.e);
  const double denom = oh + c.e * ih;
  // Refraction Jacobian |dh / dwi| = e^2 |wi.h| / (wo.h + e wi.h)^2 (Walter eq. 17).
  return (1.0 - F) * g1o * oh * ggx_d(h.z, p.alpha) / wo.z * c.e * c.e * std::abs(ih) / (denom * denom);
}

}  // namespace

double rough_alpha(double roughness) { return std::max(roughness * roughness, kMinAlpha); }

double ggx_g1(double cos_t, double alpha) { return 1.0 / (1.0 + ggx_lambda(cos_t, alpha)); }

glm::dvec3 rough_dielectric_eval(const RoughDielectric& p, const glm::dvec3& wo, const glm::dvec3& wi) {
  return eval_canonical(p, canonical(p, wo, wi));
}

double rough_dielectric_pdf(const RoughDielectric& p, const glm::dvec3& wo, const glm::dvec3& wi) {
  return pdf_canonical(p, canonical(p, wo, wi));
}

BsdfSample rough_dielectric_sample(const RoughDielectric& p, const glm::dvec3& wo_in, double u_lobe, double u1,
                                   double u2) {
  BsdfSample s;
  if (wo_in.z == 0.0) return s;
  Canonical c = canonical(p, wo_in, glm::dvec3(0.0));
  const glm::dvec3& wo = c.wo;
  const glm::dvec3 h = sample_ggx_vndf(wo, p.alpha, u1, u2);
  const double oh = glm::dot(wo, h);
  if (!(oh > 0)) return s;
  const double R = facet_reflectance(p, oh, c.e);
  glm::dvec3 wi;
  glm::dvec3 tint(1.0);
  if (u_lobe < R) {
    wi = 2.0 * oh * h - wo;
    if (!(wi.z > 0)) return s;  // reflected below the horizon: invalid
  } else if (p.thin) {
    const glm::dvec3 wr = 2.0 * oh * h - wo;
    if (!(wr.z > 0)) return s;
    wi = mirror_z(wr);
    tint = p.tint;
  } else {
    // Snell's law at the microfacet (relative index e): wi = -wo / e + (oh / e - cos_t) h.
    const double s2 = (1.0 - oh * oh) / (c.e * c.e);
    if (s2 >= 1.0) return s;  // total internal reflection (R = 1 there: not reached)
    wi = glm::normalize(-wo / c.e + (oh / c.e - std::sqrt(1.0 - s2)) * h);
    if (!(wi.z < 0)) return s;  // refracted above the surface: invalid
    tint = p.tint;
  }
  c.wi = wi;
  s.pdf = pdf_canonical(p, c);
  if (!(s.pdf > 0) || !std::isfinite(s.pdf)) return s;
  s.wi = c.flipped ? mirror_z(wi) : wi;
  s.weight = ggx_g1(wi.z, p.alpha) * tint;  // f |cos_i| / pdf (header)
  s.valid = true;
  return s;
}

}  // namespace tof::render
