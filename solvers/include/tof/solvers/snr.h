// Per-pixel signal-to-noise ratio of a measurement, from the measurement alone (what a real
// camera can compute; docs/formats.md, "low_signal").
#pragma once

#include <vector>

#include "tof/measurement.h"

namespace tof::solvers {

// Matched-filter SNR per pixel, (H,W): phasor kind min_f |M(f)| / sigma; sample kinds
// sqrt(max(0, sum_n (y_n - mean y)^2 - (S - 1) sigma^2)) / sigma (the varying part's energy,
// less the noise's expected share). sigma is the per-pixel noise_sigma_map; empty when unknown
// or zero (noise-free data).
std::vector<float> signal_to_noise(const tof::Measurement& m);
// A pixel is low-signal when signal_to_noise < kLowSignalSnr (docs/formats.md).
inline constexpr double kLowSignalSnr = 3.0;

}  // namespace tof::solvers
