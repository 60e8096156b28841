// Parametric transient fit (thesis ch. 1 Example IV). Expected values: the scene parameters the
// data were generated from; the data come from the convolution integral of docs/conventions.md
// evaluated here by composite Simpson quadrature, independently of the library's erfc form.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "tof/conventions.h"
#include "tof/solvers/transient.h"

namespace tof::solvers {
namespace {

constexpr double kSigma = 50e-12, kDt = 20e-12;
constexpr int kT = 300;

// (h * psi)(t) for h of docs/conventions.md, psi(t) = exp(-t^2 / 2 sigma^2): spikes exactly, the tail
// integral_0^inf aS exp(-bS u) psi(t - tS - u) du by composite Simpson (40000 intervals). The
// integrand is a Gaussian in u of width sigma centred at mu = t - tS - bS sigma^2, so the
// integral is taken over [max(0, mu - 12 sigma), max(0, mu + 12 sigma) + 12 sigma]; what lies
// outside is below exp(-72) of the peak. Simpson error ~ (h b)^4 / 180 + (h / sigma)^4 / 180 < 1e-10 relative for b
// sigma <= 50.
double scene(double t, const std::vector<double>& ts, const std::vector<double>& as, double tS, double aS, double bS) {
  double v = 0;
  for (std::size_t k = 0; k < ts.size(); ++k) v += as[k] * std::exp(-std::pow(t - ts[k], 2) / (2 * kSigma * kSigma));
  if (aS != 0) {
    const int m = 40000;
    const double x = t - tS, mu = x - bS * kSigma * kSigma;
    const double lo = std::max(0.0, mu - 12 * kSigma), hi = std::max(0.0, mu + 12 * kSigma) + 12 * kSigma;
    const double h = (hi - lo) / m;
    double acc = 0;
    for (int i = 0; i <= m; ++i) {
      const double u = lo + i * h, w = (i == 0 || i == m) ? 1 : (i % 2 ? 4 : 2);
      acc += w * std::exp(-bS * u - std::pow(x - u, 2) / (2 * kSigma * kSigma));
    }
    v += aS * acc * h / 3;
  }
  return v;
}

std::vector<double> series(const std::vector<double>& ts, const std::vector<double>& as, double tS, double aS,
                           double bS) {
  std::vector<double> y(kT);
  for (int i = 0; i < kT; ++i) y[i] = scene(i * kDt, ts, as, tS, aS, bS);
  return y;
}

double t_of(double d) { return 2 * d / kSpeedOfLight; }

TEST(Transient, ClosedFormMatchesQuadratureAcrossDecays) {
  // b sigma from 0.01 (tail much longer than the PSF) to 50 (z >> 5: continued-fraction branch).
  for (double bs : {0.01, 0.3, 1.0, 4.0, 12.0, 50.0}) {
    const double b = bs / kSigma;
    for (double x : {-300e-12, -60e-12, 0.0, 40e-12, 200e-12, 1500e-12}) {
      const double ref = scene(1e-9 + x, {}, {}, 1e-9, 1.0, b);
      const double got = transient_model(1e-9 + x, kSigma, 0, 0, {}, {}, 1e-9, 1.0, b);
      EXPECT_NEAR(got, ref, 1e-9 * std::max(std::abs(ref), 1e-300) + 1e-300) << "b sigma " << bs << " x " << x;
    }
  }
}

// A noiseless fit with one return and a subsurface tail recovers every parameter to 1e-6
// relative (the data are exactly the model, eq. of ch. 1 Example IV).
void expect_exact_tail_fit(const TransientFit& f, double dD, double aD, double d1, double a1, double dS, double aS,
                           double bS) {
  ASSERT_EQ(f.status, Status::Ok);
  ASSERT_TRUE(f.subsurface);
  ASSERT_EQ(f.ranges.size(), 1u);
  EXPECT_NEAR(f.direct_range, dD, 1e-6 * dD);
  EXPECT_NEAR(f.direct_amplitude, aD, 1e-6 * aD);
  EXPECT_NEAR(f.ranges[0], d1, 1e-6 * d1);
  EXPECT_NEAR(f.amplitudes[0], a1, 1e-6 * a1);
  EXPECT_NEAR(f.subsurface_range, dS, 1e-6 * dS);
  EXPECT_NEAR(f.subsurface_amplitude, aS, 1e-6 * aS);
  EXPECT_NEAR(f.subsurface_decay, bS, 1e-6 * bS);
}

TEST(Transient, NoiselessWithSubsurfaceRecoversEveryParameter) {
  // aS is a density (per second, docs/conventions.md): aS / bS = 0.3 is the tail's area in
  // amplitude-seconds, i.e. ~ 0.3 x the area of a unit spike / (sigma sqrt(2 pi)).
  const double dD = 0.15, d1 = 0.45, aD = 1.0, a1 = 0.5, bS = 1 / 200e-12, aS = 0.3 * bS;
  const auto y = series({t_of(dD), t_of(d1)}, {aD, a1}, t_of(dD), aS, bS);
  TransientSettings s;
  s.K = 1;
  const TransientFit f = fit_transient(y, 0.0, kDt, kSigma, s);
  expect_exact_tail_fit(f, dD, aD, d1, a1, dD, aS, bS);
}

TEST(Transient, NoiselessFreeOnsetRecoversEveryParameter) {
  // aS is a density (per second, docs/conventions.md): aS / bS = 0.3 is the tail's area in
  // amplitude-seconds, i.e. ~ 0.3 x the area of a unit spike / (sigma sqrt(2 pi)).
  const double dD = 0.15, d1 = 0.45, aD = 1.0, a1 = 0.5, bS = 1 / 200e-12, aS = 0.3 * bS,
               dS = 0.18;  // onset 0.2 ns = 4 sigma behind the direct spike
  const auto y = series({t_of(dD), t_of(d1)}, {aD, a1}, t_of(dS), aS, bS);
  TransientSettings s;
  s.K = 1;
  s.tie_onset = false;
  const TransientFit f = fit_transient(y, 0.0, kDt, kSigma, s);
  expect_exact_tail_fit(f, dD, aD, d1, a1, dS, aS, bS);
}

TEST(Transient, NoiselessWithoutSubsurfaceSelectsNoTail) {
  const double dD = 0.2, d1 = 0.5, d2 = 0.62;
  const auto y = series({t_of(dD), t_of(d1), t_of(d2)}, {0.8, 0.4, 0.25}, 0, 0, 1);
  TransientSettings s;
  s.K = 2;
  const TransientFit f = fit_transient(y, 0.0, kDt, kSigma, s);
  ASSERT_EQ(f.status, Status::Ok);
  EXPECT_FALSE(f.subsurface);  // BIC: an exact 6-parameter fit beats the 9-parameter one
  ASSERT_EQ(f.ranges.size(), 2u);
  EXPECT_NEAR(f.direct_range, dD, 1e-6 * dD);
  EXPECT_NEAR(f.ranges[0], d1, 1e-6 * d1);
  EXPECT_NEAR(f.ranges[1], d2, 1e-6 * d2);
  EXPECT_NEAR(f.amplitudes[1], 0.25, 1e-6 * 0.25);
}

// Noise 0.01 against unit peaks. A Gaussian peak's timing std is about
// (s / a) sqrt(2 sigma dt / sqrt(pi)) = 3.4e-13 s = 5e-5 m (Fisher information of one spike);
// the tolerances are ~20x that, allowing for the tail's correlation with the direct spike.
TEST(Transient, NoisyFixedSeedSelectsTheRightModel) {
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> g(0.0, 0.01);
  for (bool with_tail : {true, false}) {
    auto y = series({t_of(0.15), t_of(0.45)}, {1.0, 0.5}, t_of(0.15), with_tail ? 0.3 / 200e-12 : 0.0, 1 / 200e-12);
    for (double& v : y) v += g(rng);
    TransientSettings s;
    s.K = 1;
    s.noise_sigma = 0.01;
    const TransientFit f = fit_transient(y, 0.0, kDt, kSigma, s);
    ASSERT_EQ(f.status, Status::Ok);
    EXPECT_EQ(f.subsurface, with_tail);
    EXPECT_NEAR(f.direct_range, 0.15, 1e-3);
    ASSERT_EQ(f.ranges.size(), 1u);
    EXPECT_NEAR(f.ranges[0], 0.45, 1e-3);
    if (with_tail) {
      EXPECT_NEAR(f.subsurface_decay, 1 / 200e-12, 0.1 / 200e-12);
      // aS and bS are strongly correlated; the tail area aS / bS is the well-determined one.
      EXPECT_NEAR(f.subsurface_amplitude / f.subsurface_decay, 0.3, 0.03);
    }
  }
}

TEST(Transient, InvalidAndEmptyInputsGiveAStatus) {
  std::vector<double> y(kT, 0.0);
  TransientSettings s;
  EXPECT_EQ(fit_transient(y, 0, kDt, kSigma, s).status, Status::BelowNoiseFloor);
  y[10] = std::nan("");
  EXPECT_EQ(fit_transient(y, 0, kDt, kSigma, s).status, Status::InvalidInput);
  EXPECT_EQ(fit_transient(std::vector<double>(3, 1.0), 0, kDt, kSigma, s).status, Status::InvalidInput);
  EXPECT_EQ(fit_transient(std::vector<double>(kT, 1.0), 0, -kDt, kSigma, s).status, Status::InvalidInput);
}

TEST(Transient, BatchIsBitIdenticalForAnyThreadCount) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.02);
  const auto y = series({t_of(0.15), t_of(0.45)}, {1.0, 0.5}, t_of(0.15), 0.075 / 200e-12, 1 / 200e-12);
  std::vector<float> data;
  for (int p = 0; p < 6; ++p)
    for (double v : y) data.push_back(static_cast<float>(v + g(rng)));
  TransientSettings s;
  s.K = 1;
  std::vector<TransientFit> r1, r2;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    r1 = fit_transient_batch(data.data(), 2, 3, kT, 0, kDt, kSigma, s);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    r2 = fit_transient_batch(data.data(), 2, 3, kT, 0, kDt, kSigma, s);
  }
  ASSERT_EQ(r1.size(), 6u);
  for (std::size_t p = 0; p < 6; ++p) {
    EXPECT_EQ(r1[p].direct_range, r2[p].direct_range);
    EXPECT_EQ(r1[p].subsurface_decay, r2[p].subsurface_decay);
    EXPECT_EQ(r1[p].residual, r2[p].residual);
    EXPECT_NEAR(r1[p].direct_range, 0.15, 2e-3);  // same scene as above, noise 0.02
  }
}

}  // namespace
}  // namespace tof::solvers
