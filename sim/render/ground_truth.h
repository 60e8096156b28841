// Module-internal: the per-pixel ground truth of the ray through the pixel centre (render.h,
// GroundTruth): first-hit geometry and the discrete returns of its deterministic delta tree.
// Apart from the integrator: it only queries it (surfaces, NEE, delta branches).
#pragma once

#include <cstddef>
#include <vector>

#include "sim/render/integrator.h"

namespace tof::render {

// One discrete return: range L/2 (m) and amplitude.
struct Return {
  double range = 0, amp = 0;
};

// Deterministic delta tree of the ray origin + t dir in medium `cur`: at every vertex the NEE
// value of the non-delta part (as Integrator::trace computes it, with the delta weights of the
// branch instead of sampled choices, elastic BSDF only), then both delta branches (reflection
// and refraction at solids) up to `depth` delta events. Segments inside a medium count n l and
// attenuate by the ballistic (unscattered) transmittance; branches below kMinReturnThroughput
// are dropped.
void returns_tree(const Integrator& integ, const glm::vec3& origin, const glm::dvec3& prev_p, const glm::dvec3& dir,
                  double l_cam, glm::dvec3 beta, int depth, int cur, std::vector<Return>& out, RayCounts& rays);

// Keeps the K largest amplitudes (ties: shorter range first), then sorts them by range.
void keep_strongest_returns(std::vector<Return>& ret, int K);

// Allocates every array of gt for npix pixels and K returns each (misses: 0 and ids -1).
void init_ground_truth(GroundTruth& gt, std::size_t npix, int K);

// Fills pixel `pix` (column x, row y) of gt from the ray through the pixel centre; the camera
// ray is counted in rays.camera, the returns' rays are not counted.
void pixel_ground_truth(const Integrator& integ, int x, int y, std::size_t pix, int return_depth, GroundTruth& gt,
                        RayCounts& rays);

}  // namespace tof::render
