// Reflection models: the glTF 2.0 metallic-roughness BRDF (glTF spec, Appendix B) and a
// pure Lambertian model for validation. All directions are unit vectors in the local
// shading frame (normal = +z) and point away from the surface; f excludes the cosine.
#pragma once

#include <glm/glm.hpp>

namespace tof::render {

// Resolved material at a surface point (textures already applied).
struct BsdfParams {
  glm::dvec3 base_color{1.0};
  double metallic = 1.0;
  double roughness = 1.0;   // perceptual; GGX alpha = max(roughness^2, kMinAlpha)
  bool lambertian = false;  // f = base_color / pi, no specular lobe
  // Scale of the diffuse (base colour) term: 1 - diffuseTransmissionFactor of
  // KHR_materials_diffuse_transmission (the transmitted share is a separate lobe, lobes.h DiffuseTransmissionLobe).
  double diffuse_scale = 1.0;
};

inline constexpr double kMinAlpha = 1e-3;  // near-mirror surfaces are clamped to this alpha
// Normal-incidence reflectance of the glTF dielectric (index 1.5: ((1.5 - 1) / (1.5 + 1))^2).
inline constexpr double kDielectricF0 = 0.04;
// Bounds of the probability of choosing one of two sampled lobes: a lobe the heuristic deems
// negligible still gets 10 % of the samples (its true share may be larger at some angles), so
// that the one-sample estimator's weight 1 / p stays below 10.
inline constexpr double kMinLobeProbability = 0.1;
inline constexpr double kMaxLobeProbability = 0.9;

// GGX / Trowbridge-Reitz normal distribution D(h) (glTF spec B.3.2), alpha = roughness^2.
double ggx_d(double cos_h, double alpha);
// Smith Lambda of GGX for a direction with cosine cos_t to the normal.
double ggx_lambda(double cos_t, double alpha);
// Height-correlated Smith visibility V = G2 / (4 |n.l| |n.v|) (glTF spec B.3.2).
double ggx_v(double cos_o, double cos_i, double alpha);

// BRDF value f(wo, wi) (rgb, 1/sr); zero when either direction is below the surface.
glm::dvec3 bsdf_eval(const BsdfParams& p, const glm::dvec3& wo, const glm::dvec3& wi);

// Density (solid angle) with which bsdf_sample draws wi given wo.
double bsdf_pdf(const BsdfParams& p, const glm::dvec3& wo, const glm::dvec3& wi);

struct BsdfSample {
  glm::dvec3 wi{0.0};
  glm::dvec3 weight{0.0};  // f(wo, wi) cos(theta_i) / pdf(wi)
  double pdf = 0;
  bool valid = false;
};

// Draws wi: chooses the specular lobe (GGX visible-normal sampling, Heitz 2018) or the
// diffuse lobe (cosine hemisphere) with a probability from the Fresnel-weighted lobe
// albedos, and returns the one-sample estimator weight with the combined pdf of both lobes.
// u_lobe, u1, u2 uniform in [0, 1).
BsdfSample bsdf_sample(const BsdfParams& p, const glm::dvec3& wo, double u_lobe, double u1, double u2);

// Fresnel reflectance of a smooth dielectric interface for light arriving from the medium of
// index 1 onto index eta (>= 1) with cosine cos_i in [0, 1] to the normal (Born & Wolf sec. 1.5.2):
// rs = ((cos_i - eta cos_t) / (cos_i + eta cos_t))^2, rp = ((eta cos_i - cos_t) / (eta cos_i +
// cos_t))^2, cos_t from Snell's law. Returns the unpolarized mean (rs + rp) / 2. Also valid for
// eta < 1 (leaving a denser medium): 1 beyond the critical angle (total internal reflection).
double fresnel_dielectric(double cos_i, double eta, double* rs = nullptr, double* rp = nullptr);

// Total reflectance of a non-absorbing thin slab (two parallel interfaces, incoherent multiple
// reflections, zero thickness): per polarization R_slab = R + T^2 R / (1 - R^2) = 2R / (1 + R)
// with T = 1 - R, averaged over s and p. Transmittance = 1 - R_slab (docs/rendering.md).
double thin_slab_reflectance(double cos_i, double eta);

// Sampling triplets.
glm::dvec3 sample_cosine_hemisphere(double u1, double u2);
double pdf_cosine_hemisphere(const glm::dvec3& w);
// GGX visible normal h for the view direction wo (wo.z > 0), Heitz 2018 "Sampling the GGX
// Distribution of Visible Normals", isotropic alpha.
glm::dvec3 sample_ggx_vndf(const glm::dvec3& wo, double alpha, double u1, double u2);
// pdf of the reflected direction wi = reflect(-wo, h) with h ~ VNDF: G1(wo) D(h) / (4 cos_o).
double pdf_ggx_reflection(const glm::dvec3& wo, const glm::dvec3& wi, double alpha);

}  // namespace tof::render
