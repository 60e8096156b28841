// Measurement input of `tof solve`, `tof calibrate` and `tof eval` (docs/formats.md,
// "Measurements"): a `tof render` folder or a measurements.npy + measurements.json pair, which
// is how data from a real camera comes in. Three kinds:
//   phasor       complex64 (H,W,F): M(f) = sum_k a_k exp(-j 2 pi f 2 r_k / c) (docs/conventions.md);
//   correlation  float32 (H,W,N): y_n = sum_k beta_k phi(n Ts - tau_k) + D (thesis eq. 4.10),
//                with the code's period T, sample period Ts and phi-hat_m;
//   time-series  float32 (H,W,T): m_i = (h * psi)(t0 + i dt), psi a Gaussian of std sigma
//                (thesis ch. 1 Example IV; impulse rigs).
// The render-folder reader and `tof render`'s measurements.npy writer share one builder
// (measurement_from_render), so both give the same arrays.
#pragma once

#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tof/measurement.h"

namespace tof::app {

// The shared type (common/include/tof/measurement.h).
using tof::kind_name;
using tof::Measurement;
using tof::MeasurementKind;

// Reads `path`: a folder holding meta.json (a render; preferred when both exist), a folder
// holding measurements.json + measurements.npy, or either file of a pair. Throws
// std::runtime_error / tof::json::JsonError naming the file and JSON pointer at fault.
Measurement read_measurements(const std::string& path);

// The measurement a render folder holds, built from its meta.json and arrays (read lazily by
// `load(name)`, which returns the raw npy bytes' values): no sensor -> phasor of channel total
// at every rendered frequency; lock-in sensor -> phasor A exp(-j phi) per rig frequency from
// the N-bucket estimate of frames_electrons; coded -> correlation of frames_electrons;
// impulse -> time-series of frames_electrons. `dir` names the source in messages.
struct RenderArrays {
  const std::vector<std::complex<float>>* phasors = nullptr;  // (C,F,H,W)
  const std::vector<float>* electrons = nullptr;              // frames_electrons (S,H,W), sensor rigs
  const std::vector<float>* amplitude_est = nullptr;          // (F,H,W), lock-in
  const std::vector<float>* phase_est = nullptr;              // (F,H,W), lock-in
  const std::vector<float>* range_gt = nullptr;               // (H,W)
  const std::vector<std::uint8_t>* saturation_mask = nullptr; // (H,W), sensor rigs
};
Measurement measurement_from_render(const nlohmann::json& meta, const std::string& meta_path,
                                    const RenderArrays& a);

// Matched-filter signal-to-noise ratio per pixel, (H,W), from the measurement alone (what a
// real camera can compute): phasor kind min_f |M(f)| / sigma; sample kinds
// sqrt(max(0, sum_n (y_n - mean y)^2 - (S - 1) sigma^2)) / sigma (the varying part's energy,
// less the noise's expected share). sigma is the per-pixel noise_sigma_map; empty when unknown
// or zero (noise-free data).
std::vector<float> signal_to_noise(const Measurement& m);
// A pixel is low-signal when signal_to_noise < kLowSignalSnr (docs/formats.md).
inline constexpr double kLowSignalSnr = 3.0;

// Writes measurements.npy + measurements.json (+ noise_sigma.npy when known) into `dir`.
void write_measurements(const std::string& dir, const Measurement& m);

// The correlation code of a calibration file written by `tof calibrate` (or any JSON object
// with period_s, sample_period_s and phi_hat {m_min, re, im}); replaces m's code.
void apply_code_file(Measurement& m, const std::string& code_path);

// phi_hat as JSON {m_min, re, im} and back (errors at `pointer` of `file`).
nlohmann::json phi_hat_json(const std::vector<std::complex<double>>& phi_hat);
// The kind and its fields of measurements.json (docs/formats.md): frequencies, or the code's
// period, sample period, phi-hat and offset, or the time axis.
nlohmann::json kind_fields_json(const Measurement& m);
std::vector<std::complex<double>> phi_hat_from_json(const nlohmann::json& j, const std::string& file,
                                                    const std::string& pointer);

}  // namespace tof::app
