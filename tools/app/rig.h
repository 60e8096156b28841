// A sensor rig: what a camera is (resolution, modulation frequencies, phase steps, its
// illuminator) and how to render for it, as one JSON file in scenes/rigs/ (docs/formats.md).
// Parsing and validation live here, in one place; the CLI only applies overrides.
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

namespace tof::app {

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

struct Rig {
  std::string name = "default";
  std::string file;  // where it was loaded from ("" = built-in defaults)
  int width = 160;
  int height = 120;
  std::vector<double> frequencies_hz{20e6, 50e6};
  sensor::LockInSettings lockin;
  render::CameraEmitterSettings emitter;
  std::optional<CameraSpec> camera;  // used only when the scene has no camera
  // Sampling, bounces, BRDF model, histogram. Its width, height, frequencies, seed and threads
  // are ignored: render_settings() fills them from the rig and the command line.
  render::RenderSettings render;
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
nlohmann::json rig_to_json(const Rig& rig);

// Approximate peak memory of one `tof render` (docs/formats.md, "Memory and work limits"):
// the renderer's arrays, the sensor's frames and the output buffers (an .npy or EXR copy of the
// largest array), for the final render settings `rs` of the rig.
struct MemoryEstimate {
  double render_bytes = 0, sensor_bytes = 0, output_bytes = 0;
  double total() const { return render_bytes + sensor_bytes + output_bytes; }
  double limit_bytes = 0;  // memory_limit_bytes()
  std::string summary() const;  // one line: "memory: about 12.3 MiB (render ..., limit ...)"
};
MemoryEstimate estimate_memory(const Rig& rig, const render::RenderSettings& rs);

// The limit estimate_memory is checked against: half of the physical memory.
double memory_limit_bytes();

// Throws std::invalid_argument with the estimate, the limit and the options that drive it
// when the estimate exceeds the limit. The one memory check of a render (before allocating).
void check_memory(const Rig& rig, const render::RenderSettings& rs);

// The render settings the rig asks for (no transient; the CLI adds that).
render::RenderSettings render_settings(const Rig& rig);

}  // namespace tof::app
