#include "tof/solvers/solve.h"

#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "synth.h"
#include "tof/conventions.h"

namespace tof::solvers {
namespace {

using test::cd;

const std::vector<double> kF = test::uniform_frequencies(20e6, 10e6, 21);

// A 5 x 4 frame (complex64, row-major, frequency fastest) whose pixel p has returns at
// 1 + 0.1 p m (and 6 + 0.05 p m for odd p), noise sigma = 1e-3, pixel 7 holding a NaN and
// pixel 12 all zeros.
std::vector<std::complex<float>> make_frame(int H, int W, std::vector<int>* truth_k) {
  std::vector<std::complex<float>> data;
  std::mt19937_64 rng(5);
  for (int p = 0; p < H * W; ++p) {
    std::vector<double> r = {1.0 + 0.1 * p};
    std::vector<cd> a = {cd(1.0, 0)};
    if (p % 2) {
      r.push_back(6.0 + 0.05 * p);
      a.push_back(std::polar(0.5, 0.7));
    }
    auto m = test::synth(kF, r, a);
    test::add_noise(m, 1e-3, rng);
    if (p == 7) m[4] = cd(std::nan(""), 0);
    if (p == 12) m.assign(m.size(), cd(0, 0));
    truth_k->push_back(static_cast<int>(r.size()));
    for (cd v : m) data.emplace_back(static_cast<float>(v.real()), static_cast<float>(v.imag()));
  }
  return data;
}

TEST(Solve, FrameMatchesPerPixelAndFlagsBadPixels) {
  const int H = 5, W = 4;
  std::vector<int> k_true;
  const auto data = make_frame(H, W, &k_true);
  PhasorMeasurement in{data.data(), H, W, static_cast<int>(kF.size()), kF};
  SolverSettings s;
  s.method = Method::MPencil;
  s.auto_K = true;
  s.K_max = 3;
  const Result res = solve(in, s);
  ASSERT_EQ(res.error, "");
  ASSERT_EQ(res.K_max, 3);
  ASSERT_EQ(res.ranges.size(), static_cast<std::size_t>(H * W * 3));
  for (int p = 0; p < H * W; ++p) {
    if (p == 7) {
      EXPECT_EQ(res.status[p], Status::InvalidInput);
      EXPECT_EQ(res.k[p], 0);
    } else if (p == 12) {
      EXPECT_EQ(res.status[p], Status::BelowNoiseFloor);
      EXPECT_EQ(res.k[p], 0);
    } else {
      EXPECT_EQ(res.k[p], k_true[p]) << "pixel " << p;
      // Noise 1e-3 against |a| >= 0.5: range error well under 1 mm (CRB ~ 0.1 mm).
      EXPECT_NEAR(res.ranges[p * 3], 1.0 + 0.1 * p, 1e-3) << "pixel " << p;
    }
    // Unused slots are zero and nothing is NaN.
    for (int j = 0; j < 3; ++j) {
      EXPECT_TRUE(std::isfinite(res.ranges[p * 3 + j]));
      if (j >= res.k[p]) {
        EXPECT_EQ(res.ranges[p * 3 + j], 0.0);
        EXPECT_EQ(res.amplitudes[p * 3 + j], cd(0, 0));
      }
    }
    EXPECT_TRUE(std::isfinite(res.residual[p]) && std::isfinite(res.condition[p]));
  }
}

TEST(Solve, BitIdenticalForAnyThreadCount) {
  const int H = 6, W = 7;
  std::vector<int> k_true;
  const auto data = make_frame(H, W, &k_true);
  PhasorMeasurement in{data.data(), H, W, static_cast<int>(kF.size()), kF};
  for (Method m : {Method::Esprit, Method::Lasso, Method::Nls}) {
    SolverSettings s;
    s.method = m;
    s.K = 2;
    s.max_iterations = 100;
    Result one, two;
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = solve(in, s);
    }
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
      two = solve(in, s);
    }
    ASSERT_EQ(one.error, "");
    EXPECT_EQ(one.ranges, two.ranges) << method_name(m);
    EXPECT_EQ(one.amplitudes, two.amplitudes) << method_name(m);
    EXPECT_EQ(one.status, two.status) << method_name(m);
    EXPECT_EQ(one.residual, two.residual) << method_name(m);
  }
}

TEST(Solve, RefusedRunsNameTheProblem) {
  std::vector<std::complex<float>> data(2 * 21, {1.0f, 0.0f});
  PhasorMeasurement in{data.data(), 1, 2, 21, kF};
  SolverSettings s;
  s.K = 0;
  EXPECT_NE(solve(in, s).error.find("K:"), std::string::npos);
  s.K = 2;
  in.frequencies_hz.pop_back();
  const Result r = solve(in, s);
  EXPECT_NE(r.error.find("frequencies_hz"), std::string::npos);
  EXPECT_TRUE(r.ranges.empty());
  in.frequencies_hz = kF;
  in.frequencies_hz[3] = -1;
  EXPECT_NE(solve(in, s).error.find("frequencies_hz"), std::string::npos);
  in.data = nullptr;
  EXPECT_NE(solve(in, s).error.find("measurement"), std::string::npos);
}

TEST(Solve, FourBucketOnPhasorsUsesTheFirstFrequency) {
  // docs/conventions.md: r = c phi / (4 pi f), phi = -arg M, for a single return below c / 2f.
  const std::vector<double> f = {30e6, 60e6};
  const auto m = test::synth(f, {2.7}, {cd(0.8, 0)});
  SolverSettings s;
  s.method = Method::FourBucket;
  const PixelResult r = PixelSolver(f, s).solve(m);
  ASSERT_EQ(r.K, 1);
  EXPECT_NEAR(r.ranges[0], 2.7, 1e-9);
  EXPECT_NEAR(std::abs(r.amplitudes[0]), 0.8, 1e-12);
}

TEST(Solve, NoiseFloorWithKnownSigma) {
  // Pure noise with sigma given: energy ~ N sigma^2 is below the N + 4 sqrt(N) threshold.
  std::mt19937_64 rng(3);
  std::vector<cd> m(kF.size(), cd(0, 0));
  test::add_noise(m, 0.1, rng);
  SolverSettings s;
  s.method = Method::Omp;
  s.noise_sigma = 0.1;
  EXPECT_EQ(PixelSolver(kF, s).solve(m).status, Status::BelowNoiseFloor);
}

TEST(Settings, NamesRoundTripAndValidationNamesTheField) {
  for (Method m : {Method::FourBucket, Method::Prony, Method::MPencil, Method::Esprit, Method::Cadzow, Method::Omp,
                   Method::Lasso, Method::Nls})
    EXPECT_EQ(parse_method(method_name(m)), m);
  EXPECT_EQ(parse_method("four-bucket"), Method::FourBucket);  // the CLI spelling
  EXPECT_FALSE(parse_method("music").has_value());
  EXPECT_NE(method_names().find("mpencil"), std::string::npos);
  EXPECT_EQ(parse_criterion("mdl"), OrderCriterion::Mdl);
  EXPECT_EQ(validate(SolverSettings{}), "");
  SolverSettings k6;
  k6.K = 6;  // a fixed K above the default K_max = 4 is fine: K_max only bounds auto-K
  EXPECT_EQ(validate(k6), "");
  SolverSettings s;
  s.oversampling = 0;
  EXPECT_EQ(validate(s).rfind("oversampling", 0), 0u);
  s = {};
  s.auto_K = true;
  s.criterion = OrderCriterion::Threshold;
  EXPECT_EQ(validate(s).rfind("criterion", 0), 0u);
  s = {};
  s.range_max = 0;  // not > range_min
  EXPECT_EQ(validate(s).rfind("range_max", 0), 0u);
  EXPECT_EQ(status_name(Status::IllConditioned), "ill-conditioned");
  EXPECT_EQ(static_cast<int>(Status::InvalidInput), 4);  // status.npy code (docs/solvers.md)
}

}  // namespace
}  // namespace tof::solvers
