// Module-internal: a ray hit resolved into what the integrator needs, position, normals, ids
// and the BSDF of the material at that point (textures applied).
#pragma once

#include "sim/render/embree_scene.h"
#include "sim/render/medium.h"
#include "sim/render/render.h"
#include "sim/render/surface_bsdf.h"

namespace tof::render {

struct Surface {
  glm::dvec3 p{0.0};   // world position from the barycentrics (double)
  glm::dvec3 ng{0.0};  // unit geometric normal (counter-clockwise front)
  glm::dvec3 ns{0.0};  // unit shading normal (interpolated vertex normals)
  int object_id = -1;
  int material_id = -1;
  SurfaceBsdf bsdf;
};

// Material features present in a scene, checked once: without sheets, mirrors or solids no
// delta code path is entered, without media no free-flight sampling, without fluorescence no
// fluorescent lobe.
struct SceneFeatures {
  bool specular = false;      // the scene has sheets, mirrors, solids or subsurface media
  bool scattering = false;    // some medium scatters (free-flight sampling entered)
  bool fluorescence = false;  // some material fluoresces
  bool translucent = false;   // some material has diffuse transmission
  bool rough = false;         // some material has rough transmission (settings.rough_transmission)
};
SceneFeatures scene_features(const scene::Scene& scene, const MediaTable& media, const RenderSettings& s);

// The surface of hit `h` (valid) in `scene`: glTF default material (white, metallic 1,
// roughness 1) when the mesh has none; lobes only for the features the scene has.
Surface resolve_surface(const scene::Scene& scene, const MediaTable& media, const SceneFeatures& features,
                        BrdfModel brdf, const Hit& h);

// Turns both normals of sf to the side of wo (two-sided surfaces).
inline void orient(Surface& sf, const glm::dvec3& wo) {
  if (glm::dot(sf.ng, wo) < 0) sf.ng = -sf.ng;
  if (glm::dot(sf.ns, sf.ng) < 0) sf.ns = -sf.ns;
  if (glm::dot(sf.ns, wo) <= 0) sf.ns = sf.ng;  // grazing: shading normal unusable
}

}  // namespace tof::render
