// Render throughput against raw Embree throughput on the same BVH.
// A measurement, never a test: nothing here asserts a speed.
#pragma once

#include <cstdint>

#include "sim/render/render.h"

namespace tof::render {

struct BenchResult {
  RenderStats render;                 // the render's ray counts and wall time
  double samples_per_second = 0;      // W * H * spp / render seconds
  double render_rays_per_second = 0;  // (camera + extension + shadow rays) / render seconds
  std::uint64_t embree_rays = 0;      // rays of the pure loop (= the render's ray count)
  double embree_seconds = 0;
  double embree_rays_per_second = 0;
  double ratio = 0;  // render_rays_per_second / embree_rays_per_second
};

// Renders once (settings as given, threads included), then casts the same number of rays
// into the same BVH from a pure Embree loop with the same thread count: closest-hit queries
// for the render's camera + extension rays and occlusion queries for its shadow rays, origins
// uniform in the scene bounds and directions uniform on the sphere (deterministic from
// settings.seed). Wall times from std::chrono::steady_clock. Throws like render().
BenchResult bench_render(const scene::Scene& scene, const scene::Camera& camera, const scene::Emitter& emitter,
                         const RenderSettings& settings);

}  // namespace tof::render
