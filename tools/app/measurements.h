// Measurement input of `tof solve` (docs/formats.md, "Measurements"): either a `tof render`
// folder (its phasors.npy, channel `total`) or a measurements.npy + measurements.json pair,
// which is how data from a real camera comes in.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <vector>

namespace tof::app {

struct PhasorData {
  std::string source;                         // what was read, for messages
  int H = 0, W = 0, F = 0;
  std::vector<double> frequencies_hz;
  std::vector<std::complex<float>> data;      // (H,W,F), the solvers' layout
  std::optional<std::vector<float>> range_gt;  // (H,W) when the input is a render folder
};

// Reads `path`: a folder holding meta.json + phasors.npy (a render), or a folder / file
// prefix holding measurements.json + measurements.npy. Throws std::runtime_error naming the
// file and JSON pointer at fault.
PhasorData read_phasor_measurements(const std::string& path);

}  // namespace tof::app
