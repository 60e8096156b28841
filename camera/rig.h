// A camera rig: what a camera is (resolution, modulation frequencies, phase steps, its
// illuminator, an optional pose, the sensor chain of docs/sensor.md) and the render settings it
// fixes, as one JSON file in scenes/rigs/ (docs/formats.md). Parsing, validation and the JSON
// form live here, in one place; the CLI only applies overrides.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sim/render/render.h"
#include "sim/sensor/lockin.h"
#include "sim/sensor/sensor_rig.h"

namespace tof::json {
class Fields;
}

namespace tof::camera {

// A camera given by position, look-at target and up vector (world space, metres) and the
// vertical field of view; used when the scene has no perspective camera node.
struct CameraSpec {
  glm::dvec3 position{0.0, 0.0, 0.0};
  glm::dvec3 target{0.0, 0.0, -1.0};
  glm::dvec3 up{0.0, 1.0, 0.0};
  double yfov_deg = 50.0;
};

// `origin` and `pointer` say where the spec came from, for error messages and meta.json.
scene::Camera make_camera(const CameraSpec& spec, const std::string& origin, const std::string& pointer = "/camera");

// The render settings a rig fixes (its "render" object): sampling, bounces, BRDF model,
// histogram, ground truth and channel layout. Resolution and frequencies are the camera's
// (Rig), seed and threads the capture's (CaptureOptions). Defaults are render::RenderSettings'.
struct RigRender {
  int spp = 64;
  int max_bounces = 6;
  int rr_start = 3;
  bool steady = true;
  render::TransientSettings transient;
  int tile_size = 16;
  render::BrdfModel brdf = render::BrdfModel::Gltf;
  int max_returns = 4;
  int return_depth = 4;
  bool path_classes = false;
  std::vector<int> bounce_classes{2, 3, 4};
  bool rough_transmission = false;
  render::RenderSampler sampler = render::RenderSampler::Sobol;
};

struct Rig {
  std::string name = "default";
  std::string file;  // where it was loaded from ("" = built-in defaults)
  int width = 160;
  int height = 120;
  std::vector<double> frequencies_hz{20e6, 50e6};
  sensor::LockInSettings lockin;
  render::CameraEmitterSettings emitter;
  std::optional<CameraSpec> camera;  // used only when the scene has no camera
  // The lens's vertical field of view in degrees, imposed over whichever camera is used (the
  // scene's, the rig's or a pose; tof render --yfov sets it): with width and height it fixes
  // the intrinsics (docs/formats.md, "Rig files"). Unset: the camera's own.
  std::optional<double> yfov_deg;
  RigRender render;
  // The full sensor model (docs/sensor.md): codes, electrons, noise. Absent: the minimal
  // noise-free lock-in.
  std::optional<sensor::SensorRig> sensor;
};

// An optional [x, y, z] field (def when absent); JsonError naming the pointer otherwise.
glm::dvec3 vec3_field(json::Fields& f, const std::string& key, glm::dvec3 def);

// Throws std::invalid_argument naming the field ("rig.json: /frequencies_hz/1: ...").
void validate(const Rig& rig);

// Reads and validates a rig file. Errors name the file and the JSON pointer.
Rig load_rig(const std::string& path);
Rig rig_from_json(const nlohmann::json& j, const std::string& file);
// The rig's JSON form (meta.json "rig"); rig_from_json reads it back to the same rig.
nlohmann::json rig_to_json(const Rig& rig);

// The render settings the rig asks for: its resolution, frequencies and RigRender (seed,
// threads and the sensor's needs are not included; settings_for_rig adds the latter).
render::RenderSettings render_settings(const Rig& rig);

// The render settings a rig needs: render_settings plus the frequencies and the histogram its
// sensor chain needs (sensor::required_frequencies, sensor::needs_transient).
render::RenderSettings settings_for_rig(const Rig& rig);

}  // namespace tof::camera
