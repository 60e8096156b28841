// From a render result to what the camera records: without a "sensor" rig object, the minimal
// noise-free lock-in (sim/sensor/lockin.h, frames in radiance units); with one, the full chain
// of docs/sensor.md (codes, electrons, shot/read noise, ADC, saturation flags).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/render/render.h"
#include "tools/app/rig.h"

namespace tof::app {

struct CameraFrames {
  std::vector<std::size_t> shape;  // of frames.npy: (F,Q,H,W) lock-in, (N,H,W) coded, (T,H,W) impulse
  std::string axes, unit;
  std::vector<float> frames;       // frames.npy: DN with a sensor, radiance units without
  bool has_sensor = false;
  std::vector<float> clean_e, noisy_e;  // electrons (sensor only), same shape
  std::vector<std::uint8_t> flags;      // bit 1 saturated, bit 2 clipped (sensor only)
  // Lock-in samples (F_rig, Q, H, W) for the four-bucket estimate, and their offsets; empty
  // for coded and impulse rigs.
  std::vector<float> lockin;
  std::vector<std::vector<double>> offsets;
  nlohmann::json meta;  // meta.json "sensor"
};

// The render settings a rig needs: its own, plus the frequencies and histogram its sensor needs.
render::RenderSettings settings_for_rig(const Rig& rig);

// `noise_seed` fixes every noise draw (docs/sensor.md).
CameraFrames make_camera_frames(const Rig& rig, const render::RenderResult& res, std::uint64_t noise_seed);

}  // namespace tof::app
