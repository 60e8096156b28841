// One parameterized suite over every multi-return method (TEST_P over every backend).
// Data come from synth.h (the docs/conventions.md formula), never from the library's forward model.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synth.h"
#include "tof/conventions.h"
#include "tof/solvers/solve.h"
#include "tof/solvers/spectral.h"

namespace tof::solvers {
namespace {

using test::cd;

struct MethodCase {
  Method method;
  bool grid;  // OMP/LASSO: accuracy limited by the range grid
};

std::string case_name(const testing::TestParamInfo<MethodCase>& i) {
  std::string s(method_name(i.param.method));
  for (char& c : s)
    if (c == '-') c = '_';
  return s;
}

class EveryMethod : public testing::TestWithParam<MethodCase> {
 protected:
  SolverSettings settings(int K) const {
    SolverSettings s;
    s.method = GetParam().method;
    s.K = K;
    s.K_max = std::max(K, 4);
    return s;
  }
  // Tolerance on each range: 1e-6 m for the closed-form / NLS methods (task bound); for OMP
  // and LASSO one grid step c / (2 eta N df) (an off-grid return sits within half a step of a
  // node; neighbouring returns' sidelobes and LASSO's centroid may move the pick by up to a step).
  double tolerance(const PixelSolver& ps) const { return GetParam().grid ? ps.dictionary().step : 1e-6; }
};

// 21 frequencies 20..220 MHz (df = 10 MHz, unambiguous range c / 2 df = 14.99 m, Rayleigh
// resolution c / 2B = 0.75 m); off-grid ranges separated by more than 4 resolution cells.
const std::vector<double> kF = test::uniform_frequencies(20e6, 10e6, 21);
const std::vector<double> kR = {1.3037, 4.7121, 9.8713};
const std::vector<cd> kA = {cd(1.0, 0), std::polar(0.6, 0.3), std::polar(0.45, -1.1)};

TEST_P(EveryMethod, NoiselessKEquals1To3) {
  for (int K = 1; K <= 3; ++K) {
    const std::vector<double> r(kR.begin(), kR.begin() + K);
    const std::vector<cd> a(kA.begin(), kA.begin() + K);
    const PixelSolver ps(kF, settings(K));
    ASSERT_EQ(ps.error(), "");
    const PixelResult res = ps.solve(test::synth(kF, r, a));
    ASSERT_EQ(res.K, K);
    EXPECT_EQ(res.status, Status::Ok) << status_name(res.status);
    for (int k = 0; k < K; ++k) {
      EXPECT_NEAR(res.ranges[k], r[k], tolerance(ps)) << "K=" << K << " k=" << k;
      // Amplitudes: exact for exact ranges; on the grid the LS amplitude of an atom a fraction
      // of a resolution cell off keeps |a| within a few per cent.
      // a range error d rotates the LS amplitude by ~ 4 pi f_mean d / c, so compare magnitudes.
      if (GetParam().grid)
        EXPECT_NEAR(std::abs(res.amplitudes[k]), std::abs(a[k]), 0.1 * std::abs(a[k]));
      else
        EXPECT_NEAR(std::abs(res.amplitudes[k] - a[k]), 0.0, 1e-6);
    }
    if (!GetParam().grid) {
      EXPECT_LT(res.residual, 1e-6);
    }
  }
}

TEST_P(EveryMethod, ThesisChapter3SeventySevenFrequencies) {
  // Thesis sec. 3.4: f_n = n * 0.7937 MHz, n = 1..77; sheets at 0.3 m and (left half) ~4 m,
  // wall at 8.1 m, K = 3. Unambiguous range 188.9 m, resolution c / 2B = 2.49 m.
  const std::vector<double> f = test::uniform_frequencies(0.7937e6, 0.7937e6, 77);
  const std::vector<double> r = {0.3, 4.05, 8.1};
  const std::vector<cd> a = {cd(0.5, 0), cd(0.3, 0), cd(0.8, 0)};
  const PixelSolver ps(f, settings(3));
  ASSERT_EQ(ps.error(), "");
  const PixelResult res = ps.solve(test::synth(f, r, a));
  ASSERT_EQ(res.K, 3);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(res.ranges[k], r[k], tolerance(ps)) << k;
}

TEST_P(EveryMethod, ThesisChapter5TwentyFrequenciesNoisy) {
  // Thesis sec. 5.4: 20 frequencies 52..72 MHz, K = 2 (acrylic sheet 0.15 m, wall ~ 30 m
  // here so the pair is resolved: resolution c / 2B = 7.5 m), 40 dB per-frequency SNR.
  const std::vector<double> f = test::uniform_frequencies(52e6, 20e6 / 19.0, 20);
  const std::vector<double> r = {0.15, 30.0};
  const std::vector<cd> a = {cd(0.4, 0), cd(1.0, 0)};
  std::mt19937_64 rng(11);
  SolverSettings s = settings(2);
  s.noise_sigma = 0.01;
  s.range_max = 60;  // OMP/LASSO grid over [0, 60) m instead of the 142 m unambiguous range
  const PixelSolver ps(f, s);
  ASSERT_EQ(ps.error(), "");
  auto m = test::synth(f, r, a);
  test::add_noise(m, s.noise_sigma, rng);
  const PixelResult res = ps.solve(m);
  ASSERT_EQ(res.K, 2);
  EXPECT_EQ(res.status, Status::Ok) << status_name(res.status);
  // CRB for these returns is ~0.03 m (crb.h); 0.3 m is 10 bounds, or the grid step for OMP/LASSO.
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(res.ranges[k], r[k], std::max(0.3, tolerance(ps))) << k;
}

TEST_P(EveryMethod, InvalidInputsGiveFlagsNotNaN) {
  const PixelSolver ps(kF, settings(2));
  auto m = test::synth(kF, {1.0, 5.0}, {cd(1, 0), cd(0.5, 0)});
  auto bad = m;
  bad[3] = cd(std::nan(""), 0);
  PixelResult r = ps.solve(bad);
  EXPECT_EQ(r.status, Status::InvalidInput);
  EXPECT_EQ(r.K, 0);
  bad[3] = cd(0, std::numeric_limits<double>::infinity());
  EXPECT_EQ(ps.solve(bad).status, Status::InvalidInput);
  // All zeros: no return at all.
  r = ps.solve(std::vector<cd>(kF.size(), cd(0, 0)));
  EXPECT_EQ(r.status, Status::BelowNoiseFloor);
  EXPECT_EQ(r.K, 0);
  // Wrong number of samples for the frequency list.
  EXPECT_EQ(ps.solve(std::vector<cd>(3, cd(1, 0))).status, Status::InvalidInput);
  // Fewer than 2K + 1 frequencies for K = 3 (thesis sec. 5.3.3): 5 < 7.
  const std::vector<double> f5(kF.begin(), kF.begin() + 5);
  const PixelSolver ps5(f5, settings(3));
  r = ps5.solve(test::synth(f5, {1.0}, {cd(1, 0)}));
  EXPECT_EQ(r.status, Status::InvalidInput);
}

TEST_P(EveryMethod, CoincidentReturnsAreFlaggedAndFinite) {
  // Two returns 1 nm apart cannot be separated (Vandermonde columns equal to 1e-9): expect a
  // flag (IllConditioned or KUncertain), and finite numbers. For OMP/LASSO the pair sits on a
  // grid node, since off the grid a second atom legitimately fits the off-grid mismatch.
  const PixelSolver ps(kF, settings(2));
  const double r0 = GetParam().grid ? ps.dictionary().ranges[34] : 3.0;
  const PixelResult r = ps.solve(test::synth(kF, {r0, r0 + 1e-9}, {cd(1, 0), cd(1, 0)}));
  EXPECT_NE(r.status, Status::Ok) << "K=" << r.K << " r=" << r.ranges[0] << "," << r.ranges[1]
                                  << " |a|=" << std::abs(r.amplitudes[0]) << "," << std::abs(r.amplitudes[1])
                                  << " cond=" << r.condition;
  EXPECT_NE(r.status, Status::InvalidInput);
  for (double v : r.ranges) EXPECT_TRUE(std::isfinite(v));
  for (cd a : r.amplitudes) EXPECT_TRUE(std::isfinite(a.real()) && std::isfinite(a.imag()));
  EXPECT_TRUE(std::isfinite(r.residual));
}

// Stability: on failure inputs every method returns finite numbers and flags,
// and the flag rate (status != Ok) rises as the input worsens. Fixed seeds; 100 trials per
// level and levels chosen so that the expected rates are far apart (below), so the monotone
// assertions hold with a wide margin.
bool all_finite(const PixelResult& r) {
  for (double v : r.ranges)
    if (!std::isfinite(v)) return false;
  for (cd a : r.amplitudes)
    if (!std::isfinite(a.real()) || !std::isfinite(a.imag())) return false;
  return std::isfinite(r.residual) && std::isfinite(r.condition) && std::isfinite(r.lambda);
}

void expect_rising(const std::vector<double>& rate, const char* what, double min_last = 0.95) {
  for (std::size_t i = 1; i < rate.size(); ++i) EXPECT_GE(rate[i], rate[i - 1]) << what << " level " << i;
  EXPECT_LE(rate.front(), 0.05) << what;
  EXPECT_GE(rate.back(), min_last) << what;
}

// SNR below breakdown: K = 2 (amplitudes 1, 0.6 times s), sigma = 0.05 known, N = 21.
// Expected (solve.h rules): s = 1: no flag (energy 290 x the noise-floor threshold, weakest
// |a| sqrt(N) = 2.7 against 3 sigma = 0.15); s = 0.1: mostly unflagged; s = 0.02: signal energy 0.011 + noise
// 0.053 (std 0.011) against the threshold sigma^2 (N + 4 sqrt N) = 0.098: BelowNoiseFloor
// almost surely; s = 0.005: always.
TEST_P(EveryMethod, FlagRateRisesAsSnrFalls) {
  SolverSettings st = settings(2);
  st.noise_sigma = 0.05;
  const PixelSolver ps(kF, st);
  std::vector<double> rate;
  for (double scale : {1.0, 0.1, 0.02, 0.005}) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int flagged = 0;
    const int trials = 100;
    for (int t = 0; t < trials; ++t) {
      const std::vector<double> r = {1.0 + 2.0 * u(rng), 7.0 + 2.0 * u(rng)};
      auto m = test::synth(kF, r, {std::polar(scale, kTwoPi * u(rng)), std::polar(0.6 * scale, kTwoPi * u(rng))});
      test::add_noise(m, st.noise_sigma, rng);
      const PixelResult res = ps.solve(m);
      EXPECT_TRUE(all_finite(res));
      flagged += res.status != Status::Ok;
    }
    rate.push_back(static_cast<double>(flagged) / trials);
  }
  expect_rising(rate, "snr");
}

// Unresolved separation: two equal returns dr apart, noise-free, max_condition = 30. cond(V) of
// two unit columns with correlation rho is sqrt((1 + rho) / (1 - rho)), 1 - rho ~ (pi d)^2 / 6
// for a separation of d Rayleigh cells c / 2B (B = 200 MHz: 0.75 m): d = 1: ~1, d = 0.3: ~4,
// d = 0.1: 11, d = 0.01: 110. Closed-form methods recover the exact ranges, so the flag follows
// cond(V). (At d = 0.001, cond 1100, Prony's root finding loses the pair in round-off and may
// return two returns farther apart, i.e. better conditioned: measured 92 % flagged.) OMP / LASSO are
// grid-limited: a pair closer than a grid step is one atom and the second pick a neighbouring
// node (cond ~ 9, not ill-conditioned), so they flag picks closer than two grid steps (solve.cpp):
// d = 1 is 8.4 steps (oversampling 8, step = c / (2 x 8 x 21 x 10 MHz) = 0.089 m), d = 0.1 is 0.84;
// and a pick weaker than the largest off-grid residual share (10.8 % of the strongest here). A
// near-coincident pair of opposite phase is a derivative-like signal that a grid fits with two
// strong, well-separated atoms, which neither rule can tell from two returns: measured 86 % (OMP)
// and 94 % (LASSO) flagged at d = 0.01, so the last level asks 80 % of them.
TEST_P(EveryMethod, FlagRateRisesAsSeparationShrinks) {
  SolverSettings st = settings(2);
  st.max_condition = 30;
  const PixelSolver ps(kF, st);
  const double cell = kSpeedOfLight / (2.0 * (kF.back() - kF.front()));
  std::vector<double> rate;
  for (double d : {1.0, 0.3, 0.1, 0.01}) {
    std::mt19937_64 rng(12);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int flagged = 0;
    const int trials = 50;
    for (int t = 0; t < trials; ++t) {
      const double r0 = 2.0 + 8.0 * u(rng);
      const PixelResult res =
          ps.solve(test::synth(kF, {r0, r0 + d * cell}, {cd(1, 0), std::polar(1.0, kTwoPi * u(rng))}));
      EXPECT_TRUE(all_finite(res));
      flagged += res.status != Status::Ok;
    }
    rate.push_back(static_cast<double>(flagged) / trials);
  }
  expect_rising(rate, "separation", GetParam().grid ? 0.8 : 0.95);
}

// Wrong K: one true return (amplitude 1, sigma = 0.01 known) solved with K = 1, 2, 3. The extra
// returns fit noise: their LS amplitude satisfies |a| sqrt(N) ~ the largest matched-filter
// output of the noise, below 3 sigma unless a CN(0, sigma^2) value exceeds 3 sigma
// (probability exp(-9) = 1.2e-4 per independent position), so K > 1 is flagged KUncertain.
// OMP / LASSO: the return sits on a grid node, since off the grid the extra atoms rightly fit
// the grid mismatch of the true return (measured: OMP flags only 10 % at K = 3 off the grid).
TEST_P(EveryMethod, FlagRateRisesWithTooLargeK) {
  std::vector<double> rate;
  for (int K : {1, 2, 3}) {
    SolverSettings st = settings(K);
    st.noise_sigma = 0.01;
    const PixelSolver ps(kF, st);
    std::mt19937_64 rng(13);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int flagged = 0;
    const int trials = 100;
    for (int t = 0; t < trials; ++t) {
      double r0 = 1.0 + 12.0 * u(rng);
      if (GetParam().grid) {
        const auto& g = ps.dictionary().ranges;
        r0 = g[std::min(g.size() - 1, static_cast<std::size_t>(u(rng) * static_cast<double>(g.size())))];
      }
      auto m = test::synth(kF, {r0}, {std::polar(1.0, kTwoPi * u(rng))});
      test::add_noise(m, st.noise_sigma, rng);
      const PixelResult res = ps.solve(m);
      EXPECT_TRUE(all_finite(res));
      flagged += res.status != Status::Ok;
    }
    rate.push_back(static_cast<double>(flagged) / trials);
  }
  expect_rising(rate, "wrong K");
}

INSTANTIATE_TEST_SUITE_P(Solvers, EveryMethod,
                         testing::Values(MethodCase{Method::Prony, false}, MethodCase{Method::MPencil, false},
                                         MethodCase{Method::Esprit, false}, MethodCase{Method::Cadzow, false},
                                         MethodCase{Method::Omp, true}, MethodCase{Method::Lasso, true},
                                         MethodCase{Method::Nls, false}),
                         case_name);

TEST(Subspace, NonUniformFrequenciesAreInvalidForSubspaceButNotForOmpLassoNls) {
  std::vector<double> f = kF;
  f[7] += 1.7e6;  // breaks f_n = f0 + n df
  const auto m = test::synth(f, {2.2, 7.9}, {cd(1, 0), cd(0.7, 0)});
  for (Method meth : {Method::Prony, Method::MPencil, Method::Esprit, Method::Cadzow}) {
    SolverSettings s;
    s.method = meth;
    s.K = 2;
    EXPECT_EQ(PixelSolver(f, s).solve(m).status, Status::InvalidInput) << method_name(meth);
  }
  for (Method meth : {Method::Omp, Method::Lasso, Method::Nls}) {
    SolverSettings s;
    s.method = meth;
    s.K = 2;
    s.range_max = 15;
    const PixelSolver ps(f, s);
    ASSERT_EQ(ps.error(), "") << method_name(meth);
    const PixelResult r = ps.solve(m);
    ASSERT_EQ(r.K, 2) << method_name(meth);
    // NLS started from OMP converges to the exact ranges; OMP/LASSO within a grid step.
    const double tol = meth == Method::Nls ? 1e-6 : ps.dictionary().step;
    EXPECT_NEAR(r.ranges[0], 2.2, tol) << method_name(meth);
    EXPECT_NEAR(r.ranges[1], 7.9, tol) << method_name(meth);
  }
}

}  // namespace
}  // namespace tof::solvers

// ESPRIT test vector of docs/solvers.md (JuliaDSP's esprit test): fs = 10 kHz, N = 10000,
// x_n = 2 cos(2 pi 1000 n / fs + 0.7) + 1.5 cos(2 pi 1250 n / fs - 1.0) + N(0, 0.1^2), subspace
// size 300 (covariance 300 x 300, L = 299); both frequencies within 0.01 Hz. A real tone is two
// poles exp(+-j 2 pi f / fs) on the unit circle, so K = 4 and f = fs arg(z) / (2 pi) of the
// poles with arg z > 0. (Under 5 s here: the full-size vector is used, not a scaled one.)
namespace tof::solvers {
namespace {

TEST(Esprit, ReferenceTestVectorTwoRealTones) {
  const double fs = 1e4;
  const int N = 10000;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g(0.0, 0.1);
  Eigen::VectorXcd x(N);
  for (int n = 0; n < N; ++n)
    x(n) = 2.0 * std::cos(2 * kPi * 1000.0 * n / fs + 0.7) + 1.5 * std::cos(2 * kPi * 1250.0 * n / fs - 1.0) + g(rng);
  const auto z = esprit_poles(x, 4, 299);
  ASSERT_EQ(z.size(), 4u);
  std::vector<double> f;
  for (const auto& p : z)
    if (std::arg(p) > 0) f.push_back(fs * std::arg(p) / (2 * kPi));
  std::sort(f.begin(), f.end());
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(f[0], 1000.0, 0.01);
  EXPECT_NEAR(f[1], 1250.0, 0.01);
}

}  // namespace
}  // namespace tof::solvers
