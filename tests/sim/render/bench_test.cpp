// bench_render is a measurement; this only checks its bookkeeping (no speed thresholds).
#include <gtest/gtest.h>

#include "sim/render/bench.h"
#include "test_scenes.h"

namespace tof::render {
namespace {

// The pure Embree loop casts exactly the render's ray count (bench.h contract), and the
// derived rates are consistent with the counts and times.
// A back wall and a floor (inter-reflection between them) seen by a camera above the floor.
scene::Scene corner_scene() {
  scene::Scene s;
  const int m = test::add_material(s, glm::vec3(0.7f), 0.0f, 1.0f);
  test::add_quad(s, {-2, -2, -2}, {4, 0, 0}, {0, 4, 0}, m);
  test::add_quad(s, {-2, -2, 0}, {4, 0, 0}, {0, 0, -2}, m);
  return s;
}

RenderSettings small_settings(int w, int h, int spp) {
  RenderSettings st;
  st.width = w;
  st.height = h;
  st.spp = spp;
  st.threads = 2;
  return st;
}

TEST(Bench, SameRayCountAndConsistentRates) {
  const scene::Scene s = corner_scene();
  const scene::Camera cam = test::look_at({0, 0.5, 0.5}, {0, 0, -2}, 1.0);
  const BenchResult b = bench_render(s, cam, make_camera_emitter(cam, {}), small_settings(16, 16, 4));
  EXPECT_EQ(b.embree_rays, b.render.camera_rays + b.render.extension_rays + b.render.shadow_rays);
  EXPECT_EQ(b.render.samples, 16u * 16u * 4u);
  EXPECT_GT(b.render.extension_rays, 0u);
  ASSERT_GT(b.render.seconds, 0.0);
  ASSERT_GT(b.embree_seconds, 0.0);
  EXPECT_DOUBLE_EQ(b.samples_per_second, b.render.samples / b.render.seconds);
  EXPECT_DOUBLE_EQ(b.ratio, b.render_rays_per_second / b.embree_rays_per_second);
}

// bench_sampler_transient's bookkeeping: the ratios are the documented quotients of the fields,
// each sampler's noise is seen (two seeds differ), and the histogram run kept entries. No speed
// threshold.
TEST(Bench, SamplerAndTransientRatiosAreTheirQuotients) {
  const scene::Scene s = corner_scene();
  const scene::Camera cam = test::look_at({0, 0.5, 0.5}, {0, 0, -2}, 1.0);
  RenderSettings st = small_settings(12, 10, 8);
  st.frequencies_hz = {20e6, 100e6};
  const SamplerTransientBench b = bench_sampler_transient(s, cam, make_camera_emitter(cam, {}), st);
  for (const NoiseEstimate* e : {&b.sobol, &b.independent}) {
    EXPECT_GT(e->total, 0.0);
    EXPECT_GT(e->inter, 0.0);  // the floor lights the wall: inter-reflection is there
    EXPECT_GT(e->phasor_high, 0.0);
    EXPECT_GT(e->seconds, 0.0);
  }
  EXPECT_DOUBLE_EQ(b.variance_time_ratio, b.sobol.efficiency() / b.independent.efficiency());
  EXPECT_DOUBLE_EQ(b.transient_time_ratio, b.transient_seconds / b.phasor_seconds);
  EXPECT_DOUBLE_EQ(b.transient_memory_ratio, b.transient_bytes / b.phasor_bytes);
  EXPECT_GT(b.transient_entries, 0u);
  EXPECT_LE(b.transient_entries, static_cast<std::uint64_t>(12 * 10) * b.transient_bins);
}

}  // namespace
}  // namespace tof::render
