// bench_render is a measurement; this only checks its bookkeeping (no speed thresholds).
#include <gtest/gtest.h>

#include "sim/render/bench.h"
#include "test_scenes.h"

namespace tof::render {
namespace {

// The pure Embree loop casts exactly the render's ray count (bench.h contract), and the
// derived rates are consistent with the counts and times.
TEST(Bench, SameRayCountAndConsistentRates) {
  scene::Scene s;
  const int m = test::add_material(s, glm::vec3(0.7f), 0.0f, 1.0f);
  test::add_quad(s, {-2, -2, -2}, {4, 0, 0}, {0, 4, 0}, m);
  test::add_quad(s, {-2, -2, 0}, {4, 0, 0}, {0, 0, -2}, m);
  const scene::Camera cam = test::look_at({0, 0.5, 0.5}, {0, 0, -2}, 1.0);
  RenderSettings st;
  st.width = 16;
  st.height = 16;
  st.spp = 4;
  st.threads = 2;
  const BenchResult b = bench_render(s, cam, make_camera_emitter(cam, {}), st);
  EXPECT_EQ(b.embree_rays, b.render.camera_rays + b.render.extension_rays + b.render.shadow_rays);
  EXPECT_EQ(b.render.samples, 16u * 16u * 4u);
  EXPECT_GT(b.render.extension_rays, 0u);
  ASSERT_GT(b.render.seconds, 0.0);
  ASSERT_GT(b.embree_seconds, 0.0);
  EXPECT_DOUBLE_EQ(b.samples_per_second, b.render.samples / b.render.seconds);
  EXPECT_DOUBLE_EQ(b.ratio, b.render_rays_per_second / b.embree_rays_per_second);
}

}  // namespace
}  // namespace tof::render
