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

// Noise of one render, estimated from two renders with seeds s and s + 1 (independent
// randomisations for either sampler): per pixel var = (a - b)^2 / 2, averaged over the pixels,
// divided by the squared image mean (relative variance).
struct NoiseEstimate {
  double seconds = 0;      // mean wall time of the two renders
  double total = 0;        // relative variance of the steady total
  double direct = 0;       // ... of the direct channel (one scattering event)
  double inter = 0;        // ... of inter_reflection (two or more)
  double phasor_high = 0;  // ... of the total's phasor at the highest frequency (|dz|^2 / 2 over mean |z|^2)
  double efficiency() const { return total > 0 && seconds > 0 ? 1.0 / (total * seconds) : 0; }
};

// The sampler and histogram measurements of `tof bench render`, each a ratio within one run:
// the Sobol sampler against independent samples (variance x time of the steady total), and the
// render with the sparse time histogram against the same render without it.
struct SamplerTransientBench {
  NoiseEstimate sobol, independent;
  double variance_time_ratio = 0;  // (var x time) independent / (var x time) sobol
  double phasor_seconds = 0, transient_seconds = 0;
  double transient_time_ratio = 0;               // transient_seconds / phasor_seconds
  double phasor_bytes = 0, transient_bytes = 0;  // result arrays without / with the histogram
  double transient_memory_ratio = 0;             // (phasor + transient bytes) / phasor bytes
  std::uint64_t transient_entries = 0;           // (pixel, bin) entries that hold light
  int transient_bins = 0;
};

// Runs the renders above with `settings` (seed, threads, spp as given; the histogram's axis
// its own or the default). Throws like render().
SamplerTransientBench bench_sampler_transient(const scene::Scene& scene, const scene::Camera& camera,
                                              const scene::Emitter& emitter, const RenderSettings& settings);

}  // namespace tof::render
