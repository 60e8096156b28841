#include "sim/sensor/impulse.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tof/conventions.h"

namespace tof::sensor {
namespace {

double gauss_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Adds weight w at delay tau into out[0..bins) (double accumulator).
void deposit(double tau, double w, const ImpulseSettings& s, double sigma, double* out) {
  const double dt = s.bin_width_s;
  if (sigma <= 0) {
    const double x = (tau - s.start_s) / dt;
    if (x >= 0 && x < s.bins) out[static_cast<int>(x)] += w;
    return;
  }
  const double lo_t = tau - 8.0 * sigma, hi_t = tau + 8.0 * sigma;
  const int j0 = std::max(0, static_cast<int>(std::floor((lo_t - s.start_s) / dt)));
  const int j1 = std::min(s.bins - 1, static_cast<int>(std::floor((hi_t - s.start_s) / dt)));
  if (j1 < j0) return;
  double prev = gauss_cdf((s.start_s + j0 * dt - tau) / sigma);
  for (int j = j0; j <= j1; ++j) {
    const double next = gauss_cdf((s.start_s + (j + 1) * dt - tau) / sigma);
    out[j] += w * (next - prev);
    prev = next;
  }
}

}  // namespace

void validate(const ImpulseSettings& s) {
  if (!(s.pulse_sigma_s >= 0) || !(s.response_sigma_s >= 0) || !std::isfinite(s.pulse_sigma_s) ||
      !std::isfinite(s.response_sigma_s))
    throw std::invalid_argument("impulse: pulse_sigma_s and response_sigma_s must be finite and >= 0");
  if (!(s.bin_width_s > 0) || !std::isfinite(s.bin_width_s))
    throw std::invalid_argument("impulse: bin_width_s must be > 0");
  if (!std::isfinite(s.start_s)) throw std::invalid_argument("impulse: start_s must be finite");
  if (s.bins < 1 || s.bins > (1 << 20)) throw std::invalid_argument("impulse: bins must be in 1..2^20");
}

ImpulseSettings resolve_axis(const ImpulseSettings& s, double start_m, double bw, int hist_bins) {
  ImpulseSettings r = s;
  if (r.start_s < 0) r.start_s = start_m / kSpeedOfLight;
  if (r.bins <= 0 && r.bin_width_s > 0) {
    const double end_s = (start_m + hist_bins * bw) / kSpeedOfLight;
    r.bins = std::max(1, static_cast<int>(std::ceil((end_s - r.start_s) / r.bin_width_s)));
  }
  return r;
}

double total_sigma_s(const ImpulseSettings& s) { return std::hypot(s.pulse_sigma_s, s.response_sigma_s); }

std::vector<double> impulse_from_returns(const std::vector<double>& tau, const std::vector<double>& w,
                                         const ImpulseSettings& s) {
  validate(s);
  if (tau.size() != w.size()) throw std::invalid_argument("impulse: tau and w differ in length");
  std::vector<double> out(s.bins, 0.0);
  const double sigma = total_sigma_s(s);
  for (std::size_t k = 0; k < tau.size(); ++k) deposit(tau[k], w[k], s, sigma, out.data());
  return out;
}

std::vector<float> impulse_from_histogram(const SparseTransient& hist, int channel, double start_m, double bw,
                                          const ImpulseSettings& settings) {
  const int hist_bins = hist.bins;
  const std::size_t npix = hist.pixels, C = static_cast<std::size_t>(hist.channels);
  const ImpulseSettings s = resolve_axis(settings, start_m, bw, hist_bins);
  validate(s);
  if (hist_bins < 1 || !(bw > 0) || !(start_m >= 0) || hist.empty())
    throw std::invalid_argument("impulse: bad histogram axis");
  if (channel < 0 || channel >= hist.channels) throw std::invalid_argument("impulse: bad histogram channel");
  const double sigma = total_sigma_s(s);
  std::vector<float> out(npix * static_cast<std::size_t>(s.bins));
  std::vector<double> acc(s.bins);
  for (std::size_t p = 0; p < npix; ++p) {
    std::fill(acc.begin(), acc.end(), 0.0);
    for (std::uint64_t e = hist.begin(p); e < hist.end(p); ++e) {
      const float h = hist.values[e * C + channel];
      if (h != 0.0f) deposit((start_m + (hist.bin[e] + 0.5) * bw) / kSpeedOfLight, h, s, sigma, acc.data());
    }
    for (int j = 0; j < s.bins; ++j) out[p * s.bins + j] = static_cast<float>(acc[j]);
  }
  return out;
}

}  // namespace tof::sensor
