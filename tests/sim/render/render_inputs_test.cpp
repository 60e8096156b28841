// The render's entry checks (camera and emitter from the command line, a rig or a dataset
// pose; hand-built media), the Embree wrapper's ray guard, and the intrinsics a render
// reports (docs/conventions.md, camera section; limits in scene.h / docs/scenes.md).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "sim/render/embree_scene.h"
#include "sim/render/render.h"
#include "test_scenes.h"

namespace tof::render {
namespace {

using test::add_material;
using test::add_quad;

scene::Scene wall_scene() {
  scene::Scene s;
  const int m = add_material(s, glm::vec3(0.5f), 0.0f, 1.0f);
  // A wall tilted about the y axis, so that depth varies across the image.
  add_quad(s, {-30, -30, -3}, {60, 0, -20}, {0, 60, 0}, m);
  return s;
}

RenderSettings tiny(int w = 8, int h = 6) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.spp = 1;
  s.max_bounces = 1;
  s.max_returns = 0;
  s.threads = 2;
  return s;
}

// Expects render() to throw std::invalid_argument whose message holds both fragments.
void expect_refused(const scene::Scene& sc, const scene::Camera& cam, const scene::Emitter& em, const std::string& a,
                    const std::string& b) {
  try {
    (void)render(sc, cam, em, tiny());
    ADD_FAILURE() << "rendered; expected an error with '" << a << "'";
  } catch (const std::invalid_argument& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(a), std::string::npos) << w;
    EXPECT_NE(w.find(b), std::string::npos) << w;
  }
}

// Before the checks, a camera or emitter at 1e19 m aborted the process inside Embree.
TEST(RenderInputs, CameraOrEmitterOutOfRangeIsRefused) {
  const scene::Scene sc = wall_scene();
  scene::Camera cam = test::look_at({0, 0, 2}, {0, 0, -1}, 0.8);
  cam.loc = {"command line", ""};
  const scene::Emitter em = make_camera_emitter(cam, {});
  scene::Camera far = test::look_at({1e19, 0, 2}, {1e19, 0, -1}, 0.8);
  far.loc = {"command line", ""};
  expect_refused(sc, far, em, "camera (command line)", "position (1e+19, 0, 2) is outside");
  scene::Emitter em_far = em;
  em_far.position = {0, 18446744073709551616.0, 0};
  expect_refused(sc, cam, em_far, "emitter", "is outside the supported range");
}

TEST(RenderInputs, EmitterIntensityColourAndYfovRanges) {
  const scene::Scene sc = wall_scene();
  scene::Camera cam = test::look_at({0, 0, 2}, {0, 0, -1}, 0.8);
  scene::Emitter em = make_camera_emitter(cam, {});
  em.intensity = 1e308;
  expect_refused(sc, cam, em, "emitter", "intensity must be in [0, 1e+12] W/sr");
  em.intensity = 1;
  em.color = {1, 1e308, 1};
  expect_refused(sc, cam, em, "emitter", "colour must be in [0, 1]");
  em.color = glm::dvec3(1.0);
  cam.yfov = 1e-320;
  expect_refused(sc, cam, em, "camera", "yfov must be in");
}

// A subsurface medium with sigma_t = 1e-20 /m made free flights of ~1e20 m (Embree abort).
TEST(RenderInputs, DegenerateMediumIsRefused) {
  scene::Scene sc = wall_scene();
  sc.materials[0].subsurface = scene::Subsurface{1e-20, 0.0, 0.0};
  sc.materials[0].loc = {"hand.gltf", "/materials/0"};
  const scene::Camera cam = test::look_at({0, 0, 2}, {0, 0, -1}, 0.8);
  expect_refused(sc, cam, make_camera_emitter(cam, {}), "hand.gltf: /materials/0", "sigma_s must be 0 or in");
}

// A lifetime of 1e308 s made the default histogram axis infinite (a null transient axis).
TEST(RenderInputs, FluorescenceLifetimeOutOfRangeIsRefused) {
  scene::Scene sc = wall_scene();
  sc.materials[0].fluorescence = scene::Fluorescence{1e308, 1.0};
  sc.materials[0].loc = {"hand.gltf", "/materials/0"};
  const scene::Camera cam = test::look_at({0, 0, 2}, {0, 0, -1}, 0.8);
  expect_refused(sc, cam, make_camera_emitter(cam, {}), "hand.gltf: /materials/0", "lifetime must be in [1e-15, 1] s");
}

TEST(RenderInputs, EmbreeRefusesFarVerticesAndRays) {
  scene::Scene sc = wall_scene();
  {
    const EmbreeScene es(sc);
    EXPECT_THROW((void)es.intersect({1e19f, 0, 0}, {0, 0, -1}), std::runtime_error);
    EXPECT_THROW((void)es.occluded({0, 0, 0}, {0, 0, std::nanf("")}, 1.0f), std::runtime_error);
    // The default tfar is finite and a miss stays a miss.
    EXPECT_FALSE(es.intersect({0, 0, 2}, {0, 0, 1}).valid());
    EXPECT_TRUE(es.intersect({0, 0, 2}, {0, 0, -1}).valid());
  }
  sc.meshes[0].positions[0].x = 1e19f;
  try {
    const EmbreeScene es(sc);
    ADD_FAILURE() << "built a BVH with a vertex at 1e19 m";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("outside |coordinate| <= 1e7 m"), std::string::npos) << e.what();
  }
}

// A 16:9 camera (Blender's default) rendered at 160x120: the reported intrinsics must be the
// ones the image was rendered with. At every pixel that sees the wall, the ground-truth
// distance along the pixel-centre ray equals depth * |((u - cx) / fx, (v - cy) / fy, 1)|
// (pinhole geometry), and fx = fy = (H / 2) / tan(yfov / 2) (square pixels). Before the fix
// the image was rendered with the file's 16:9 and reported fx = fy = the vertical value.
TEST(RenderInputs, IntrinsicsAreTheOnesRenderedWith) {
  const scene::Scene sc = wall_scene();
  scene::Camera cam = test::look_at({0.3, -0.2, 2}, {0, 0, -1}, 0.6);
  cam.aspect_ratio = 16.0 / 9.0;
  cam.loc = {"blender.gltf", "/nodes/3"};
  const int W = 160, H = 120;
  const RenderResult r = render(sc, cam, make_camera_emitter(cam, {}), tiny(W, H));
  const Intrinsics& K = r.intrinsics;
  const double f = 0.5 * H / std::tan(0.3);
  EXPECT_NEAR(K.fx, f, 1e-9 * f);
  EXPECT_NEAR(K.fy, f, 1e-9 * f);
  EXPECT_DOUBLE_EQ(K.cx, 80.0);
  EXPECT_DOUBLE_EQ(K.cy, 60.0);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("blender.gltf: /nodes/3"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("aspectRatio 1.77778"), std::string::npos) << r.warnings[0];
  int hits = 0;
  double worst = 0;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t p = static_cast<std::size_t>(v) * W + u;
      if (r.gt.object_id[p] < 0) continue;
      ++hits;
      const double x = (u + 0.5 - K.cx) / K.fx, y = (v + 0.5 - K.cy) / K.fy;
      const double expect = r.gt.depth[p] * std::sqrt(x * x + y * y + 1.0);
      worst = std::max(worst, std::abs(r.gt.distance[p] - expect) / expect);
    }
  EXPECT_EQ(hits, W * H);
  EXPECT_LT(worst, 1e-5);  // float storage of distance and depth
}

}  // namespace
}  // namespace tof::render
