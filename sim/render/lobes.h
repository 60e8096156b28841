// Module-internal: the BSDF lobes of a surface, one type per material feature, each with
// eval / pdf / sample in the local shading frame (normal +z, directions unit and pointing away
// from the surface; f excludes the cosine; a sample's weight is f |cos| / pdf). The interface
// follows pbrt-v4's BxDF and Mitsuba 3's BSDF. The lobes (docs/materials.md):
//   MetallicRoughnessLobe   glTF metallic-roughness BRDF, diffuse + GGX (bsdf.h)
//   DiffuseTransmissionLobe KHR_materials_diffuse_transmission, Lambertian to the back side
//   FluorescentLobe         TOF_materials_fluorescence, Lambertian re-emission (fluorescence.h)
//   RoughDielectric         rough transmission sheet or interface (rough_dielectric.h)
//   SpecularLobe            smooth (delta) mirror, thin sheet or solid interface (here)
// SurfaceBsdf (surface_bsdf.h) composes them.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

#include "sim/render/bsdf.h"
#include "tof/conventions.h"

namespace tof::render {

inline double mean3(const glm::dvec3& v) { return (v.x + v.y + v.z) / 3.0; }

// Orthonormal basis around n (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
struct Frame {
  glm::dvec3 t, b, n;
  explicit Frame(const glm::dvec3& nn) : n(nn) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double bb = n.x * n.y * a;
    t = {1.0 + sign * n.x * n.x * a, sign * bb, -sign * n.x};
    b = {bb, sign + n.y * n.y * a, -n.y};
  }
  glm::dvec3 to_local(const glm::dvec3& v) const { return {dot(v, t), dot(v, b), dot(v, n)}; }
  glm::dvec3 to_world(const glm::dvec3& v) const { return v.x * t + v.y * b + v.z * n; }
};

// The glTF metallic-roughness BRDF (or the Lambertian validation model), bsdf.h.
struct MetallicRoughnessLobe {
  BsdfParams p;
  glm::dvec3 eval(const glm::dvec3& wo, const glm::dvec3& wi) const { return bsdf_eval(p, wo, wi); }
  double pdf(const glm::dvec3& wo, const glm::dvec3& wi) const { return bsdf_pdf(p, wo, wi); }
  BsdfSample sample(const glm::dvec3& wo, double u_lobe, double u1, double u2) const {
    return bsdf_sample(p, wo, u_lobe, u1, u2);
  }
  // Heuristic albedo of the reflection for the reflect / transmit choice of a translucent
  // surface: diffuse albedo + metallic + the dielectric F0 (docs/materials.md).
  double albedo_estimate() const {
    return (1.0 - p.metallic) * p.diffuse_scale * mean3(p.base_color) + p.metallic + kDielectricF0;
  }
};

// Lambertian diffuse transmission f_t = rgb / pi from the front (wo.z > 0) to the back side
// (wi.z < 0); the reflected diffuse share is scaled by 1 - factor in the BRDF (BsdfParams::
// diffuse_scale). Not reciprocal in the sides by construction, symmetric in wo <-> -wi.
struct DiffuseTransmissionLobe {
  glm::dvec3 rgb{0.0};  // dt (1 - metallic) colour
  bool active() const { return mean3(rgb) > 0; }
  glm::dvec3 eval(const glm::dvec3& wo, const glm::dvec3& wi) const { return wi.z < 0 ? rgb / kPi : glm::dvec3(0.0); }
  double pdf(const glm::dvec3& wo, const glm::dvec3& wi) const { return wi.z < 0 ? -wi.z / kPi : 0.0; }
  // Cosine-weighted on the back hemisphere: weight f |cos| / pdf = rgb.
  BsdfSample sample(const glm::dvec3& wo, double u1, double u2) const;
};

// Refracted direction of wo (pointing away, on the side of unit n) into the medium of relative
// index eta = n_transmitted / n_incident (Snell's law); false under total internal reflection.
bool refract(const glm::dvec3& wo, const glm::dvec3& n, double eta, glm::dvec3& wt);

// One branch of a smooth (delta) lobe: the direction and rgb weight of the reflected or
// transmitted direction, not divided by any choice probability.
struct DeltaBranch {
  glm::dvec3 wi{0.0};
  glm::dvec3 weight{0.0};
  bool through = false;
  int medium_after = -1;  // medium the branch travels in
};

// Smooth delta part of a surface (world space: the lobe is a pair of Dirac directions about the
// shading normal, sampled after the orientation of the normals to wo). Mirror: F = base +
// (1 - base)(1 - cos)^5 (glTF metal Fresnel); thin sheet: R_slab and (1 - R_slab) base
// (thin_slab_reflectance); solid interface: exact dielectric F and 1 - F (fresnel_dielectric,
// relative index n2 / n1), refracted by Snell's law. Throughput is basic radiance L / n^2, so
// refraction carries no n^2 factor (it cancels between entering and leaving a solid).
struct SpecularLobe {
  enum class Kind { None, Mirror, ThinSheet, Interface };
  Kind kind = Kind::None;
  double weight = 0;     // probability of the delta part (mirror 1, else transmission factor)
  double ior = 1.5;      // sheet index, or the solid's interior index
  int medium = -1;       // Interface: index of the interior medium
  glm::dvec3 base{1.0};  // mirror F0, sheet tint

  bool reflects_only() const { return kind == Kind::Mirror; }
  // Share a shadow ray passes through (sheet or interface; a mirror blocks it).
  double shadow_weight() const { return kind == Kind::Mirror ? 0.0 : weight; }
  // The index on the far side of an interface seen from medium `cur`.
  double other_ior(int cur) const { return cur != medium ? ior : 1.0; }
  // Reflectance of the reflect / transmit choice (not used for a mirror); `n_cur` = index of
  // medium `cur` on the side of wo.
  double reflectance(double cos_o, int cur, double n_cur) const;
  // The reflected (reflect = true) or transmitted branch for wo (world), oriented normals.
  DeltaBranch branch(const glm::dvec3& wo, const glm::dvec3& ns, const glm::dvec3& ng, bool reflect, int cur,
                     double n_cur) const;
  // Transmittance of a straight shadow ray crossing with cosine cos_i (refraction ignored,
  // docs/rendering.md "NEE through solids"); an Interface updates `cur` to the far side.
  glm::dvec3 straight_transmittance(double cos_i, int& cur, double n_cur) const;
};

}  // namespace tof::render
