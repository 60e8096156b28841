// Codes, LFSRs and the correlation function phi / phi-hat (docs/sensor.md).
#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "sim/sensor/codes.h"
#include "tof/conventions.h"

namespace {

using namespace tof::sensor;

TEST(Lfsr, SeedMSequenceBitForBit) {
  // Expected: thesis eq. 4.15. It obeys s[k+5] = s[k+3] XOR s[k], i.e. x^5 + x^3 + 1 (0x29), and
  // starts 0,1,0,1,1 (initial_state bit j = s[j] -> 0b11010).
  const auto s = lfsr_sequence(0x29, 0b11010, LfsrForm::Fibonacci);
  EXPECT_EQ(chips_to_string(s), "0101110110001111100110100100001");
  EXPECT_EQ(primitive_polynomial(5), 0x29u);
}

TEST(Lfsr, TableGivesMaximalPeriodUpToDegree20) {
  // A primitive polynomial of degree n gives period exactly 2^n - 1 with 2^(n-1) ones (Golomb).
  for (int n = 2; n <= 20; ++n) {
    for (LfsrForm form : {LfsrForm::Fibonacci, LfsrForm::Galois}) {
      const std::uint64_t P = (1ull << n) - 1;
      const auto s = lfsr_sequence(primitive_polynomial(n), 1, form, 2 * P);
      std::size_t ones = 0;
      for (std::size_t k = 0; k < P; ++k) ones += s[k];
      EXPECT_EQ(ones, 1ull << (n - 1)) << "degree " << n;
      for (std::size_t k = 0; k < P; ++k) ASSERT_EQ(s[k], s[k + P]) << "degree " << n;
      // No shorter period: the n-bit window at 0 does not recur before P (windows are all distinct
      // non-zero states in an M-sequence), checked by scanning for the first window.
      std::uint64_t w0 = 0, w = 0;
      for (int j = 0; j < n; ++j) w0 |= static_cast<std::uint64_t>(s[j]) << j;
      std::size_t first_repeat = 0;
      for (std::size_t k = 1; k <= P && !first_repeat; ++k) {
        w = 0;
        for (int j = 0; j < n; ++j) w |= static_cast<std::uint64_t>(s[k + j]) << j;
        if (w == w0) first_repeat = k;
        if (n > 14 && k > 64) break;  // spot check only for the long ones (ones count + period hold)
      }
      if (n <= 14) {
        EXPECT_EQ(first_repeat, P) << "degree " << n;
      }
    }
  }
  EXPECT_THROW(primitive_polynomial(1), std::invalid_argument);
  EXPECT_THROW(primitive_polynomial(33), std::invalid_argument);
  EXPECT_EQ(lfsr_sequence(primitive_polynomial(32), 1, LfsrForm::Galois, 1000).size(), 1000u);
}

TEST(Lfsr, MSequenceAutocorrelationIsTwoValued) {
  // Expected: M-sequence periodic autocorrelation in +-1 form is N at lag 0, -1 elsewhere.
  for (int n : {5, 7, 9}) {
    for (LfsrForm form : {LfsrForm::Fibonacci, LfsrForm::Galois}) {
      const auto s = lfsr_sequence(primitive_polynomial(n), 3, form);
      const auto R = chip_correlation_pm1(s, s);
      const int N = static_cast<int>(s.size());
      EXPECT_EQ(R[0], N);
      for (int k = 1; k < N; ++k) EXPECT_EQ(R[k], -1) << "n " << n << " lag " << k;
    }
  }
}

TEST(Lfsr, RejectsBadInput) {
  EXPECT_THROW(lfsr_sequence(0x29, 0), std::invalid_argument);
  EXPECT_THROW(lfsr_sequence(0x28, 1), std::invalid_argument);
  EXPECT_THROW(chips_from_string("01a1"), std::invalid_argument);
  EXPECT_THROW(chips_from_string(""), std::invalid_argument);
  EXPECT_EQ(chips_to_string(chips_from_string("0110")), "0110");
}

// Numerical Fourier coefficient of x(t) by the midpoint rule on K points.
std::complex<double> numeric_coefficient(const Code& c, int m, int K) {
  std::complex<double> acc = 0;
  for (int k = 0; k < K; ++k) {
    const double t = c.period_s * (k + 0.5) / K;
    acc += code_value(c, t) * std::polar(1.0, -tof::kTwoPi * m * (k + 0.5) / K);
  }
  return acc / static_cast<double>(K);
}

TEST(Codes, ClosedFormCoefficientsMatchNumericalIntegration) {
  // Independent check: midpoint-rule integral of the waveform (error O(jumps / K)).
  const Code sq = square_code(10e6, 0.3);
  Code ch = chip_code(chips_from_string("0101110110001111100110100100001"), 31 * 10e6);
  ch.low = -1;
  ch.high = 1;
  const int K = 31 * 3000;
  for (const Code* c : std::vector<const Code*>{&sq, &ch})
    for (int m = -7; m <= 7; ++m) {
      const auto a = code_coefficient(*c, m), b = numeric_coefficient(*c, m, K);
      EXPECT_NEAR(std::abs(a - b), 0.0, 2e-4) << m;
    }
  // Sinusoid: (1 + cos)/2 -> 1/2, 1/4, 1/4 exactly.
  const Code sn = sinusoid_code(20e6);
  EXPECT_DOUBLE_EQ(code_coefficient(sn, 0).real(), 0.5);
  EXPECT_DOUBLE_EQ(code_coefficient(sn, 1).real(), 0.25);
  EXPECT_DOUBLE_EQ(std::abs(code_coefficient(sn, 2)), 0.0);
}

TEST(Codes, Parseval) {
  // sum_m |c_m|^2 = (1/T) int x^2 dt. For a 0/1 chip code: (#ones)/N; tail beyond M ~ 1/(pi^2 M) * mean.
  const Code ch = chip_code(chips_from_string("0101110110001111100110100100001"), 1e9);
  double s = 0;
  const int M = 20000;
  for (int m = -M; m <= M; ++m) s += std::norm(code_coefficient(ch, m));
  EXPECT_NEAR(s, 16.0 / 31.0, 1e-4);
  // Square, duty d: sum = d. Tail bound 2 sum_{m>M} 1/(pi m)^2 <= 2/(pi^2 M) = 1e-5.
  const Code sq = square_code(1e6, 0.25);
  s = 0;
  for (int m = -M; m <= M; ++m) s += std::norm(code_coefficient(sq, m));
  EXPECT_NEAR(s, 0.25, 1.1e-5);
}

TEST(Codes, SquareWaveHasTheOddOneOverMSeries) {
  // 50 % square: c_m = sin(pi m / 2)/(pi m) e^{-j pi m/2}: |c_m| = 1/(pi |m|) for odd m, 0 for even m != 0.
  const Code sq = square_code(1e6, 0.5);
  for (int m = 1; m <= 9; ++m) {
    const double expect = (m % 2) ? 1.0 / (tof::kPi * m) : 0.0;
    EXPECT_NEAR(std::abs(code_coefficient(sq, m)), expect, 1e-15) << m;
  }
  // phi-hat of a sinusoid code has a single harmonic (m = 0 aside).
  const auto ph = phi_hat(self_correlation(sinusoid_code(1e6)), 5);
  for (int m = 2; m <= 5; ++m) EXPECT_EQ(std::abs(ph[5 + m]), 0.0);
  EXPECT_GT(std::abs(ph[6]), 0.0);
}

TEST(Phi, SquareFiftyPercentIsATriangle) {
  // p = r = 0/1 square of duty 1/2, p normalised to mean 1 (p~ = 2 p):
  // phi(s) = 2 * overlap / T = 2 (1/2 - |s|/T) = 1 - 2|s|/T for |s| <= T/2 (closed form).
  const double T = 1e-7;
  const auto spec = self_correlation(square_code(1.0 / T, 0.5));
  for (int k = -50; k <= 50; ++k) {
    const double s = T * k / 100.0;
    EXPECT_NEAR(phi_exact(spec, s), 1.0 - 2.0 * std::abs(s) / T, 1e-12) << k;
  }
  // Fourier series: triangle coefficients 4/(pi m)^2 * 1/2 ... check phi_hat_m = |c_m|^2 * 2 exactly.
  const auto ph = phi_hat(spec, 5);
  EXPECT_NEAR(ph[5].real(), 0.5, 1e-15);
  EXPECT_NEAR(ph[6].real(), 2.0 / (tof::kPi * tof::kPi), 1e-15);
  EXPECT_NEAR(std::abs(ph[7]), 0.0, 1e-15);
}

TEST(Phi, ZeroLagEqualsSumOfCoefficients) {
  // phi(0) = sum_m phi-hat_m (Fourier series at 0; Parseval for p = r): M-sequence, p~ = p / (16/31).
  // phi(0) = (1/T) int p^2 / mean(p) = 1 for 0/1 chips. Tail of the sum <= ~1/(pi^2 M).
  const auto spec = self_correlation(chip_code(chips_from_string("0101110110001111100110100100001"), 1e9));
  EXPECT_NEAR(phi_exact(spec, 0.0), 1.0, 1e-12);
  const auto ph = phi_hat(spec, 20000);
  double s = 0;
  for (const auto& v : ph) s += v.real();
  EXPECT_NEAR(s, 1.0, 2e-4);
  // Two-valued autocorrelation of the M-sequence (0/1 form): phi at chip lags k != 0 is
  // (1/N) #(a_n = a_{n+k} = 1) / (16/31) = 8/16 = 1/2.
  const double T = period_s(spec);
  for (int k = 1; k < 31; ++k) EXPECT_NEAR(phi_exact(spec, T * k / 31), 0.5, 1e-12) << k;
}

TEST(Phi, ClosedFormPhiHatMatchesFftOfSampledPhi) {
  // Independent route: sample phi exactly (overlap integrals) at K points and take the DFT; phi is
  // continuous and piecewise linear, so the DFT error is O(m^2/K^2).
  Code ref = chip_code(chips_from_string("0101110110001111100110100100001"), 31e7);
  ref.low = -1;
  CorrelationSpec spec;
  spec.illumination = chip_code(chips_from_string("0101110110001111100110100100001"), 31e7);
  spec.reference = ref;
  spec.modulation_contrast = 0.75;
  const double T = period_s(spec);
  const int K = 31 * 64, M = 12;
  std::vector<double> phi(K);
  for (int k = 0; k < K; ++k) phi[k] = phi_exact(spec, T * k / K);
  const auto ph = phi_hat(spec, M);
  for (int m = -M; m <= M; ++m) {
    std::complex<double> acc = 0;
    for (int k = 0; k < K; ++k) acc += phi[k] * std::polar(1.0, -tof::kTwoPi * m * k / K);
    acc /= static_cast<double>(K);
    EXPECT_NEAR(std::abs(acc - ph[m + M]), 0.0, 2e-5) << m;
  }
  // And the series evaluated with many harmonics approaches the exact phi (error ~ 1/M).
  const auto ph_big = phi_hat(spec, 3000);
  for (int k = 0; k < 10; ++k) {
    const double t = T * (k + 0.37) / 10.0;
    EXPECT_NEAR(phi_from_coefficients(ph_big, T, t), phi_exact(spec, t), 2e-3);
  }
}

TEST(Phi, LowPassAttenuatesHarmonicsAsAFirstOrderFilter) {
  // G(f) = 1 / (1 + j f / fc) on each side: |phi-hat_m| = |c_m|^2/c_0 / (1 + (f/fc)^2) for p = r.
  auto spec = self_correlation(square_code(20e6, 0.5));
  spec.illumination_response.bandwidth_hz = 40e6;
  spec.demodulation_response = response_from_rise_time(std::log(9.0) / (tof::kTwoPi * 40e6));
  EXPECT_NEAR(spec.demodulation_response.bandwidth_hz, 40e6, 1e-3);
  const auto ph = phi_hat(spec, 3);
  const double c1 = 1.0 / tof::kPi;
  EXPECT_NEAR(std::abs(ph[4]), c1 * c1 / 0.5 / (1.0 + 0.25), 1e-14);
  const double c3 = 1.0 / (3 * tof::kPi);
  EXPECT_NEAR(std::abs(ph[6]), c3 * c3 / 0.5 / (1.0 + 2.25), 1e-14);
  EXPECT_FALSE(phi_has_closed_form(spec));
  // Filtered phi from the series is smooth and keeps its mean (phi-hat_0 unchanged = 1/2).
  const auto tab = tabulate_phi(spec, 1024, 512);
  double mean = 0;
  for (double v : tab.values) mean += v;
  EXPECT_NEAR(mean / 1024, 0.5, 1e-9);
}

TEST(Phi, TableInterpolatesExactlyOnAChipGrid) {
  // Piecewise-linear phi with breakpoints on the table grid (L = 8 N): interpolation is exact.
  const auto spec = self_correlation(chip_code(chips_from_string("0101110110001111100110100100001"), 1e9));
  const auto tab = tabulate_phi(spec, 31 * 8);
  for (int k = 0; k < 100; ++k) {
    const double t = period_s(spec) * (k * 0.0173 - 0.4);
    EXPECT_NEAR(tab(t), phi_exact(spec, t), 1e-12);
  }
  // max slope: phi drops from 1 to 1/2 over one chip (T/31): slope 0.5 * 31 / T.
  EXPECT_NEAR(tab.max_abs_slope, 0.5 * 31 / period_s(spec), 1e-6 * 31 / period_s(spec));
}

TEST(Codes, RejectsBadCodes) {
  EXPECT_THROW(validate(square_code(1e6, 1.0)), std::invalid_argument);
  Code c = sinusoid_code(1e6);
  c.period_s = -1;
  EXPECT_THROW(validate(c), std::invalid_argument);
  CorrelationSpec s = self_correlation(sinusoid_code(1e6));
  s.reference.period_s *= 2;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = self_correlation(sinusoid_code(1e6));
  s.illumination.low = -1;
  s.illumination.high = 1;  // mean 0: not an optical power
  EXPECT_THROW(validate(s), std::invalid_argument);
}

}  // namespace
