#include "sim/render/bsdf.h"

#include <algorithm>
#include <cmath>

#include "tof/conventions.h"

namespace tof::render {

namespace {

// 1 - F0 of the dielectric (0.96; equal in double to the literal the glTF spec writes).
constexpr double kDielectricF0Rest = 1.0 - kDielectricF0;
static_assert(kDielectricF0Rest == 0.96);
// Floor of cos^2 in Lambda: keeps tan^2 finite for a direction in the surface plane.
constexpr double kMinCos2 = 1e-300;
// Floor of the sampled visible normal's z: keeps it strictly above the surface plane.
constexpr double kMinNormalZ = 1e-12;

double alpha_of(const BsdfParams& p) { return std::max(p.roughness * p.roughness, kMinAlpha); }

double schlick_weight(double cos_vh) {
  const double m = std::clamp(1.0 - cos_vh, 0.0, 1.0);
  const double m2 = m * m;
  return m2 * m2 * m;
}

double mean3(const glm::dvec3& v) { return (v.x + v.y + v.z) / 3.0; }

// Probability of choosing the specular lobe for view direction wo: its Fresnel weight at
// normal-ish incidence against the diffuse lobe's (1 - metallic)(1 - F) base albedo.
// Depends on wo only, so that bsdf_pdf can recompute it.
double spec_probability(const BsdfParams& p, const glm::dvec3& wo) {
  if (p.lambertian) return 0.0;
  const double sw = schlick_weight(wo.z);
  const glm::dvec3 f0 = glm::mix(glm::dvec3(kDielectricF0), p.base_color, p.metallic);
  const double spec = mean3(f0 + (1.0 - f0) * sw);
  const double diff =
      (1.0 - p.metallic) * (1.0 - (kDielectricF0 + kDielectricF0Rest * sw)) * mean3(p.base_color) * p.diffuse_scale;
  if (diff <= 0.0) return 1.0;
  if (spec <= 0.0) return 0.0;
  return std::clamp(spec / (spec + diff), kMinLobeProbability, kMaxLobeProbability);
}

}  // namespace

double ggx_d(double cos_h, double alpha) {
  if (cos_h <= 0.0) return 0.0;
  const double a2 = alpha * alpha;
  const double t = cos_h * cos_h * (a2 - 1.0) + 1.0;
  return a2 / (kPi * t * t);
}

double ggx_lambda(double cos_t, double alpha) {
  // Lambda = (-1 + sqrt(1 + alpha^2 tan^2 theta)) / 2 (Heitz 2014, eq. 72).
  const double c2 = std::max(cos_t * cos_t, kMinCos2);
  const double tan2 = std::max(1.0 - c2, 0.0) / c2;
  return 0.5 * (-1.0 + std::sqrt(1.0 + alpha * alpha * tan2));
}

double ggx_v(double cos_o, double cos_i, double alpha) {
  // glTF spec B.3.2: V = 0.5 / (NdotL sqrt(NdotV^2 (1-a2) + a2) + NdotV sqrt(NdotL^2 (1-a2) + a2))
  const double a2 = alpha * alpha;
  const double gv = cos_i * std::sqrt(cos_o * cos_o * (1.0 - a2) + a2);
  const double gl = cos_o * std::sqrt(cos_i * cos_i * (1.0 - a2) + a2);
  const double s = gv + gl;
  return s > 0.0 ? 0.5 / s : 0.0;
}

glm::dvec3 bsdf_eval(const BsdfParams& p, const glm::dvec3& wo, const glm::dvec3& wi) {
  if (wo.z <= 0.0 || wi.z <= 0.0) return glm::dvec3(0.0);
  if (p.lambertian) return p.diffuse_scale * p.base_color / kPi;
  // glTF spec Appendix B:
  //   dielectric = mix(base/pi, spec, 0.04 + 0.96 (1 - VdotH)^5)
  //   metal      = spec * (base + (1 - base)(1 - VdotH)^5)
  //   f          = mix(dielectric, metal, metallic),  spec = V * D.
  const double alpha = alpha_of(p);
  const glm::dvec3 h = glm::normalize(wo + wi);
  const double vh = std::max(glm::dot(wo, h), 0.0);
  const double sw = schlick_weight(vh);
  const double spec = ggx_v(wo.z, wi.z, alpha) * ggx_d(h.z, alpha);
  const double fd = kDielectricF0 + kDielectricF0Rest * sw;
  const glm::dvec3 dielectric = (1.0 - fd) * p.diffuse_scale * p.base_color / kPi + glm::dvec3(fd * spec);
  const glm::dvec3 metal = spec * (p.base_color + (1.0 - p.base_color) * sw);
  return glm::mix(dielectric, metal, p.metallic);
}

glm::dvec3 sample_cosine_hemisphere(double u1, double u2) {
  const double r = std::sqrt(u1);
  const double phi = kTwoPi * u2;
  return {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1.0 - u1))};
}

double pdf_cosine_hemisphere(const glm::dvec3& w) { return w.z > 0.0 ? w.z / kPi : 0.0; }

glm::dvec3 sample_ggx_vndf(const glm::dvec3& wo, double alpha, double u1, double u2) {
  // Heitz 2018, listing 1: stretch, sample the projected hemisphere, unstretch.
  const glm::dvec3 vh = glm::normalize(glm::dvec3(alpha * wo.x, alpha * wo.y, wo.z));
  const double lensq = vh.x * vh.x + vh.y * vh.y;
  const glm::dvec3 t1 = lensq > 0.0 ? glm::dvec3(-vh.y, vh.x, 0.0) / std::sqrt(lensq) : glm::dvec3(1.0, 0.0, 0.0);
  const glm::dvec3 t2 = glm::cross(vh, t1);
  const double r = std::sqrt(u1);
  const double phi = kTwoPi * u2;
  const double p1 = r * std::cos(phi);
  double p2 = r * std::sin(phi);
  const double s = 0.5 * (1.0 + vh.z);
  p2 = (1.0 - s) * std::sqrt(std::max(0.0, 1.0 - p1 * p1)) + s * p2;
  const glm::dvec3 nh = p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
  return glm::normalize(glm::dvec3(alpha * nh.x, alpha * nh.y, std::max(kMinNormalZ, nh.z)));
}

double pdf_ggx_reflection(const glm::dvec3& wo, const glm::dvec3& wi, double alpha) {
  if (wo.z <= 0.0 || wi.z <= 0.0) return 0.0;
  const glm::dvec3 h = glm::normalize(wo + wi);
  const double g1 = 1.0 / (1.0 + ggx_lambda(wo.z, alpha));
  // D_wo(h) = G1(wo) max(0, wo.h) D(h) / wo.z (Heitz 2018 eq. 3); Jacobian 1 / (4 wo.h).
  return g1 * ggx_d(h.z, alpha) / (4.0 * wo.z);
}

double bsdf_pdf(const BsdfParams& p, const glm::dvec3& wo, const glm::dvec3& wi) {
  if (wo.z <= 0.0 || wi.z <= 0.0) return 0.0;
  const double ps = spec_probability(p, wo);
  double pdf = (1.0 - ps) * pdf_cosine_hemisphere(wi);
  if (ps > 0.0) pdf += ps * pdf_ggx_reflection(wo, wi, alpha_of(p));
  return pdf;
}

BsdfSample bsdf_sample(const BsdfParams& p, const glm::dvec3& wo, double u_lobe, double u1, double u2) {
  BsdfSample s;
  if (wo.z <= 0.0) return s;
  const double ps = spec_probability(p, wo);
  if (u_lobe < ps) {
    const glm::dvec3 h = sample_ggx_vndf(wo, alpha_of(p), u1, u2);
    s.wi = 2.0 * glm::dot(wo, h) * h - wo;
  } else {
    s.wi = sample_cosine_hemisphere(u1, u2);
  }
  if (s.wi.z <= 0.0) return s;
  s.pdf = bsdf_pdf(p, wo, s.wi);
  if (!(s.pdf > 0.0) || !std::isfinite(s.pdf)) return s;
  s.weight = bsdf_eval(p, wo, s.wi) * (s.wi.z / s.pdf);
  s.valid = std::isfinite(s.weight.x) && std::isfinite(s.weight.y) && std::isfinite(s.weight.z);
  return s;
}

double fresnel_dielectric(double cos_i, double eta, double* rs_out, double* rp_out) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const double sin_t2 = (1.0 - cos_i * cos_i) / (eta * eta);
  const double cos_t = std::sqrt(std::max(0.0, 1.0 - sin_t2));
  const double rs0 = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const double rp0 = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  const double rs = cos_i > 0 ? rs0 * rs0 : 1.0, rp = cos_i > 0 ? rp0 * rp0 : 1.0;
  if (rs_out) *rs_out = rs;
  if (rp_out) *rp_out = rp;
  return 0.5 * (rs + rp);
}

double thin_slab_reflectance(double cos_i, double eta) {
  double rs = 0, rp = 0;
  fresnel_dielectric(cos_i, eta, &rs, &rp);
  // R + T^2 R / (1 - R^2) = 2R / (1 + R) per polarization (T = 1 - R, non-absorbing).
  return 0.5 * (2.0 * rs / (1.0 + rs) + 2.0 * rp / (1.0 + rp));
}

}  // namespace tof::render
