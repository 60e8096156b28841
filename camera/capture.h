// A capture: scene + rig -> what the camera records. Resolves the viewpoint, renders
// (sim/render), makes the sensor frames (camera/frames.h, noise seed camera::noise_seed), the
// N-bucket estimate per rig frequency (solvers/four_bucket.h), the unwrapped one-return range of
// a multi-frequency lock-in rig (solvers/unwrap.h, lattice) and the tof::Measurement with its
// per-pixel noise sigma (camera/measurement.h). Writing any of it to files is the caller's.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "camera/frames.h"
#include "camera/rig.h"
#include "sim/render/noise_target.h"
#include "sim/render/render.h"
#include "tof/measurement.h"

namespace tof::camera {

// The camera and emitter a capture uses: the override camera, else the scene's first
// perspective camera, else the rig's; the scene's tof_emitter light, else a source at the
// camera per the rig. Throws std::runtime_error naming the scene when there is no camera.
struct Viewpoint {
  scene::Camera camera;
  scene::Emitter emitter;
  std::string camera_source, emitter_source;  // "scene /nodes/3", "rig r.json", "command line"
};
Viewpoint resolve_viewpoint(const scene::Scene& scene, const Rig& rig, const std::optional<CameraSpec>& camera_override,
                            const std::string& override_origin = "command line",
                            const std::string& override_pointer = "/camera");

struct CaptureOptions {
  std::uint64_t seed = 1;                     // the render's; the noise uses noise_seed(seed)
  int threads = 0;                            // 0 = all cores; no result depends on it
  render::TransientSettings transient;        // replaces rig.render.transient (a sensor that needs one still gets it)
  std::optional<CameraSpec> camera_override;  // beats the scene's camera
  // Where camera_override came from (errors, camera_source): file and JSON pointer.
  std::string camera_override_origin = "command line", camera_override_pointer = "/camera";
  // Names the capture in the measurement's errors and source (`tof render`: its meta.json).
  std::string measurement_source = "capture";
  // Set: the histogram is rendered to this noise target (render::render_to_noise_target), the
  // rig's spp being the first pass's; the histogram is enabled.
  std::optional<render::NoiseTargetSettings> noise_target;
  render::NoisePassFn on_noise_pass;  // told after each noise-target pass (may be empty)
};

// The final render settings of a capture (the rig's, its sensor's needs, the options' seed,
// threads and histogram), after validate(rig), the memory check (camera/memory.h) and
// render::validate: what capture() renders with, refused before any allocation.
render::RenderSettings capture_settings(const Rig& rig, const CaptureOptions& o);

// N-bucket estimate per rig frequency and pixel, each (F,H,W); empty without lock-in samples.
struct Estimates {
  std::vector<float> amplitude, phase, range;  // electrons or radiance units; rad in [0, 2 pi); m wrapped to [0, c/2f)
};
Estimates n_bucket_estimates(const CameraFrames& fr, const std::vector<double>& frequencies_hz, std::size_t pixels);

// The lattice-unwrapped range of a lock-in rig with >= 2 frequencies (solvers::unwrap_frame).
struct Unwrapped {
  std::vector<float> range_m, confidence;  // (H,W)
  std::vector<std::uint8_t> status;        // (H,W) solvers::Status codes
  double unambiguous_range_m = 0;
  std::string error;  // non-empty: the frequencies admit no unwrapping (e.g. no usable common divisor); arrays empty
};

// Saturated or clipped samples of a sensor rig (docs/sensor.md): the per-pixel OR of the flags.
struct Saturation {
  std::vector<std::uint8_t> mask;  // (H,W), empty without a sensor model
  std::size_t pixels = 0, samples = 0;
  double pixel_fraction = -1;  // -1: no sensor model
  double sample_fraction = 0;
};
inline constexpr double kSaturationWarnFraction = 0.01;  // a warning above this pixel fraction

struct Capture {
  Viewpoint view;
  render::RenderSettings settings;  // capture_settings
  render::RenderResult render;
  std::optional<render::NoiseTargetReport> noise_report;  // with CaptureOptions::noise_target
  CameraFrames frames;
  Estimates estimates;                 // empty for coded and impulse rigs
  std::optional<Unwrapped> unwrapped;  // lock-in rigs with >= 2 frequencies
  Saturation saturation;
  std::vector<std::string> warnings;  // the render's, light beyond the histogram axis, saturation
  Measurement measurement;
};

// Throws std::invalid_argument / std::runtime_error naming the rig, scene or measurement_source
// at fault, and std::runtime_error naming the array when the render or the sensor produced a
// non-finite value (a value in the scene or rig too large to compute with).
Capture capture(const scene::Scene& scene, const Rig& rig, const CaptureOptions& o,
                const render::ProgressFn& progress = {});

}  // namespace tof::camera
