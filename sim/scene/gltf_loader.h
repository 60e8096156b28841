// glTF 2.0 (.gltf with embedded or external buffers, .glb) -> scene::Scene.
#pragma once

#include <string>

#include "sim/scene/scene.h"

namespace tof::scene {

// Loads the glTF default scene (or scene 0) of `path`, flattening node hierarchies to
// world space. Throws SceneError naming the file and the JSON pointer of the problem.
Scene load_gltf(const std::string& path);

}  // namespace tof::scene
