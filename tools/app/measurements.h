// Measurements in the CLI: the type is tof::Measurement (common/include/tof/measurement.h), read
// and written by tools/io/measurement_io.h; a render's measurement is built by the camera
// (camera/measurement.h). The names below keep the jobs' spelling.
#pragma once

#include <vector>

#include "camera/measurement.h"
#include "tof/measurement.h"
#include "tools/io/measurement_io.h"

namespace tof::app {

using tof::kind_name;
using tof::Measurement;
using tof::MeasurementKind;
using io::apply_code_file;
using io::kind_fields_json;
using io::phi_hat_json;
using io::read_measurements;
using io::write_measurements;
using camera::phi_hat_from_json;

// Matched-filter signal-to-noise ratio per pixel, (H,W), from the measurement alone (what a
// real camera can compute): phasor kind min_f |M(f)| / sigma; sample kinds
// sqrt(max(0, sum_n (y_n - mean y)^2 - (S - 1) sigma^2)) / sigma (the varying part's energy,
// less the noise's expected share). sigma is the per-pixel noise_sigma_map; empty when unknown
// or zero (noise-free data).
std::vector<float> signal_to_noise(const Measurement& m);
// A pixel is low-signal when signal_to_noise < kLowSignalSnr (docs/formats.md).
inline constexpr double kLowSignalSnr = 3.0;

}  // namespace tof::app
