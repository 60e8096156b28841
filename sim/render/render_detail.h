// Module-internal: rendering against an already built EmbreeScene (used by bench.cpp so
// that the render and the pure Embree loop query the same BVH). Not part of the public API.
#pragma once

#include "sim/render/embree_scene.h"
#include "sim/render/render.h"

namespace tof::render {

// As render(), with `embree` built from `scene`.
RenderResult render_with(const scene::Scene& scene, const EmbreeScene& embree,
                         const scene::Camera& camera, const scene::Emitter& emitter,
                         const RenderSettings& settings, const ProgressFn& progress);

}  // namespace tof::render
