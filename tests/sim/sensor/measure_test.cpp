// Measurement routes (a), (b), (c) against the direct evaluation y_n = sum_k w_k phi(t_n - tau_k)
// (thesis eq. 4.10) with the exact phi (codes_test.cpp checks phi itself).
#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "sim/sensor/codes.h"
#include "sim/sensor/lockin.h"
#include "sim/sensor/measure.h"
#include "tof/conventions.h"

namespace {

using namespace tof::sensor;

const char* kMseq = "0101110110001111100110100100001";

// Three returns (thesis ch. 4 K = 3 style), delays in seconds, weights.
const std::vector<double> kTau{13.3e-9, 14.1e-9, 25.9e-9};
const std::vector<double> kW{0.6, 0.25, 0.15};

std::complex<float> phasor(double f) {
  std::complex<double> h = 0;
  for (std::size_t k = 0; k < kTau.size(); ++k)
    h += kW[k] * std::polar(1.0, -tof::kTwoPi * std::fmod(f * kTau[k], 1.0));
  return {static_cast<float>(h.real()), static_cast<float>(h.imag())};
}

TEST(Measure, SinusoidRouteIsExactForAnyPhaseSteps) {
  // Expected: direct evaluation of y = sum w phi(t - tau) with the sinusoid's exact phi.
  const std::vector<double> f{16e6, 80e6};
  const std::vector<std::vector<double>> offsets{{0.0, 2.0944, 4.1888}, {0.3, 1.1, 2.9, 5.0, 6.0}};
  std::vector<std::complex<float>> h{phasor(f[0]), phasor(f[1])};
  const float D = 1.0f;  // steady = sum w
  std::vector<std::complex<double>> p0, p1;
  for (double fi : f) {
    const auto ph = phi_hat(self_correlation(sinusoid_code(fi)), 1);
    p0.push_back(ph[1]);
    p1.push_back(ph[2]);
  }
  const auto y = lockin_from_phasors(h.data(), &D, 1, offsets, p0, p1);
  ASSERT_EQ(y.size(), 8u);
  std::size_t row = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const auto expect =
        coded_from_returns(kTau, kW, self_correlation(sinusoid_code(f[i])), offsets_to_delays(offsets[i], f[i]));
    for (std::size_t q = 0; q < offsets[i].size(); ++q, ++row) EXPECT_NEAR(y[row], expect[q], 1e-6) << i << " " << q;
  }
  // phi_hat_0 = 1, phi_hat_1 = 1/2 reproduces lockin.h's correlate() (c = D + Re(H e^{j theta})).
  LockInSettings s;
  s.phase_steps = 3;
  s.phase_offsets = {offsets[0]};
  const auto fr = correlate(h.data(), &D, 1, 1, 1, s);
  const auto y2 = lockin_from_phasors(h.data(), &D, 1, {offsets[0]}, {1.0}, {0.5});
  for (int q = 0; q < 3; ++q) EXPECT_NEAR(y2[q], fr.samples[q], 1e-6);
}

TEST(Measure, CodedRouteThroughHarmonicsMatchesBandLimitedPhiExactly) {
  // 31-chip M-sequence at 31 * 10 MHz chips (T = 100 ns), N = 59 delays, M = 29 (thesis ch. 4.4).
  const auto spec = self_correlation(chip_code(chips_from_string(kMseq), 31 * 10e6));
  const double T = period_s(spec);
  const int M = 29;
  const auto freqs = harmonic_frequencies(T, M);
  ASSERT_EQ(freqs.size(), 29u);
  EXPECT_NEAR(freqs[28], 290e6, 1e-3);
  // Render-like phasor list with the harmonics in a shuffled order plus an unrelated frequency.
  std::vector<double> rendered{7e6};
  for (int m = M; m >= 1; --m) rendered.push_back(m / T);
  const auto idx = find_frequencies(rendered, freqs);
  std::vector<std::complex<float>> H;
  for (double f : rendered) H.push_back(phasor(f));
  const float D = 1.0f;
  const auto delays = uniform_delays(T, 59);
  const auto ph = phi_hat(spec, M);
  const auto y = coded_from_phasors(H.data(), &D, 1, idx, ph, T, delays);
  ASSERT_EQ(y.size(), 59u);
  // (1) exact against the band-limited phi_M (the series with the same M): float rounding only.
  // (2) against the exact phi: within the truncation bound sum_{|m|>M} |phi-hat_m| * sum|w|
  //     (tail summed to 2e4 harmonics; beyond, |phi-hat_m| = (N+1)/(4 N^2) sinc^2(m/N) / (16/31)
  //     <= 1.6 / m^2, so the rest is < 2 * 1.6 / 2e4).
  const int Mt = 20000;
  const auto tail = phi_hat(spec, Mt);
  double bound = 2.0 * 1.6 / Mt;
  for (int m = M + 1; m <= Mt; ++m) bound += 2.0 * std::abs(tail[Mt + m]);
  const auto exact = coded_from_returns(kTau, kW, spec, delays);
  double max_err = 0;
  for (int n = 0; n < 59; ++n) {
    double band = 0;
    for (std::size_t k = 0; k < kTau.size(); ++k) band += kW[k] * phi_from_coefficients(ph, T, delays[n] - kTau[k]);
    EXPECT_NEAR(y[n], band, 2e-6) << n;
    max_err = std::max(max_err, std::abs(y[n] - exact[n]));
  }
  EXPECT_LE(max_err, bound);
  EXPECT_GT(max_err, 0.05 * bound);  // the bound is not vacuous (measured ratio printed below)
  std::printf("route (b) M=29: max error %.3g, bound %.3g\n", max_err, bound);
  EXPECT_THROW(find_frequencies({1e6}, {2e6}), std::invalid_argument);
}

TEST(Measure, HistogramRouteErrorIsWithinTheBinBound) {
  // Error bound: each weight moves by at most half a bin (bin_width / 2c in time), so
  // |y - y_exact| <= sum|h| * bw/(2c) * max|phi'| (mean value theorem).
  const auto spec = self_correlation(chip_code(chips_from_string(kMseq), 31 * 10e6));
  const double T = period_s(spec);
  const auto phi = tabulate_phi(spec, 31 * 64);  // exact on the chip grid (codes_test)
  const auto delays = uniform_delays(T, 59);
  const auto exact = coded_from_returns(kTau, kW, spec, delays);
  for (double bw : {0.003, 0.03, 0.3}) {
    const double start = 3.0;
    const int bins = static_cast<int>(std::ceil((10.0 - start) / bw));
    std::vector<float> hist(bins, 0.0f);
    for (std::size_t k = 0; k < kTau.size(); ++k) {
      const int i = static_cast<int>((kTau[k] * tof::kSpeedOfLight - start) / bw);
      hist[i] += static_cast<float>(kW[k]);
    }
    const auto y =
        coded_from_histogram(tof::SparseTransient::from_dense(1, 1, bins, hist.data()), 0, start, bw, phi, delays);
    const double bound = histogram_error_bound(1.0, bw, phi.max_abs_slope);
    double max_err = 0;
    for (int n = 0; n < 59; ++n) max_err = std::max(max_err, std::abs(y[n] - exact[n]));
    EXPECT_LE(max_err, bound + 1e-6) << bw;
    std::printf("route (c) bin %.3f m: max error %.3g, bound %.3g\n", bw, max_err, bound);
  }
}

TEST(Measure, DelaysAndOffsets) {
  const auto t = uniform_delays(1e-7, 4);
  EXPECT_DOUBLE_EQ(t[2], 0.5e-7);
  const auto d = offsets_to_delays({tof::kPi}, 10e6);
  EXPECT_DOUBLE_EQ(d[0], 0.05e-6);  // half a period of 10 MHz
}

}  // namespace
