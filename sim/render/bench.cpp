#include "sim/render/bench.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <complex>
#include <limits>

#include "sim/render/embree_scene.h"
#include "sim/render/render_detail.h"
#include "sim/render/rng.h"
#include "tof/conventions.h"

namespace tof::render {

BenchResult bench_render(const scene::Scene& scene, const scene::Camera& camera, const scene::Emitter& emitter,
                         const RenderSettings& settings) {
  validate(settings);
  const EmbreeScene embree(scene);
  BenchResult b;
  const RenderResult r = render_with(scene, embree, camera, emitter, settings, {});
  b.render = r.stats;
  const std::uint64_t n_closest = r.stats.camera_rays + r.stats.extension_rays;
  const std::uint64_t n_shadow = r.stats.shadow_rays;
  b.embree_rays = n_closest + n_shadow;

  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  for (const scene::Mesh& m : scene.meshes)
    for (const glm::vec3& p : m.positions) {
      lo = glm::min(lo, glm::dvec3(p));
      hi = glm::max(hi, glm::dvec3(p));
    }
  if (lo.x > hi.x) lo = hi = glm::dvec3(0.0);
  const double diag = glm::length(hi - lo);

  // One ray of the pure loop: i < n_closest -> closest hit, else occlusion.
  auto cast = [&](std::uint64_t i) -> std::uint64_t {
    const SampleStream rng(settings.seed ^ 0xb5ad4eceda1ce2a9ULL, i, 0);
    const glm::dvec3 o = lo + (hi - lo) * glm::dvec3(rng.get(0), rng.get(1), rng.get(2));
    const double z = 1.0 - 2.0 * rng.get(3), phi = kTwoPi * rng.get(4);
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    const glm::vec3 d(s * std::cos(phi), s * std::sin(phi), z);
    if (i < n_closest) return embree.intersect(glm::vec3(o), d).valid() ? 1 : 0;
    return embree.occluded(glm::vec3(o), d, static_cast<float>(diag * rng.get(5))) ? 1 : 0;
  };
  const auto t0 = std::chrono::steady_clock::now();
  tbb::task_arena arena(settings.threads > 0 ? settings.threads : tbb::task_arena::automatic);
  volatile std::uint64_t hits = arena.execute([&] {
    return tbb::parallel_reduce(
        tbb::blocked_range<std::uint64_t>(0, b.embree_rays, 4096), std::uint64_t{0},
        [&](const tbb::blocked_range<std::uint64_t>& rg, std::uint64_t acc) {
          for (std::uint64_t i = rg.begin(); i != rg.end(); ++i) acc += cast(i);
          return acc;
        },
        [](std::uint64_t a, std::uint64_t c) { return a + c; });
  });
  (void)hits;
  b.embree_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const double rays = static_cast<double>(b.embree_rays);
  if (r.stats.seconds > 0) {
    b.samples_per_second = static_cast<double>(r.stats.samples) / r.stats.seconds;
    b.render_rays_per_second = rays / r.stats.seconds;
  }
  if (b.embree_seconds > 0) b.embree_rays_per_second = rays / b.embree_seconds;
  if (b.embree_rays_per_second > 0) b.ratio = b.render_rays_per_second / b.embree_rays_per_second;
  return b;
}

namespace {

// Relative variance of one channel from two renders a, b of it (NoiseEstimate).
double relative_variance(const float* a, const float* b, std::size_t n) {
  double d2 = 0, mean = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = static_cast<double>(a[i]) - b[i];
    d2 += 0.5 * d * d;
    mean += 0.5 * (static_cast<double>(a[i]) + b[i]);
  }
  mean /= static_cast<double>(n);
  return mean > 0 ? d2 / static_cast<double>(n) / (mean * mean) : 0;
}

NoiseEstimate noise_of(const scene::Scene& scene, const EmbreeScene& embree, const scene::Camera& camera,
                       const scene::Emitter& emitter, RenderSettings s) {
  s.steady = true;
  s.transient.enabled = false;
  s.path_classes = false;
  const RenderResult a = render_with(scene, embree, camera, emitter, s, {});
  ++s.seed;
  const RenderResult b = render_with(scene, embree, camera, emitter, s, {});
  const std::size_t n = static_cast<std::size_t>(a.width) * a.height;
  NoiseEstimate e;
  e.seconds = 0.5 * (a.stats.seconds + b.stats.seconds);
  e.total = relative_variance(a.steady.data(), b.steady.data(), n);
  e.direct = relative_variance(a.steady.data() + n, b.steady.data() + n, n);
  e.inter = relative_variance(a.steady.data() + 2 * n, b.steady.data() + 2 * n, n);
  const std::size_t F = a.frequencies_hz.size();
  if (F > 0) {
    std::size_t hi = 0;
    for (std::size_t f = 1; f < F; ++f)
      if (a.frequencies_hz[f] > a.frequencies_hz[hi]) hi = f;
    double d2 = 0, m2 = 0;
    for (std::size_t p = 0; p < n; ++p) {
      const std::complex<double> za(a.phasors[hi * n + p]), zb(b.phasors[hi * n + p]);
      d2 += 0.5 * std::norm(za - zb);
      m2 += std::norm(0.5 * (za + zb));
    }
    e.phasor_high = m2 > 0 ? d2 / m2 : 0;
  }
  return e;
}

double result_bytes(const RenderResult& r) {
  return static_cast<double>(r.phasors.size() * sizeof(std::complex<float>) + r.steady.size() * sizeof(float) +
                             r.transient.offsets.size() * 8 + r.transient.bin.size() * 4 +
                             r.transient.values.size() * 4);
}

}  // namespace

SamplerTransientBench bench_sampler_transient(const scene::Scene& scene, const scene::Camera& camera,
                                              const scene::Emitter& emitter, const RenderSettings& settings) {
  validate(settings);
  const EmbreeScene embree(scene);
  SamplerTransientBench b;
  RenderSettings s = settings;
  s.sampler = RenderSampler::Sobol;
  b.sobol = noise_of(scene, embree, camera, emitter, s);
  s.sampler = RenderSampler::Independent;
  b.independent = noise_of(scene, embree, camera, emitter, s);
  if (b.sobol.efficiency() > 0 && b.independent.efficiency() > 0)
    b.variance_time_ratio = b.sobol.efficiency() / b.independent.efficiency();

  s = settings;
  s.transient.enabled = false;
  const RenderResult ph = render_with(scene, embree, camera, emitter, s, {});
  s.transient.enabled = true;
  const RenderResult tr = render_with(scene, embree, camera, emitter, s, {});
  b.phasor_seconds = ph.stats.seconds;
  b.transient_seconds = tr.stats.seconds;
  if (b.phasor_seconds > 0) b.transient_time_ratio = b.transient_seconds / b.phasor_seconds;
  b.phasor_bytes = result_bytes(ph);
  b.transient_bytes = result_bytes(tr);
  if (b.phasor_bytes > 0) b.transient_memory_ratio = b.transient_bytes / b.phasor_bytes;
  b.transient_entries = tr.transient.nnz();
  b.transient_bins = tr.axis.bins;
  return b;
}

}  // namespace tof::render
