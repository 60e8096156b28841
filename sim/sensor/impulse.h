// Impulse ToF (thesis ch. 2.2.2, ch. 1 Example IV; docs/sensor.md): a pulsed source (delta or a
// Gaussian pulse of rms width pulse_sigma_s) seen by a time-resolved sensor (streak camera, SPAD)
// whose timing response is a Gaussian of rms width response_sigma_s. The combined impulse
// response is a unit-area Gaussian of sigma = sqrt(pulse^2 + response^2) (convolution of
// Gaussians). Output bin j integrates it over [start_s + j bin_width_s, start_s + (j+1) bin_width_s):
//     b_j = sum_i h_i [Phi((t_{j+1} - tau_i)/sigma) - Phi((t_j - tau_i)/sigma)],
// tau_i the delay of return/histogram bin i (histogram: its centre, so exact for the bin-centred
// approximation of the transient; error of that approximation <= half a histogram bin in time).
// sigma = 0 puts each weight in the bin containing tau_i. Kernels are cut at +-8 sigma
// (dropped mass < 1.3e-15).
#pragma once

#include <cstddef>
#include <vector>

#include "tof/sparse_transient.h"

namespace tof::sensor {

struct ImpulseSettings {
  double pulse_sigma_s = 0.0;       // 0 = delta pulse
  double response_sigma_s = 3e-12;  // sensor timing jitter / streak resolution (rms)
  double bin_width_s = 2e-12;
  double start_s = 0.0;  // left edge of bin 0 (time of flight); < 0: histogram start (auto)
  int bins = 1024;       // 0: auto, cover the histogram axis (impulse_from_histogram only)
};

// Fills auto fields from a histogram axis (start_m, bin_width_m, hist_bins over path length):
// start_s = start_m / c, bins = ceil(span / bin_width_s). Explicit fields are kept.
ImpulseSettings resolve_axis(const ImpulseSettings& s, double start_m, double bin_width_m, int hist_bins);

void validate(const ImpulseSettings& s);
double total_sigma_s(const ImpulseSettings& s);

// One pixel from exact returns (delays in seconds, weights). Output (bins).
std::vector<double> impulse_from_returns(const std::vector<double>& tau, const std::vector<double>& w,
                                         const ImpulseSettings& s);

// From channel `channel` of the renderer's sparse histogram (pixels, bins) over optical path
// length (bin i centre (start_m + (i + 1/2) bin_width_m) / c). Output (pixels, s.bins) in the
// histogram's units.
std::vector<float> impulse_from_histogram(const SparseTransient& histogram, int channel, double start_m,
                                          double bin_width_m, const ImpulseSettings& s);

}  // namespace tof::sensor
