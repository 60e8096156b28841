#include "sim/render/surface_bsdf.h"

#include <algorithm>

namespace tof::render {

RoughDielectric SurfaceBsdf::rough_lobe(int cur, double n_cur) const {
  RoughDielectric r = rough;
  if (!r.thin) r.eta = specular.other_ior(cur) / n_cur;
  return r;
}

glm::dvec3 SurfaceBsdf::eval(const glm::dvec3& wo, const glm::dvec3& wi, bool through, int cur,
                             double n_cur, int& cur_after) const {
  const glm::dvec3 rest = through ? diffuse_t.eval(wo, wi) : brdf.eval(wo, wi);
  if (!(rough_t > 0)) return rest;
  if (through && specular.medium >= 0) cur_after = cur != specular.medium ? specular.medium : -1;
  return (1.0 - rough_t) * rest + rough_t * rough_dielectric_eval(rough_lobe(cur, n_cur), wo, wi);
}

bool SurfaceBsdf::sample_elastic(const glm::dvec3& wo, const Frame& frame, const glm::dvec3& ng,
                                 const VertexSampler& u, ScatterSample& s) const {
  double pt = 0;  // probability of the diffuse transmission lobe
  if (diffuse_t.active()) {
    pt = transmit_probability();
    if (u.vertex(DimBlock::DiffuseTransmission, dims::kTransmitChoice) < pt) {
      const BsdfSample bs = diffuse_t.sample(wo, u.bounce(dims::kDir1), u.bounce(dims::kDir2));
      s.wi = frame.to_world(bs.wi);
      if (glm::dot(s.wi, ng) >= 0) return false;
      s.weight = bs.weight / pt;
      s.through = true;
      return true;
    }
  }
  const BsdfSample bs =
      brdf.sample(wo, u.bounce(dims::kLobe), u.bounce(dims::kDir1), u.bounce(dims::kDir2));
  if (!bs.valid) return false;
  s.wi = frame.to_world(bs.wi);
  if (glm::dot(s.wi, ng) <= 0) return false;  // shading normal sent it through the surface
  s.weight = pt > 0 ? bs.weight / (1.0 - pt) : bs.weight;
  return true;
}

// The uniform of the rough lobe's reflect / transmit choice is the vertex's (unused) delta
// reflect dimension, so that as roughness -> 0 the choices match the smooth surface's.
ScatterSample SurfaceBsdf::sample_rough(const glm::dvec3& wo, const Frame& frame,
                                        const glm::dvec3& ng, const VertexSampler& u, int cur,
                                        double n_cur) const {
  ScatterSample s;
  s.medium_after = cur;
  const BsdfSample bs =
      rough_dielectric_sample(rough_lobe(cur, n_cur), wo, u.vertex(DimBlock::Delta, dims::kReflect),
                              u.bounce(dims::kDir1), u.bounce(dims::kDir2));
  if (!bs.valid) return s;
  s.wi = frame.to_world(bs.wi);
  s.through = bs.wi.z < 0;
  if ((glm::dot(s.wi, ng) < 0) != s.through) return s;  // shading normal disagrees: no path
  s.weight = bs.weight;
  if (s.through && specular.medium >= 0) s.medium_after = cur != specular.medium ? specular.medium : -1;
  s.valid = true;
  return s;
}

ScatterSample SurfaceBsdf::sample(const glm::dvec3& wo, const Frame& frame, const glm::dvec3& ng,
                                  const VertexSampler& u, int cur, double n_cur,
                                  bool fluor_room) const {
  ScatterSample s;
  s.medium_after = cur;
  if (rough_t > 0) {
    if (rough_t >= 1.0 || u.vertex(DimBlock::Delta, dims::kDeltaChoice) < rough_t)
      return sample_rough(wo, frame, ng, u, cur, n_cur);
    s.rest_scale = 1.0 / (1.0 - rough_t);
  }
  if (fluor.active()) {
    const double pf = fluorescent_probability();
    if (u.vertex(DimBlock::Fluorescence, dims::kFluorChoice) < pf) {
      if (!fluor_room) return s;
      const BsdfSample bs = fluor.sample(wo, u.bounce(dims::kDir1), u.bounce(dims::kDir2));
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

double SurfaceBsdf::pdf(const glm::dvec3& wo, const glm::dvec3& wi, int cur, double n_cur) const {
  const double pt = diffuse_t.active() ? transmit_probability() : 0.0;
  double rest = pt * diffuse_t.pdf(wo, wi) + (1.0 - pt) * brdf.pdf(wo, wi);
  if (fluor.active()) {
    const double pf = fluorescent_probability();
    rest = pf * fluor.pdf(wo, wi) + (1.0 - pf) * rest;
  }
  if (!(rough_t > 0)) return rest;
  const double rt = std::min(rough_t, 1.0);
  return rt * rough_dielectric_pdf(rough_lobe(cur, n_cur), wo, wi) + (1.0 - rt) * rest;
}

DeltaBranch SurfaceBsdf::sample_delta(const glm::dvec3& wo, const glm::dvec3& ns,
                                      const glm::dvec3& ng, const VertexSampler& u, int cur,
                                      double n_cur) const {
  if (specular.reflects_only()) return specular.branch(wo, ns, ng, true, cur, n_cur);
  const double R = specular.reflectance(glm::dot(wo, ns), cur, n_cur);
  const bool refl = u.vertex(DimBlock::Delta, dims::kReflect) < R;
  DeltaBranch b = specular.branch(wo, ns, ng, refl, cur, n_cur);
  b.weight /= refl ? R : 1.0 - R;
  return b;
}

}  // namespace tof::render
