// From a render result to what the camera records: without a "sensor" rig object, the minimal
// noise-free lock-in (sim/sensor/lockin.h, frames in radiance units); with one, the full chain
// of docs/sensor.md (codes, electrons, shot/read noise, ADC, saturation flags).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "camera/rig.h"
#include "sim/render/render.h"

namespace tof::camera {

struct CameraFrames {
  std::vector<std::size_t> shape;  // of frames.npy: (F,Q,H,W) lock-in, (N,H,W) coded, (T,H,W) impulse
  std::string axes, unit;
  std::vector<float> frames;  // frames.npy: DN with a sensor, radiance units without
  bool has_sensor = false;
  std::vector<float> clean_e, noisy_e;  // electrons (sensor only), same shape
  std::vector<std::uint8_t> flags;      // bit 1 saturated, bit 2 clipped (sensor only)
  // Lock-in samples (F_rig, Q, H, W) for the N-bucket estimate, and their offsets; empty for
  // coded and impulse rigs.
  std::vector<float> lockin;
  std::vector<std::vector<double>> offsets;
  nlohmann::json meta;  // meta.json "sensor"
};

// The seed of every noise draw of a capture rendered with `render_seed`: its own stream, so that
// the noise does not repeat the renderer's sample sequence (docs/sensor.md, "Noise, ADC, saturation").
std::uint64_t noise_seed(std::uint64_t render_seed);

// The frames of the rig's camera from the total channel of `res`; `noise_seed` fixes every
// noise draw (counter-based: the same for any thread count).
CameraFrames make_camera_frames(const Rig& rig, const render::RenderResult& res, std::uint64_t noise_seed);

}  // namespace tof::camera
