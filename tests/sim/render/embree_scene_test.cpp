// The Embree wrapper: hit records, occlusion, ray offsets, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sim/render/embree_scene.h"
#include "sim/render/rng.h"

namespace tof::render {
namespace {

scene::Mesh triangle(glm::vec3 p0, glm::vec3 p1, glm::vec3 p2) {
  scene::Mesh m;
  m.positions = {p0, p1, p2};
  const glm::vec3 n = glm::normalize(glm::cross(p1 - p0, p2 - p0));
  m.normals = {n, n, n};
  m.triangles = {{0, 1, 2}};
  return m;
}

// Triangle (0,0,-2), (2,0,-2), (0,2,-2), ray from the origin towards (0.5, 0.25, -2):
// t = 1 for dir = (0.5, 0.25, -2); barycentrics p = (1-u-v) p0 + u p1 + v p2 give
// u = 0.25, v = 0.125; counter-clockwise normal (p1-p0) x (p2-p0) = +z.
TEST(EmbreeScene, HitRecord) {
  scene::Scene s;
  s.meshes.push_back(scene::Mesh{});  // empty mesh 0: ids must still equal mesh indices
  s.meshes.push_back(triangle({0, 0, -2}, {2, 0, -2}, {0, 2, -2}));
  const EmbreeScene es(s);
  const Hit h = es.intersect({0, 0, 0}, {0.5f, 0.25f, -2.0f});
  ASSERT_TRUE(h.valid());
  EXPECT_EQ(h.mesh, 1);
  EXPECT_EQ(h.prim, 0);
  EXPECT_NEAR(h.t, 1.0f, 1e-6f);
  EXPECT_NEAR(h.u, 0.25f, 1e-6f);
  EXPECT_NEAR(h.v, 0.125f, 1e-6f);
  EXPECT_NEAR(h.ng.z, 1.0f, 1e-6f);
  EXPECT_FALSE(es.intersect({0, 0, 0}, {-1, 0, -1}).valid());                        // misses
  EXPECT_FALSE(es.intersect({0, 0, 0}, {0.5f, 0.25f, -2.0f}, 0.0f, 0.99f).valid());  // tfar
  EXPECT_TRUE(es.occluded({0, 0, 0}, {0.5f, 0.25f, -2.0f}, 1.01f));
  EXPECT_FALSE(es.occluded({0, 0, 0}, {0.5f, 0.25f, -2.0f}, 0.99f));
}

// A ray leaving a surface from offset_ray_origin never re-hits that surface, at any scale:
// a tilted quad far from the origin (|p| ~ 1e4 m) and near it (1e-3 m), 2000 random points,
// reflected random directions on the normal's side.
TEST(EmbreeScene, OffsetAvoidsSelfIntersection) {
  for (float scale : {1e-3f, 1.0f, 1e4f}) {
    scene::Scene s;
    const glm::vec3 c(scale * 0.7f, scale * -1.3f, scale * 2.1f);
    const glm::vec3 a = scale * glm::vec3(1.0f, 0.3f, 0.2f), b = scale * glm::vec3(-0.2f, 1.0f, 0.4f);
    scene::Mesh m = triangle(c, c + a, c + b);
    s.meshes.push_back(m);
    const EmbreeScene es(s);
    const glm::vec3 n = glm::normalize(glm::cross(a, b));
    int self_hits = 0;
    for (int i = 0; i < 2000; ++i) {
      const SampleStream r(3, static_cast<std::uint64_t>(i), 0);
      double u = r.get(0), v = r.get(1);
      if (u + v > 1) {
        u = 1 - u;
        v = 1 - v;
      }
      const glm::vec3 p = c + static_cast<float>(u) * a + static_cast<float>(v) * b;
      glm::vec3 d(static_cast<float>(r.get(2) - 0.5), static_cast<float>(r.get(3) - 0.5),
                  static_cast<float>(r.get(4) - 0.5));
      if (glm::dot(d, n) < 0) d = -d;
      const float side = i % 2 ? 1.0f : -1.0f;  // both sides of the surface
      const glm::vec3 o = offset_ray_origin(p, side * n);
      if (es.intersect(o, side * d).valid()) ++self_hits;
    }
    EXPECT_EQ(self_hits, 0) << "scale " << scale;
  }
}

// Bad geometry is an exception naming the mesh, never a crash.
TEST(EmbreeScene, NonFiniteVertexThrows) {
  scene::Scene s;
  s.meshes.push_back(triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  s.meshes[0].positions[1].x = std::numeric_limits<float>::quiet_NaN();
  try {
    EmbreeScene es(s);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("mesh 0"), std::string::npos) << e.what();
  }
  s.meshes[0].positions[1].x = 1;
  s.meshes[0].triangles[0].z = 7;
  EXPECT_THROW(EmbreeScene{s}, std::runtime_error);
}

}  // namespace
}  // namespace tof::render
