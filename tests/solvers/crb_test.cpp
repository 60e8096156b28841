#include "tof/solvers/crb.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "synth.h"
#include "tof/conventions.h"
#include "tof/solvers/solve.h"

namespace tof::solvers {
namespace {

using test::cd;

TEST(Crb, SingleReturnMatchesClosedForm) {
  // Closed form (docs/solvers.md): std(r) = c sigma / (4 pi |a| sqrt(2 sum (f - fbar)^2)),
  // the Schur complement of the amplitude block of the 3x3 Fisher matrix; the general code
  // inverts the full matrix numerically. Non-uniform list, complex amplitude.
  const std::vector<double> f = {16e6, 80e6, 120e6, 37e6, 51e6};
  const double sigma = 0.02;
  const cd a = std::polar(0.7, 2.1);
  const auto crb = range_crb(f, std::vector<double>{2.3}, std::vector<cd>{a}, sigma);
  ASSERT_EQ(crb.size(), 1u);
  double mean = 0, s = 0;
  for (double v : f) mean += v / f.size();
  for (double v : f) s += (v - mean) * (v - mean);
  const double expected = kSpeedOfLight * sigma / (4 * kPi * 0.7 * std::sqrt(2 * s));
  EXPECT_NEAR(crb[0], expected, 1e-9 * expected);
  EXPECT_NEAR(range_crb_single(f, 0.7, sigma), expected, 1e-12 * expected);
  // The K = 1 bound does not depend on the range.
  EXPECT_NEAR(range_crb(f, std::vector<double>{7.9}, std::vector<cd>{a}, sigma)[0], expected, 1e-9 * expected);
}

TEST(Crb, ReducesToThesisSection442) {
  // Thesis sec. 4.4.2: N real samples over one period T of y_n = beta phi(nTs - t0) + e_n,
  // e_n ~ N(0, sigma^2), phi(t) = sum_{|m|<=M} phi_m exp(j m w0 t): var(t0) >= sigma^2 /
  // (beta^2 N w0^2 S), S = sum m^2 |phi_m|^2, i.e. Delta t0 / T >= 1 / (2 pi sqrt(S N PSNR)).
  // The N-point DFT maps the samples to Y_m = N beta phi_m exp(-j m w0 t0) + E_m; by Parseval
  // the real-sample Fisher information equals that of 2M+1 complex observations with noise
  // variance 2 N sigma^2 (docs/solvers.md). So: gains phi_m, frequencies m / T,
  // |a| = N beta, noise std sqrt(2N) sigma, and tau = 2 r / c.
  const int M = 29, N = 59;  // thesis sec. 4.4.1: Omega = 29, N = 59
  const double T = 50e-9, beta = 0.8, sigma = 0.05;
  std::vector<double> f;
  std::vector<cd> g;
  double S = 0;
  for (int m = -M; m <= M; ++m) {
    f.push_back(m / T);
    const double phim = 1.0 / (1.0 + 0.1 * m * m);  // real, even: a real correlation phi
    g.push_back(cd(phim, 0));
    S += m * m * phim * phim;
  }
  const auto crb =
      range_crb(f, std::vector<double>{1.7}, std::vector<cd>{cd(N * beta, 0)}, std::sqrt(2.0 * N) * sigma, g);
  ASSERT_EQ(crb.size(), 1u);
  const double std_t0 = 2.0 * crb[0] / kSpeedOfLight;
  const double psnr = beta * beta / (sigma * sigma);
  const double thesis = T / (2 * kPi * std::sqrt(S * N * psnr));
  EXPECT_NEAR(std_t0, thesis, 1e-9 * thesis);
}

TEST(Crb, DegenerateInputsGiveEmpty) {
  const std::vector<double> f = {10e6, 20e6, 30e6, 40e6, 50e6};
  EXPECT_TRUE(range_crb(f, std::vector<double>{1, 1}, std::vector<cd>{1, 1}, 0.1).empty());  // coincident
  EXPECT_TRUE(range_crb(f, std::vector<double>{1}, std::vector<cd>{0}, 0.1).empty());        // zero amplitude
  EXPECT_TRUE(range_crb(f, std::vector<double>{1}, std::vector<cd>{1}, 0).empty());          // sigma = 0
  EXPECT_TRUE(range_crb(f, std::vector<double>{1, 2}, std::vector<cd>{1}, 0.1).empty());     // sizes
}

TEST(Crb, DependsOnAmplitudeOverSigmaOnly) {
  // J scales as |a|^2 / sigma^2 in the range block and 1 / sigma^2 in the amplitude block
  // (Kay 1993 eq. 15.52), so the range bound is invariant under (a, sigma) -> (s a, s sigma).
  // Scales 1e-9 and 1e9 put J's entries 36 orders of magnitude apart, where an unscaled
  // relative pivot threshold would call it singular.
  const std::vector<double> f = {20e6, 40e6, 60e6, 80e6, 100e6, 120e6, 140e6};
  const std::vector<double> r = {1.0, 1.9, 3.4};
  const std::vector<cd> a = {cd(1, 0), std::polar(0.6, 0.4), std::polar(0.3, -1.0)};
  const auto ref = range_crb(f, r, a, 0.01);
  ASSERT_EQ(ref.size(), 3u);
  for (double sc : {1e-9, 1e-3, 1e3, 1e9}) {
    std::vector<cd> as;
    for (const cd& v : a) as.push_back(v * sc);
    const auto b = range_crb(f, r, as, 0.01 * sc);
    ASSERT_EQ(b.size(), 3u) << "scale " << sc;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(b[k], ref[k], 1e-9 * ref[k]) << "scale " << sc << " return " << k;
  }
}

// Monte Carlo range variance of a method over `trials` noisy pixels (fixed seed).
std::vector<double> mc_variance(Method meth, const std::vector<double>& f, const std::vector<double>& r,
                                const std::vector<cd>& a, double sigma, int trials, std::uint64_t seed) {
  SolverSettings s;
  s.method = meth;
  s.K = static_cast<int>(r.size());
  const PixelSolver ps(f, s);
  std::mt19937_64 rng(seed);
  std::vector<double> acc(r.size(), 0.0);
  const auto clean = test::synth(f, r, a);
  for (int t = 0; t < trials; ++t) {
    auto m = clean;
    test::add_noise(m, sigma, rng);
    const PixelResult res = ps.solve(m);
    EXPECT_EQ(res.K, static_cast<int>(r.size()));
    if (res.K != static_cast<int>(r.size())) return {};
    for (std::size_t k = 0; k < r.size(); ++k) acc[k] += (res.ranges[k] - r[k]) * (res.ranges[k] - r[k]) / trials;
  }
  return acc;
}

TEST(Crb, MatrixPencilApproachesTheBoundAtHighSnr) {
  // 21 frequencies 20..220 MHz, |a| = 1, sigma = 0.01 (40 dB per frequency). Matrix pencil is
  // not efficient, but close: its MSE must lie in [0.8, 2] x CRB^2 (0.8: the MC error of 2000
  // trials is ~3 %, and nothing unbiased beats the bound).
  const std::vector<double> f = test::uniform_frequencies(20e6, 10e6, 21);
  const std::vector<double> r = {3.21};
  const std::vector<cd> a = {std::polar(1.0, 0.4)};
  const double sigma = 0.01;
  const double bound = range_crb(f, r, a, sigma)[0];
  const auto var = mc_variance(Method::MPencil, f, r, a, sigma, 2000, 7);
  ASSERT_EQ(var.size(), 1u);
  const double ratio = var[0] / (bound * bound);
  EXPECT_GT(ratio, 0.8);
  EXPECT_LT(ratio, 2.0);
  RecordProperty("mpencil_mse_over_crb2", std::to_string(ratio));
}

TEST(Crb, NlsIsEfficientWithinTenPercent) {
  // NLS is the ML estimator here; at 40 dB its MSE is the CRB (within 10 %). Two
  // returns 2 resolution cells apart; 4000 trials give a ~2.2 % MC std on the variance.
  const std::vector<double> f = test::uniform_frequencies(20e6, 10e6, 21);
  const std::vector<double> r = {3.21, 4.83};
  const std::vector<cd> a = {std::polar(1.0, 0.4), std::polar(0.7, -1.0)};
  const double sigma = 0.01;
  const auto bound = range_crb(f, r, a, sigma);
  ASSERT_EQ(bound.size(), 2u);
  const auto var = mc_variance(Method::Nls, f, r, a, sigma, 4000, 8);
  ASSERT_EQ(var.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const double ratio = var[k] / (bound[k] * bound[k]);
    EXPECT_NEAR(ratio, 1.0, 0.1) << "return " << k;
    RecordProperty("nls_mse_over_crb2_" + std::to_string(k), std::to_string(ratio));
  }
}

}  // namespace
}  // namespace tof::solvers
