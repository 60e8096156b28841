// Module-internal: the transient path tracer's integrator, unidirectional paths from the camera
// with next-event estimation to the ToF emitter; every contribution carries its optical path
// length. Estimator, units and conventions: docs/rendering.md; materials: docs/materials.md.
#pragma once

#include <cstdint>

#include "sim/render/embree_scene.h"
#include "sim/render/medium.h"
#include "sim/render/path_classes.h"
#include "sim/render/render.h"
#include "sim/render/sampler.h"
#include "sim/render/surface.h"

namespace tof::render {

// Upper bounds that keep delta chains finite (two facing mirrors, total internal reflection).
inline constexpr int kMaxDeltaEvents = 32;   // consecutive delta events (reset by a scattering event)
inline constexpr int kMaxShadowSheets = 32;  // interfaces crossed by one shadow ray
// A shadow ray ends this fraction of its length before the emitter, so that it does not hit
// geometry at the emitter's own position (float parametrisation of the segment).
inline constexpr float kShadowRayEnd = 1.0f - 1e-4f;
// KHR_lights_punctual spot: floor of cos(inner) - cos(outer), so that a spot with equal cones
// keeps a finite falloff slope.
inline constexpr double kMinSpotConeCosSpan = 1e-3;

// Path class of a contribution with n non-delta scattering events (render.h, Channel).
inline Channel path_class(int n, bool delta, bool medium, bool fluor) {
  if (fluor) return Channel::Fluorescence;
  if (medium) return Channel::Subsurface;
  return n >= 2 ? Channel::Indirect : delta ? Channel::Specular : Channel::Direct;
}

// Rays traced, per tile (RenderStats).
struct RayCounts {
  std::uint64_t camera = 0, shadow = 0, extension = 0, delta = 0, sheet_shadow = 0, medium = 0, fluor = 0;
};

// NEE at a surface or medium point: the monochrome weights of beta * scale * f * I cos / r^2
// times the shadow transmittance, for the elastic BSDF (w) and its fluorescent lobe (w_fl);
// r = optical distance to the emitter. Zero when unlit.
struct Nee {
  double w = 0, w_fl = 0, r = 0;
  int crossings = 0;  // interfaces crossed by the shadow ray (a delta event)
};

class Integrator {
 public:
  Integrator(const scene::Scene& scene, const EmbreeScene& embree, const scene::Camera& camera,
             const scene::Emitter& emitter, const RenderSettings& s);

  const EmbreeScene& embree() const { return embree_; }
  const glm::dvec3& camera_position() const { return cam_pos_; }
  const glm::dvec3& forward() const { return forward_; }
  const scene::Emitter& emitter() const { return emitter_; }
  const SceneFeatures& features() const { return features_; }

  // Unit world direction of the camera ray through film point (col + sx, row + sy) in pixels,
  // row 0 at the top, column 0 at the left (thesis ch. 2 pinhole model).
  glm::dvec3 camera_dir(double x, double y) const {
    const double ndc_x = 2.0 * x / s_.width - 1.0;
    const double ndc_y = 1.0 - 2.0 * y / s_.height;
    return glm::normalize(ndc_x * tan_x_ * right_ + ndc_y * tan_y_ * up_ + forward_);
  }
  Surface surface(const Hit& h) const { return resolve_surface(scene_, media_, features_, s_.brdf, h); }
  const Medium& medium(int cur) const { return media_.media[cur]; }
  double medium_ior(int cur) const { return cur >= 0 ? media_.media[cur].ior : 1.0; }

  // NEE at an oriented surface point in medium `cur` (frame = shading frame, wo_l = local wo,
  // spawn = offset origin on the side of wo), scaled by `scale` (the non-delta share).
  Nee nee(const Surface& sf, const Frame& frame, const glm::dvec3& wo_l, const glm::vec3& spawn, int cur,
          const glm::dvec3& beta, double scale, RayCounts& rays) const;

  // One camera sample through film point (x, y), uniforms from `sampler` (its current sample).
  void trace(double x, double y, const Sampler& sampler, ContributionSink& sink, RayCounts& rays) const;

 private:
  struct PathState;
  enum class Step { Continue, End, Surface };
  // Radiant intensity of the emitter towards unit direction d (from the emitter), W/sr.
  double intensity(const glm::dvec3& d) const;
  glm::dvec3 shadow_transmittance(glm::vec3 origin, glm::dvec3 from, int cur, RayCounts& rays, int& crossings,
                                  double& extra_m) const;
  Nee nee_medium(const glm::dvec3& p, const glm::dvec3& dir, int cur, const glm::dvec3& beta, RayCounts& rays) const;
  // The steps of trace().
  Step medium_step(PathState& st, const Surface& sf, double seg, const Sampler& sampler, ContributionSink& sink,
                   RayCounts& rays) const;
  void surface_nee(PathState& st, const Surface& sf, const Frame& frame, const glm::dvec3& wo_l, const glm::vec3& spawn,
                   double p_delta, const Sampler& sampler, ContributionSink& sink, RayCounts& rays) const;
  Step delta_step(PathState& st, const Surface& sf, const glm::vec3& spawn, double p_delta, const Sampler& sampler,
                  RayCounts& rays) const;
  bool scatter_step(PathState& st, const Surface& sf, const Frame& frame, const glm::dvec3& wo_l,
                    const glm::vec3& spawn, const Sampler& sampler, RayCounts& rays) const;

  const scene::Scene& scene_;
  const scene::Emitter& emitter_;
  const RenderSettings& s_;
  const EmbreeScene& embree_;
  glm::dvec3 cam_pos_, right_, up_, forward_;
  double tan_x_ = 1, tan_y_ = 1;
  glm::dvec3 emitter_dir_;
  glm::dvec3 emitter_mean_color_;
  MediaTable media_;
  SceneFeatures features_;
};

}  // namespace tof::render
