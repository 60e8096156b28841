#include "sim/render/lobes.h"

#include <algorithm>

namespace tof::render {

BsdfSample DiffuseTransmissionLobe::sample(const glm::dvec3& wo, double u1, double u2) const {
  BsdfSample s;
  s.wi = sample_cosine_hemisphere(u1, u2);
  s.wi.z = -s.wi.z;
  s.pdf = pdf(wo, s.wi);
  s.weight = rgb;  // (rgb / pi) |cos| / (|cos| / pi)
  s.valid = true;
  return s;
}

bool refract(const glm::dvec3& wo, const glm::dvec3& n, double eta, glm::dvec3& wt) {
  const double ci = glm::dot(wo, n);
  const double s2 = (1.0 - ci * ci) / (eta * eta);
  if (s2 >= 1.0) return false;
  const double ct = std::sqrt(1.0 - s2);
  wt = glm::normalize(-wo / eta + (ci / eta - ct) * n);
  return true;
}

double SpecularLobe::reflectance(double cos_o, int cur, double n_cur) const {
  if (kind == Kind::Interface) return fresnel_dielectric(cos_o, other_ior(cur) / n_cur);
  return thin_slab_reflectance(cos_o, ior);
}

DeltaBranch SpecularLobe::branch(const glm::dvec3& wo, const glm::dvec3& ns, const glm::dvec3& ng, bool reflect,
                                 int cur, double n_cur) const {
  DeltaBranch b;
  b.medium_after = cur;
  const double cos_o = glm::dot(wo, ns);
  if (!reflect) {
    b.through = true;
    if (kind == Kind::Interface) {
      const double n2 = other_ior(cur);
      if (!refract(wo, ns, n2 / n_cur, b.wi)) return b;  // total internal reflection
      if (glm::dot(b.wi, ng) >= 0) return b;
      b.weight = glm::dvec3(1.0 - fresnel_dielectric(cos_o, n2 / n_cur));
      b.medium_after = cur != medium ? medium : -1;
      return b;
    }
    b.wi = -wo;
    b.weight = (1.0 - thin_slab_reflectance(cos_o, ior)) * base;
    return b;
  }
  b.wi = 2.0 * cos_o * ns - wo;
  if (glm::dot(b.wi, ng) <= 0) return b;  // shading normal sent it through: no branch
  if (kind == Kind::Mirror) {
    const double m = std::pow(1.0 - std::clamp(cos_o, 0.0, 1.0), 5.0);
    b.weight = base + (glm::dvec3(1.0) - base) * m;
  } else {
    b.weight = glm::dvec3(reflectance(cos_o, cur, n_cur));
  }
  return b;
}

glm::dvec3 SpecularLobe::straight_transmittance(double cos_i, int& cur, double n_cur) const {
  if (kind == Kind::ThinSheet) return weight * (1.0 - thin_slab_reflectance(cos_i, ior)) * base;
  const bool entering = cur != medium;
  const double n2 = entering ? ior : 1.0;
  cur = entering ? medium : -1;
  return glm::dvec3(weight * (1.0 - fresnel_dielectric(cos_i, n2 / n_cur)));
}

}  // namespace tof::render
