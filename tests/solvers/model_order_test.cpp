#include "tof/solvers/model_order.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "synth.h"
#include "tof/solvers/solve.h"

namespace tof::solvers {
namespace {

using test::cd;

const std::vector<double> kF = test::uniform_frequencies(20e6, 10e6, 21);
const std::vector<double> kR = {1.3037, 4.7121, 9.8713};
const std::vector<cd> kA = {cd(1.0, 0), std::polar(0.6, 0.3), std::polar(0.45, -1.1)};

Eigen::VectorXcd vec(const std::vector<cd>& m) {
  return Eigen::Map<const Eigen::VectorXcd>(m.data(), static_cast<Eigen::Index>(m.size()));
}

TEST(ModelOrder, NoiselessDataSelectTheTrueK) {
  // Exactly K exponentials: the FB covariance has rank K (its other eigenvalues are round-off).
  for (OrderCriterion c : {OrderCriterion::Mdl, OrderCriterion::Aic})
    for (int K = 1; K <= 3; ++K) {
      const auto m = test::synth(kF, {kR.begin(), kR.begin() + K}, {kA.begin(), kA.begin() + K});
      EXPECT_EQ(select_order(vec(m), 5, c, -1, 1).K, K) << criterion_name(c) << " K=" << K;
    }
}

// Fraction of `trials` noisy pixels (fixed seed) whose selected K equals K.
double hit_rate(OrderCriterion c, int K, double sigma, int trials, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  int hits = 0;
  const auto clean = test::synth(kF, {kR.begin(), kR.begin() + K}, {kA.begin(), kA.begin() + K});
  for (int t = 0; t < trials; ++t) {
    auto m = clean;
    test::add_noise(m, sigma, rng);
    hits += select_order(vec(m), 4, c, sigma, 1.0).K == K;
  }
  return static_cast<double>(hits) / trials;
}

TEST(ModelOrder, OneReturnGetsKEqualsOneAtModerateSnr) {
  // |a| = 1, sigma = 0.1: 20 dB per frequency (the task's "moderate SNR").
  EXPECT_GE(hit_rate(OrderCriterion::Mdl, 1, 0.1, 200, 1), 0.98);
  EXPECT_GE(hit_rate(OrderCriterion::Threshold, 1, 0.1, 200, 2), 0.98);
}

TEST(ModelOrder, TwoAndThreeReturnsAtModerateSnr) {
  // Weakest return 0.45 against sigma = 0.05 (19 dB for that return).
  EXPECT_GE(hit_rate(OrderCriterion::Mdl, 2, 0.05, 200, 3), 0.95);
  EXPECT_GE(hit_rate(OrderCriterion::Mdl, 3, 0.05, 200, 4), 0.95);
  EXPECT_GE(hit_rate(OrderCriterion::Threshold, 3, 0.05, 200, 5), 0.95);
}

TEST(ModelOrder, AutoKThroughTheSolver) {
  // sigma unknown to the solver (MDL); 40 dB. MDL over-estimates in ~2 % of pixels at this N
  // (docs/solvers.md), so require >= 90 % of 50 pixels per K to be exact and Ok.
  SolverSettings s;
  s.method = Method::MPencil;
  s.auto_K = true;
  s.K_max = 4;
  const PixelSolver ps(kF, s);
  std::mt19937_64 rng(9);
  for (int K = 1; K <= 3; ++K) {
    int good = 0;
    for (int t = 0; t < 50; ++t) {
      auto m = test::synth(kF, {kR.begin(), kR.begin() + K}, {kA.begin(), kA.begin() + K});
      test::add_noise(m, 0.01, rng);
      const PixelResult r = ps.solve(m);
      good += r.K == K && r.status == Status::Ok;
    }
    EXPECT_GE(good, 45) << "K=" << K;
  }
}

TEST(ModelOrder, TooShortOrZeroDataGiveZero) {
  EXPECT_EQ(select_order(Eigen::VectorXcd::Zero(21), 4, OrderCriterion::Mdl, -1, 1).K, 0);
  EXPECT_EQ(select_order(Eigen::VectorXcd::Ones(2), 4, OrderCriterion::Mdl, -1, 1).K, 0);
}

}  // namespace
}  // namespace tof::solvers
