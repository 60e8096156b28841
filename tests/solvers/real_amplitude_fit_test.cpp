// refine_real_amplitudes (real_amplitude_fit.h) against the mathematics of its cost, computed here:
// C(r, beta) = sum_m w_m |b_m - sum_k beta_k exp(-j w1 m r_k)|^2 with the M-sequence's weights.
#include "tof/solvers/real_amplitude_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "synth.h"
#include "tof/conventions.h"

namespace tof::solvers {
namespace {

using cd = std::complex<double>;
constexpr int kM = test::kOmega;                               // m = 1..29
const double kW1 = 2.0 * kTwoPi / (kSpeedOfLight * test::kT);  // rad per metre, first harmonic
const double kPeriod = 0.5 * kSpeedOfLight * test::kT;         // 7.49 m

std::vector<double> weights() {
  const auto phi = test::mseq_phi_hat();
  std::vector<double> w;
  for (int m = 1; m <= kM; ++m) w.push_back(std::norm(phi[test::kOmega + m]));
  const double wmax = *std::max_element(w.begin(), w.end());
  for (double& v : w) v /= wmax;
  return w;
}

std::vector<cd> model(const std::vector<double>& r, const std::vector<double>& beta) {
  std::vector<cd> b(kM, 0);
  for (int m = 1; m <= kM; ++m)
    for (std::size_t k = 0; k < r.size(); ++k) b[m - 1] += beta[k] * std::polar(1.0, -kW1 * m * r[k]);
  return b;
}

double cost(const std::vector<cd>& b, const std::vector<double>& w, const std::vector<double>& r,
            const std::vector<double>& beta) {
  const auto mu = model(r, beta);
  double c = 0;
  for (int m = 0; m < kM; ++m) c += w[m] * std::norm(b[m] - mu[m]);
  return c;
}

// Profile cost: beta by real weighted least squares for fixed ranges.
std::vector<double> best_beta(const std::vector<cd>& b, const std::vector<double>& w, const std::vector<double>& r) {
  const int K = static_cast<int>(r.size());
  Eigen::MatrixXd V(2 * kM, K);
  Eigen::VectorXd y(2 * kM);
  for (int m = 1; m <= kM; ++m) {
    const double s = std::sqrt(w[m - 1]);
    y(2 * (m - 1)) = s * b[m - 1].real();
    y(2 * (m - 1) + 1) = s * b[m - 1].imag();
    for (int k = 0; k < K; ++k) {
      const cd z = std::polar(1.0, -kW1 * m * r[k]);
      V(2 * (m - 1), k) = s * z.real();
      V(2 * (m - 1) + 1, k) = s * z.imag();
    }
  }
  const Eigen::VectorXd x = V.colPivHouseholderQr().solve(y);
  return std::vector<double>(x.data(), x.data() + K);
}

// An independent minimiser: cyclic coordinate descent on the profile cost, golden-section search
// for each range in [r - h, r + h] (h shrinking), until no range moves by 1e-10 m.
std::vector<double> reference_minimum(const std::vector<cd>& b, const std::vector<double>& w, std::vector<double> r) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double h = 0.05;
  for (int sweep = 0; sweep < 400; ++sweep) {
    double moved = 0;
    for (std::size_t k = 0; k < r.size(); ++k) {
      auto f = [&](double x) {
        auto rr = r;
        rr[k] = x;
        return cost(b, w, rr, best_beta(b, w, rr));
      };
      double lo = r[k] - h, hi = r[k] + h;
      double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), f1 = f(x1), f2 = f(x2);
      while (hi - lo > 1e-12) {
        if (f1 < f2) {
          hi = x2;
          x2 = x1;
          f2 = f1;
          x1 = hi - g * (hi - lo);
          f1 = f(x1);
        } else {
          lo = x1;
          x1 = x2;
          f1 = f2;
          x2 = lo + g * (hi - lo);
          f2 = f(x2);
        }
      }
      const double x = 0.5 * (lo + hi);
      if (f(x) < f(r[k])) {
        moved = std::max(moved, std::abs(x - r[k]));
        r[k] = x;
      }
    }
    h = std::max(1e-6, std::min(h, 4 * moved));
    if (moved < 1e-10) break;
  }
  return r;
}

PixelResult start(const std::vector<double>& r, const std::vector<double>& beta) {
  PixelResult p;
  p.K = static_cast<int>(r.size());
  p.ranges = r;
  for (double v : beta) p.amplitudes.push_back(cd(v, 0.1 * v));  // the imaginary part is ignored
  return p;
}

TEST(RealAmplitudeFit, NoiseFreeConvergesToTheTruthFromAPerturbedStart) {
  const auto w = weights();
  const std::vector<double> R = {0.4137, 2.0061, 3.8752, 5.5109}, B = {0.5, 0.8, 1.0, 0.35};
  for (int K = 1; K <= 4; ++K) {
    const std::vector<double> r(R.begin(), R.begin() + K), beta(B.begin(), B.begin() + K);
    const auto b = model(r, beta);
    std::vector<double> r0 = r, b0 = beta;
    for (int k = 0; k < K; ++k) {
      r0[k] += (k % 2 ? -1 : 1) * 0.03;  // ~ 1/9 of a resolution cell c T / (2 M) = 0.26 m
      b0[k] *= 0.8;
    }
    PixelResult res = start(r0, b0);
    RealFitStats st;
    ASSERT_TRUE(refine_real_amplitudes(b, w, kW1, kPeriod, 18, res, &st)) << K;
    for (int k = 0; k < K; ++k) {
      EXPECT_NEAR(res.ranges[k], r[k], 1e-9 * kPeriod) << K << " " << k;
      EXPECT_NEAR(res.amplitudes[k].real(), beta[k], 1e-9) << K << " " << k;
      EXPECT_EQ(res.amplitudes[k].imag(), 0.0);
    }
    EXPECT_LT(res.residual, 1e-8);
  }
}

TEST(RealAmplitudeFit, NoisyFitIsTheWeightedCostMinimumAndNewtonConvergesInFewSteps) {
  // Three returns R / 10 apart or more, b_m noise CN(0, s^2 / w_m) (white sample noise divided by
  // phi-hat_m, eq. 4.12); the start is the truth plus a range error of about 3 standard errors
  // (roughly where the matrix pencil lands). The fit must reach the minimum an independent
  // minimiser finds (to 0.1 of the range's standard error, estimated as the spread over trials)
  // and, since Newton converges quadratically, in at most 4 linear solves on average.
  const auto w = weights();
  const std::vector<double> r = {0.71, 1.93, 4.42}, beta = {1.0, 0.6, 0.45};
  const auto clean = model(r, beta);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0, 1);
  const double s = 0.06;
  const int trials = 60;
  std::vector<std::vector<double>> fits, refs;
  double iterations = 0, gauss_newton = 0;
  for (int t = 0; t < trials; ++t) {
    auto b = clean;
    for (int m = 0; m < kM; ++m) b[m] += cd(n01(rng), n01(rng)) * (s / std::sqrt(2.0 * w[m]));
    std::vector<double> r0 = r;
    for (double& v : r0) v += 0.01 * n01(rng);
    PixelResult res = start(r0, beta);
    RealFitStats st;
    ASSERT_TRUE(refine_real_amplitudes(b, w, kW1, kPeriod, kM, res, &st));
    iterations += st.iterations;
    gauss_newton += st.gauss_newton;
    fits.push_back(res.ranges);
    refs.push_back(reference_minimum(b, w, r0));
    // Its residual is the model's over m = 1..M at the returned parameters.
    std::vector<double> bb;
    for (const cd& a : res.amplitudes) bb.push_back(a.real());
    EXPECT_NEAR(res.residual * res.residual, cost(b, std::vector<double>(kM, 1.0), res.ranges, bb), 1e-12);
  }
  for (int k = 0; k < 3; ++k) {
    double spread = 0, dev = 0;
    for (int t = 0; t < trials; ++t) {
      spread += (refs[t][k] - r[k]) * (refs[t][k] - r[k]) / trials;
      dev = std::max(dev, std::abs(fits[t][k] - refs[t][k]));
    }
    spread = std::sqrt(spread);
    std::printf("return %d: standard error %.3g m, largest |fit - reference minimum| %.3g m (%.3f of it)\n", k, spread,
                dev, dev / spread);
    EXPECT_LT(dev, 0.1 * spread) << k;
  }
  std::printf("mean linear solves %.2f, Gauss-Newton fallbacks %.2f per pixel\n", iterations / trials,
              gauss_newton / trials);
  EXPECT_LE(iterations / trials, 4.0);
}

TEST(RealAmplitudeFit, RefusesWhatItCannotFit) {
  const auto w = weights();
  const auto b = model({1.0}, {1.0});
  PixelResult res = start({1.0}, {1.0});
  res.K = 0;
  EXPECT_FALSE(refine_real_amplitudes(b, w, kW1, kPeriod, kM, res));
  res = start(std::vector<double>(15, 1.0), std::vector<double>(15, 1.0));  // M = 29 < 2K + 1
  EXPECT_FALSE(refine_real_amplitudes(b, w, kW1, kPeriod, kM, res));
  res = start({std::nan("")}, {1.0});
  EXPECT_FALSE(refine_real_amplitudes(b, w, kW1, kPeriod, kM, res));
  res = start({1.0}, {1.0});
  EXPECT_FALSE(refine_real_amplitudes(b, std::vector<double>(3, 1.0), kW1, kPeriod, kM, res));  // |w| != |b|
}

}  // namespace
}  // namespace tof::solvers
