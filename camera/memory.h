// The memory a capture and its outputs need, estimated before any allocation (docs/formats.md,
// "Memory and work limits"), and the one check against the limit.
#pragma once

#include <string>

#include "camera/rig.h"
#include "sim/render/render.h"

namespace tof::camera {

// Approximate peak memory of one `tof render`: the renderer's arrays, the sensor's frames and
// the output buffers (an .npy or EXR copy of the largest array), for the final render settings
// `rs` of the rig.
struct MemoryEstimate {
  double render_bytes = 0, sensor_bytes = 0, output_bytes = 0;
  double total() const { return render_bytes + sensor_bytes + output_bytes; }
  double limit_bytes = 0;       // memory_limit_bytes()
  std::string summary() const;  // one line: "memory: about 12.3 MiB (render ..., limit ...)"
};
MemoryEstimate estimate_memory(const Rig& rig, const render::RenderSettings& rs);

// The limit estimate_memory is checked against: half of the physical memory.
double memory_limit_bytes();

// Throws std::invalid_argument with the estimate, the limit and the options that drive it
// when the estimate exceeds the limit. The one memory check of a capture (before allocating).
void check_memory(const Rig& rig, const render::RenderSettings& rs);

}  // namespace tof::camera
