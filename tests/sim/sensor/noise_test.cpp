// Radiometry and noise (docs/sensor.md). Statistical tests use fixed seeds; tolerances are stated
// in standard errors so that a correct sampler fails with probability < 1e-6 per check.
#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "sim/sensor/noise.h"
#include "tof/conventions.h"

namespace {

using namespace tof::sensor;

TEST(Radiometry, CameraEquationWithCamSimDefaults) {
  // Hand evaluation (python) of pi/(4 N^2) A t QE lambda/(h c) for N = 1.2, A = (12 um)^2, t = 1 ms,
  // QE 0.8, 880 nm: 278346.5278 electrons per W m^-2 sr^-1.
  const SensorSettings s;
  EXPECT_NEAR(electrons_per_radiance(s), 278346.5278, 1e-3);
  // Indoor preset: ToFSim 1e6 photons/s/pixel x 1 ms x QE 0.8 = 800 electrons.
  SensorSettings a;
  a.ambient = AmbientPreset::Indoor;
  EXPECT_NEAR(ambient_electrons(a), 800.0, 1e-9);
  // Sunlight: 10 W/m^2 on albedo 0.5 -> L = 5/pi; electrons = L * 278346.5 (same camera equation).
  a.ambient = AmbientPreset::Sunlight;
  EXPECT_NEAR(ambient_electrons(a), 5.0 / tof::kPi * 278346.5278, 1e-2);
  // Emitter: 2 W into 1 sr is 2 W/sr; rendered at 0.5 W/sr -> radiance x 4.
  a.emitter_power_w = 2.0;
  EXPECT_DOUBLE_EQ(radiance_scale(a, 0.5), 4.0);
  // cos^4 falloff: a pixel 1 focal length off axis (45 deg) gets cos^4 = 1/4.
  a.focal_length_m = 10 * a.pixel_pitch_m;
  EXPECT_NEAR(pixel_falloff(a, 30, 9, 41, 19), 0.25, 1e-12);  // dx = 10 pitch, dy = 0
  EXPECT_EQ(adc_gain(s), 100000.0 / 4095.0);
  EXPECT_EQ(saturation_code(s), 4095);
}

TEST(Noise, MeanAndVarianceMatchPoissonPlusRead) {
  // Expected: mean = e, variance = e + read^2 (Poisson + independent Gaussian). Standard errors:
  // mean sqrt(var/n); sample variance sqrt((kappa4 + 2 var^2)/n) with kappa4 = e (Poisson fourth
  // cumulant). Tolerance 5 standard errors.
  SensorSettings s;
  s.full_well_e = 1e9;  // no clipping here
  const std::size_t n = 40000;
  for (double e : {0.7, 6.0, 45.0, 3000.0}) {
    std::vector<float> sig(n, static_cast<float>(e));
    const auto f = apply_noise(sig.data(), 1, n, 0.0, nullptr, s, 1234);
    double m = 0, v = 0;
    for (float x : f.noisy_e) m += x;
    m /= n;
    for (float x : f.noisy_e) v += (x - m) * (x - m);
    v /= (n - 1);
    const double var = e + 400.0;
    EXPECT_NEAR(m, e, 5 * std::sqrt(var / n)) << e;
    EXPECT_NEAR(v, var, 5 * std::sqrt((e + 2 * var * var) / n)) << e;
  }
}

TEST(Noise, PoissonSamplerPassesChiSquare) {
  // Pure Poisson (read noise 0) at means on both sampler branches (multiplication < 10, PTRS >= 10).
  // Pearson chi-square over cells with expected count >= 20 (tails pooled); threshold
  // df + 6 sqrt(2 df) (chi-square mean df, sd sqrt(2 df)).
  SensorSettings s;
  s.read_noise_e = 0;
  s.full_well_e = 1e9;
  const std::size_t n = 50000;
  for (double lam : {3.0, 30.0, 400.0}) {
    std::vector<float> sig(n, static_cast<float>(lam));
    const auto f = apply_noise(sig.data(), n, 1, 0.0, nullptr, s, 99);
    const int K = static_cast<int>(lam + 12 * std::sqrt(lam) + 20);
    std::vector<double> obs(K + 1, 0.0), pmf(K + 1, 0.0);
    for (float x : f.noisy_e) obs[std::min<int>(K, static_cast<int>(x))] += 1;
    double tail = 1.0;
    for (int k = 0; k < K; ++k) {
      pmf[k] = std::exp(-lam + k * std::log(lam) - std::lgamma(k + 1.0));
      tail -= pmf[k];
    }
    pmf[K] = tail;
    double chi2 = 0, eo = 0, ee = 0;
    int df = -1;
    for (int k = 0; k <= K; ++k) {
      eo += obs[k];
      ee += n * pmf[k];
      if (ee >= 20) {  // close a cell once it expects >= 20 counts
        chi2 += (eo - ee) * (eo - ee) / ee;
        eo = ee = 0;
        ++df;
      }
    }
    if (ee > 0) chi2 += (eo - ee) * (eo - ee) / std::max(ee, 1e-300);
    EXPECT_LT(chi2, df + 6 * std::sqrt(2.0 * df)) << "lambda " << lam << " df " << df;
    EXPECT_GT(df, 5);
  }
}

TEST(Noise, PhaseStdOnAPlaneMatchesShotNoisePrediction) {
  // Four buckets c_q = B + A cos(theta_q - phi) electrons (B = 20000, A = 6000, phi = 1.1), read
  // noise 20 e-. Prediction: var(phi) = (sin^2 Var I + cos^2 Var Q) / (4 A^2) with I = c0 - c2,
  // Q = c1 - c3, Var I = Var Q = 2 B + 2 r^2 -> sigma_phi = sqrt((B + r^2) / (2 A^2)).
  // Within 10 % over 2000 draws (standard error of a std estimate: 1/sqrt(2*2000) = 1.6 %).
  SensorSettings s;
  const double B = 20000, A = 6000, phi = 1.1;
  const std::size_t draws = 2000;
  std::vector<float> sig(4 * draws);
  for (int q = 0; q < 4; ++q)
    for (std::size_t d = 0; d < draws; ++d)
      sig[q * draws + d] = static_cast<float>(B + A * std::cos(q * tof::kPi / 2 - phi));
  const auto f = apply_noise(sig.data(), 4, draws, 0.0, nullptr, s, 7);
  double m = 0, v = 0;
  std::vector<double> est(draws);
  for (std::size_t d = 0; d < draws; ++d) {
    const auto c = [&](int q) { return static_cast<double>(f.noisy_e[q * draws + d]); };
    est[d] = std::atan2(c(1) - c(3), c(0) - c(2));
    m += est[d];
  }
  m /= draws;
  for (double e : est) v += (e - m) * (e - m);
  const double sd = std::sqrt(v / (draws - 1)), predicted = std::sqrt((B + 400.0) / (2 * A * A));
  EXPECT_NEAR(sd / predicted, 1.0, 0.10);
  EXPECT_NEAR(m, phi, 5 * predicted / std::sqrt(draws));
  std::printf("phase std %.5g rad, predicted %.5g rad (ratio %.4f)\n", sd, predicted, sd / predicted);
}

TEST(Noise, SaturationFlaggedExactlyWhereCleanExceedsFullWell) {
  // Expected: flag bit 1 iff clean > full well (here signal + ambient 500 + dark 1e5 * 1e-3 = 100).
  SensorSettings s;
  s.dark_current_e_per_s = 1e5;
  s.adc_bits = 11;
  s.saturation_code = 32767;
  std::vector<float> sig;
  for (int k = -50; k <= 50; ++k) sig.push_back(static_cast<float>(100000.0 - 600.0 + k * 0.5));
  const auto f = apply_noise(sig.data(), 1, sig.size(), 500.0, nullptr, s, 3);
  for (std::size_t i = 0; i < sig.size(); ++i) {
    const bool over = static_cast<double>(sig[i]) + 600.0 > 100000.0;
    EXPECT_EQ((f.flags[i] & kFlagSaturated) != 0, over) << i;
    if (over) {
      EXPECT_EQ(f.dn[i], 32767.0f);
    }
    EXPECT_LE(f.noisy_e[i], 100000.0f);
    EXPECT_LE(f.dn[i] == 32767.0f ? 0.0f : f.dn[i], 2047.0f);
  }
}

TEST(Noise, DeterministicFromTheSeed) {
  // Same seed -> same bytes; another seed -> different; a sample's value depends only on (seed,
  // sample, pixel): the first P values of a wider image equal the narrow image's values.
  SensorSettings s;
  std::vector<float> sig(3 * 64, 1234.5f);
  const auto a = apply_noise(sig.data(), 3, 64, 10.0, nullptr, s, 42);
  const auto b = apply_noise(sig.data(), 3, 64, 10.0, nullptr, s, 42);
  const auto c = apply_noise(sig.data(), 3, 64, 10.0, nullptr, s, 43);
  EXPECT_EQ(std::memcmp(a.noisy_e.data(), b.noisy_e.data(), a.noisy_e.size() * 4), 0);
  EXPECT_EQ(std::memcmp(a.dn.data(), b.dn.data(), a.dn.size() * 4), 0);
  EXPECT_NE(std::memcmp(a.noisy_e.data(), c.noisy_e.data(), a.noisy_e.size() * 4), 0);
  const auto one = apply_noise(sig.data(), 1, 10, 10.0, nullptr, s, 42);
  for (int p = 0; p < 10; ++p) EXPECT_EQ(one.noisy_e[p], a.noisy_e[p]);
  std::vector<float> bad(1, -1.0f);
  EXPECT_THROW(apply_noise(bad.data(), 1, 1, 0.0, nullptr, s, 1), std::invalid_argument);
  SensorSettings q;
  q.quantum_efficiency = 1.5;
  EXPECT_THROW(validate(q), std::invalid_argument);
}

}  // namespace
