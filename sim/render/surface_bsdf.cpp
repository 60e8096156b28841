#include "sim/render/surface_bsdf.h"

#include <algorithm>

namespace tof::render {

RoughDielectric SurfaceBsdf::rough_lobe(int cur, double n_cur) const {
  RoughDielectric r = rough;
  if (!r.thin) r.eta = specular.other_ior(cur) / n_cur;
  return r;
}

// The uniform of the rough lobe's reflect / transmit choice is the vertex's (unused) delta
// reflect dimension, so that as roughness -> 0 the choices match the smooth surface's.
ScatterSample SurfaceBsdf::sample_rough(const glm::dvec3& wo, const Frame& frame, const glm::dvec3& ng,
                                        const VertexSampler& u, int cur, double n_cur) const {
  ScatterSample s;
  s.medium_after = cur;
  const glm::dvec2 ud = u.bounce_2d(dims::kDir1);
  const BsdfSample bs =
      rough_dielectric_sample(rough_lobe(cur, n_cur), wo, u.vertex(DimBlock::Delta, dims::kReflect), ud.x, ud.y);
  if (!bs.valid) return s;
  s.wi = frame.to_world(bs.wi);
  s.through = bs.wi.z < 0;
  if ((glm::dot(s.wi, ng) < 0) != s.through) return s;  // shading normal disagrees: no path
  s.weight = bs.weight;
  if (s.through && specular.medium >= 0) s.medium_after = cur != specular.medium ? specular.medium : -1;
  s.valid = true;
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

DeltaBranch SurfaceBsdf::sample_delta(const glm::dvec3& wo, const glm::dvec3& ns, const glm::dvec3& ng,
                                      const VertexSampler& u, int cur, double n_cur) const {
  if (specular.reflects_only()) return specular.branch(wo, ns, ng, true, cur, n_cur);
  const double R = specular.reflectance(glm::dot(wo, ns), cur, n_cur);
  const bool refl = u.vertex(DimBlock::Delta, dims::kReflect) < R;
  DeltaBranch b = specular.branch(wo, ns, ng, refl, cur, n_cur);
  b.weight /= refl ? R : 1.0 - R;
  return b;
}

}  // namespace tof::render
