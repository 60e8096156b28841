// Lock-in and coded correlation samples from the renderer's exact quantities
// (docs/sensor.md). The sample at reference delay t of a pixel with returns (w_k, tau_k) and
// ambient/offset D is
//     y(t) = sum_k w_k phi(t - tau_k) + D                                  (thesis eq. 4.10)
//          = sum_{|m|<=M} phi-hat_m H(m/T) exp(j 2 pi m t / T) + D,         (thesis eq. 6.5)
// with H(f) = sum_k w_k exp(-j 2 pi f tau_k) the renderer's phasor (H(0) = steady image).
// Three routes, all on plain arrays in the renderer's layout (pixel index p = y * W + x):
//   (a) sinusoid (M = 1) through the phasors at the modulation frequency: exact;
//   (b) any code through the phasors at its harmonics m / T, m = 1..M: exact for phi band-limited
//       to M; otherwise the error is <= sum_{|m|>M} |phi-hat_m| * sum_k |w_k|;
//   (c) any code from the transient histogram: each bin's weight placed at its centre delay;
//       error <= sum_i |h_i| * (bin_width / (2 c)) * max|phi'| (histogram_error_bound), plus the
//       weight of paths outside the histogram axis (they are missing).
// Sample arrays are (S, H, W) float32, S = number of samples (phase steps or code delays).
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

#include "tof/sparse_transient.h"

#include "sim/sensor/codes.h"

namespace tof::sensor {

// Frequencies m / T for m = 1..M that route (b) needs rendered (m = 0 is the steady image).
std::vector<double> harmonic_frequencies(double period_s, int harmonics);

// Index of each `needed` frequency in `rendered` (relative tolerance 1e-9). Throws
// std::invalid_argument naming the first missing frequency.
std::vector<int> find_frequencies(const std::vector<double>& rendered, const std::vector<double>& needed);

// N delays t_n = n T / N of one period (the coded rig's sample times; N = 59 for the M-sequence).
std::vector<double> uniform_delays(double period_s, int samples);

// Phase offsets theta -> reference delays t = theta / (2 pi f).
std::vector<double> offsets_to_delays(const std::vector<double>& offsets_rad, double frequency_hz);

// Route (a). phasors (F, npix) at frequencies f, steady (npix). For frequency f with phase
// offsets theta_q (offsets[f], any number, arbitrary values):
//     y[f][q] = Re(phi_hat_0[f]) * D + 2 Re(phi_hat_1[f] H(f) exp(j theta_q)),
// phi_hat_0[f], phi_hat_1[f] the correlation coefficients of the code used at that frequency
// (phi_hat(spec, 1)[0+1], [1+1]). With phi_hat_0 = 1, phi_hat_1 = 1/2 this is lockin.h's
// correlate(). Output (sum_f Q_f, npix), frequencies in order.
std::vector<float> lockin_from_phasors(const std::complex<float>* phasors, const float* steady, std::size_t npix,
                                       const std::vector<std::vector<double>>& offsets,
                                       const std::vector<std::complex<double>>& phi_hat_0,
                                       const std::vector<std::complex<double>>& phi_hat_1);

// Route (b). phasors (F, npix), steady (npix); harmonic_index[m-1] = index of frequency m/T in the
// phasor array (find_frequencies(harmonic_frequencies(T, M))); phi_hat has 2M+1 entries (m = -M..M).
// Output (delays.size(), npix).
std::vector<float> coded_from_phasors(const std::complex<float>* phasors, const float* steady, std::size_t npix,
                                      const std::vector<int>& harmonic_index,
                                      const std::vector<std::complex<double>>& phi_hat, double period_s,
                                      const std::vector<double>& delays);

// Route (c). channel `channel` of the sparse histogram (pixels, bins) over optical path length: bin i covers
// [start_m + i bin_width_m, start_m + (i+1) bin_width_m); its centre delay is
// tau_i = (start_m + (i + 1/2) bin_width_m) / c. y_n = sum_i h_i phi(t_n - tau_i).
// Output (delays.size(), npix).
std::vector<float> coded_from_histogram(const SparseTransient& histogram, int channel, double start_m,
                                        double bin_width_m, const PhiTable& phi, const std::vector<double>& delays);

// Bound on |route (c) - exact| for one pixel: sum_i |h_i| * bin_width_m / (2 c) * max|phi'|.
double histogram_error_bound(double abs_weight_sum, double bin_width_m, double max_abs_slope);

// Exact samples of one pixel from its returns (delays tau_k in seconds, weights w_k): reference
// implementation and the route the lead can use with the renderer's exact path delays.
std::vector<double> coded_from_returns(const std::vector<double>& tau, const std::vector<double>& w,
                                       const CorrelationSpec& spec, const std::vector<double>& delays);

}  // namespace tof::sensor
