// The only door to Embree. Owns the RTCDevice and RTCScene of a scene::Scene's meshes and
// answers closest-hit and occlusion queries. Nothing outside embree_scene.cpp includes
// <embree3/rtcore.h>.
//
// Every Embree error (device creation, geometry commit, BVH build) becomes a
// std::runtime_error whose message starts with "embree: ". Queries are thread-safe.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>

#include <glm/glm.hpp>

#include "sim/scene/scene.h"

namespace tof::render {

// A closest hit. `mesh` indexes Scene::meshes (-1 = miss), `prim` the triangle within it.
// (u, v) are Embree's barycentrics: p = (1-u-v) p0 + u p1 + v p2. `ng` is the unit geometric
// normal (p1-p0) x (p2-p0) normalised, i.e. the counter-clockwise front face (glTF winding).
struct Hit {
  float t = 0;
  int mesh = -1;
  int prim = -1;
  float u = 0, v = 0;
  glm::vec3 ng{0.0f};
  bool valid() const { return mesh >= 0; }
};

// Longest ray handed to Embree, in units of |dir|: finite (Embree's ray.valid() rejects NaN),
// and far beyond any distance inside the coordinate range of scene.h (kMaxCoordinate).
inline constexpr float kMaxRayLength = 1e12f;
// Largest |component| of a ray origin or direction accepted by intersect() / occluded(); Embree
// aborts the process beyond ~1.8e18. A ray outside throws std::runtime_error ("embree: ...").
inline constexpr float kMaxRayCoordinate = 1e15f;

class EmbreeScene {
 public:
  // Builds the BVH of all meshes of `scene` (one Embree triangle geometry per Mesh, geometry
  // id = mesh index). Throws std::runtime_error on an Embree error or a vertex that is
  // non-finite or outside |coordinate| <= scene::kMaxCoordinate. Meshes with no triangles
  // are kept as empty geometries so that ids stay equal to mesh indices.
  explicit EmbreeScene(const scene::Scene& scene);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Closest hit along origin + t dir, t in [tnear, tfar]. dir need not be unit; t is in units
  // of |dir|, tfar clamped to kMaxRayLength. Returns an invalid Hit (mesh = -1) on a miss.
  Hit intersect(const glm::vec3& origin, const glm::vec3& dir, float tnear = 0.0f, float tfar = kMaxRayLength) const;

  // True when anything lies on origin + t dir for t in [0, tmax].
  bool occluded(const glm::vec3& origin, const glm::vec3& dir, float tmax) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Robust spawn point for a ray leaving a surface point p with geometric normal ng towards
// the side of `side_normal` (= ng or -ng): p moved along the normal by an amount that scales
// with |p| (integer-ulp offset, Waechter & Binder, Ray Tracing Gems ch. 6), so that the new ray
// does not re-hit its own surface at any scene scale.
glm::vec3 offset_ray_origin(const glm::vec3& p, const glm::vec3& side_normal);

}  // namespace tof::render
