#include "sim/render/ground_truth.h"

#include <algorithm>

namespace tof::render {

void returns_tree(const Integrator& integ, const glm::vec3& origin, const glm::dvec3& prev_p, const glm::dvec3& dir,
                  double l_cam, glm::dvec3 beta, int depth, int cur, std::vector<Return>& out, RayCounts& rays) {
  ++rays.extension;
  const Hit hit = integ.embree().intersect(origin, glm::vec3(dir));
  if (!hit.valid()) return;
  Surface sf = integ.surface(hit);
  const glm::dvec3 wo = -dir;
  const double seg = glm::length(sf.p - prev_p);
  if (cur >= 0) {
    l_cam += integ.medium(cur).ior * seg;
    beta *= integ.medium(cur).transmittance(seg);
    // A branch carrying less than kMinReturnThroughput of the camera ray (the ballistic path
    // through a scattering medium: exp(-sigma_t l)) has no return a solver could find.
    if (std::max({beta.x, beta.y, beta.z}) < kMinReturnThroughput) return;
  } else {
    l_cam += seg;
  }
  orient(sf, wo);
  const Frame frame(sf.ns);
  const glm::vec3 spawn = offset_ray_origin(glm::vec3(sf.p), glm::vec3(sf.ng));
  const double p_delta = integ.features().specular ? sf.bsdf.delta_probability() : 0.0;
  if (p_delta < 1.0) {
    const Nee ne = integ.nee(sf, frame, frame.to_local(wo), spawn, cur, beta, 1.0 - p_delta, rays);
    if (ne.w > 0) out.push_back({0.5 * (l_cam + ne.r), ne.w});
  }
  if (!(p_delta > 0 && depth > 0)) return;
  for (int refl = 1; refl >= 0; --refl) {
    if (sf.bsdf.specular.reflects_only() && !refl) continue;
    const DeltaBranch b = sf.bsdf.delta_branch(wo, sf.ns, sf.ng, refl == 1, cur, integ.medium_ior(cur));
    const glm::dvec3 w = beta * p_delta * b.weight;
    if (!(w.x + w.y + w.z > 0)) continue;
    const glm::vec3 org = b.through ? offset_ray_origin(glm::vec3(sf.p), glm::vec3(-sf.ng)) : spawn;
    returns_tree(integ, org, sf.p, b.wi, l_cam, w, depth - 1, b.medium_after, out, rays);
  }
}

void keep_strongest_returns(std::vector<Return>& ret, int K) {
  std::sort(ret.begin(), ret.end(),
            [](const Return& a, const Return& b) { return a.amp != b.amp ? a.amp > b.amp : a.range < b.range; });
  if (static_cast<int>(ret.size()) > K) ret.resize(K);
  std::sort(ret.begin(), ret.end(),
            [](const Return& a, const Return& b) { return a.range != b.range ? a.range < b.range : a.amp > b.amp; });
}

void init_ground_truth(GroundTruth& gt, std::size_t npix, int K) {
  gt.distance.assign(npix, 0.0f);
  gt.depth.assign(npix, 0.0f);
  gt.range.assign(npix, 0.0f);
  gt.normal.assign(3 * npix, 0.0f);
  gt.base_color.assign(3 * npix, 0.0f);
  gt.object_id.assign(npix, -1);
  gt.material_id.assign(npix, -1);
  gt.max_returns = K;
  gt.returns.assign(npix * K * 2, 0.0f);
  gt.returns_count.assign(npix, 0);
}

void pixel_ground_truth(const Integrator& integ, int x, int y, std::size_t pix, int return_depth, GroundTruth& gt,
                        RayCounts& rays) {
  const glm::dvec3 cam = integ.camera_position();
  const glm::dvec3 dir = integ.camera_dir(x + 0.5, y + 0.5);
  ++rays.camera;
  const Hit h = integ.embree().intersect(glm::vec3(cam), glm::vec3(dir));
  if (h.valid()) {
    const Surface sf = integ.surface(h);
    const glm::dvec3 v = sf.p - cam;
    gt.distance[pix] = static_cast<float>(glm::length(v));
    gt.depth[pix] = static_cast<float>(glm::dot(v, integ.forward()));
    gt.range[pix] = static_cast<float>(0.5 * (glm::length(integ.emitter().position - sf.p) + glm::length(v)));
    glm::dvec3 n = sf.ns;
    if (glm::dot(n, -dir) < 0) n = -n;
    const glm::dvec3 bc = sf.bsdf.base_color();
    for (int c = 0; c < 3; ++c) {
      gt.normal[3 * pix + c] = static_cast<float>(n[c]);
      gt.base_color[3 * pix + c] = static_cast<float>(bc[c]);
    }
    gt.object_id[pix] = sf.object_id;
    gt.material_id[pix] = sf.material_id;
  }
  const int K = gt.max_returns;
  if (K <= 0) return;
  std::vector<Return> ret;
  RayCounts uncounted;  // ground-truth rays are not in RenderStats
  returns_tree(integ, glm::vec3(cam), cam, dir, 0.0, glm::dvec3(1.0), return_depth, -1, ret, uncounted);
  keep_strongest_returns(ret, K);
  for (std::size_t q = 0; q < ret.size(); ++q) {
    gt.returns[(pix * K + q) * 2] = static_cast<float>(ret[q].range);
    gt.returns[(pix * K + q) * 2 + 1] = static_cast<float>(ret[q].amp);
  }
  gt.returns_count[pix] = static_cast<std::uint8_t>(ret.size());
}

}  // namespace tof::render
