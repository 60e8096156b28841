// The camera's measurement builder: from what a capture recorded (the render description of
// meta.json and its arrays) to the tof::Measurement the solvers read (common/include/tof/
// measurement.h, docs/formats.md "Measurements"), with its per-pixel noise sigma from the sensor
// noise model (docs/sensor.md). The capture and the render-folder reader (tools/io/
// measurement_io.h) share it, so both give the same arrays. No files, no Embree: the arrays are
// handed in.
#pragma once

#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tof/measurement.h"

namespace tof::json {
class Fields;
}

namespace tof::camera {

// The arrays of a render a measurement is built from (layouts of docs/formats.md); null when
// absent.
struct RenderArrays {
  const std::vector<std::complex<float>>* phasors = nullptr;   // (C,F,H,W)
  const std::vector<float>* electrons = nullptr;               // frames_electrons (S,H,W), sensor rigs
  const std::vector<float>* amplitude_est = nullptr;           // (F,H,W), lock-in
  const std::vector<float>* phase_est = nullptr;               // (F,H,W), lock-in
  const std::vector<float>* range_gt = nullptr;                // (H,W)
  const std::vector<std::uint8_t>* saturation_mask = nullptr;  // (H,W), sensor rigs
};

// The measurement a render holds, from its meta.json fields (width, height, frequencies_hz,
// rig_frequencies_hz, phase_offsets_rad, sensor) and arrays: no sensor -> phasor of channel
// total at every rendered frequency, noise 0; lock-in sensor -> phasor A exp(-j phi) per rig
// frequency from the N-bucket estimate, sigma^2 = (4 / Q^2) sum_q (e_q + read^2) averaged over
// frequencies; coded -> correlation of the electrons; impulse -> time-series of the electrons,
// sigma^2 = mean_n e_n + read^2. Errors (tof::json::JsonError, std::runtime_error) name
// `meta_path` and the JSON pointer.
Measurement measurement_from_render(const nlohmann::json& meta, const std::string& meta_path, const RenderArrays& a);

// The admissible forward-model values, shared with the file reader: frequencies in
// [solvers::kMinFrequencyHz, kMaxFrequencyHz] (JsonError at `ptr`/i of `file`); time scales
// (sample spacings, PSF widths) in [1e-18 s, 1 s] (`what` names the quantity).
void check_frequencies(const std::vector<double>& f, const std::string& file, const std::string& ptr);
void check_time(json::Fields& f, const char* key, double v, const char* what);

// phi_hat from JSON {m_min, re, im} (m = m_min..-m_min); errors at `pointer` of `file`.
std::vector<std::complex<double>> phi_hat_from_json(const nlohmann::json& j, const std::string& file,
                                                    const std::string& pointer);

}  // namespace tof::camera
