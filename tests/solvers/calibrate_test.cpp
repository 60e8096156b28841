// Correlation calibration (thesis sec. 4.4.1). Expected values: the phi-hat_m the data were
// generated from (the 31-chip M-sequence's chip autocorrelation, closed form below, written
// independently of the library), and the ranges of a synthetic K = 2 pixel.
#include "tof/solvers/calibrate.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synth.h"
#include "tof/conventions.h"
#include "tof/solvers/slo.h"

namespace tof::solvers {
namespace {

using cd = std::complex<double>;

using test::kMseq;
using test::kN;
using test::kOmega;
using test::kT;
using test::mseq_phi_hat;

// y_n = sum_k beta_k phi(n Ts - tau_k) + D (eq. 4.5), tau_k = 2 r_k / c.
std::vector<double> samples(const std::vector<double>& r, const std::vector<double>& beta, double D) {
  const auto phi = mseq_phi_hat();
  const double w0 = kTwoPi / kT, ts = kT / kN;
  std::vector<double> y(kN, D);
  for (int n = 0; n < kN; ++n)
    for (std::size_t k = 0; k < r.size(); ++k) {
      cd s = 0;
      for (int m = -kOmega; m <= kOmega; ++m)
        s += phi[m + kOmega] * std::polar(1.0, m * w0 * (n * ts - 2 * r[k] / kSpeedOfLight));
      y[n] += beta[k] * s.real();
    }
  return y;
}

TEST(Calibrate, RecoversPhiHatWithinNoiseThenSloRecoversRanges) {
  const int P = 16;
  const double r0 = 1.3, sigma = 1e-3;
  std::mt19937_64 rng(99);
  std::normal_distribution<double> g(0.0, sigma);
  std::vector<double> y;
  double mean_beta = 0;
  for (int p = 0; p < P; ++p) {
    const double beta = 0.5 + p / 16.0;  // per-pixel gain (reflectance, vignetting)
    mean_beta += beta / P;
    for (double v : samples({r0}, {beta}, 0.2)) y.push_back(v + g(rng));
  }
  const std::vector<double> ranges = {r0};
  const CorrelationCalibration cal = estimate_correlation(y, P, kN, kT, kT / kN, kOmega, ranges);
  ASSERT_EQ(cal.error, "");
  const auto truth = mseq_phi_hat();
  double tmax = 0;
  for (int m = 1; m <= kOmega; ++m) tmax = std::max(tmax, std::abs(truth[m + kOmega]));
  // Noise of a least-squares Fourier coefficient of N real samples: std sigma / sqrt(N) (complex,
  // N Ts = T), averaged over P pixels: sigma / sqrt(N P); in normalised units divided by the gain
  // mean_beta * tmax. Allow 6 std (59 coefficients).
  const double tol = 6 * sigma / std::sqrt(double(kN) * P) / (mean_beta * tmax);
  EXPECT_NEAR(cal.gain, mean_beta * tmax, 0.01 * mean_beta * tmax);
  for (int m = -kOmega; m <= kOmega; ++m) {
    if (m == 0) continue;
    EXPECT_NEAR(std::abs(cal.phi_hat[m + kOmega] - truth[m + kOmega] / tmax), 0.0, tol) << "m " << m;
  }
  EXPECT_NEAR(cal.residual, sigma * std::sqrt(1.0 - (2.0 * kOmega + 1) / kN), 0.2 * sigma);  // LS residual rms

  // slo with the calibrated code on a noiseless two-return pixel.
  CorrelationCode code;
  code.period_s = kT;
  code.sample_period_s = kT / kN;
  code.phi_hat = cal.phi_hat;
  SolverSettings s;
  s.method = Method::MPencil;
  s.K = 2;
  const SloSolver slo(code, kN, s);
  ASSERT_EQ(slo.error(), "");
  const PixelResult r = slo.solve(samples({0.9, 3.1}, {1.0, 0.7}, 0.1));
  ASSERT_EQ(r.K, 2);
  // Calibration noise ~ tol relative in phi-hat biases the ranges by ~ tol x resolution; 5 mm.
  EXPECT_NEAR(r.ranges[0], 0.9, 5e-3);
  EXPECT_NEAR(r.ranges[1], 3.1, 5e-3);
}

TEST(Calibrate, RefusesBadInputNamingTheField) {
  std::vector<double> y(kN, 1.0);
  const std::vector<double> r = {1.0};
  EXPECT_EQ(estimate_correlation(y, 1, kN, kT, kT / kN, 40, r).error.rfind("omega", 0), 0u);
  EXPECT_EQ(estimate_correlation(y, 1, kN, -1, kT / kN, 29, r).error.rfind("period_s", 0), 0u);
  EXPECT_EQ(estimate_correlation(y, 1, kN, kT, kT / kN, 29, r).error.rfind("samples", 0), 0u);  // flat
  y[3] = std::nan("");
  EXPECT_EQ(estimate_correlation(y, 1, kN, kT, kT / kN, 29, r).error.rfind("samples", 0), 0u);
}

}  // namespace
}  // namespace tof::solvers
