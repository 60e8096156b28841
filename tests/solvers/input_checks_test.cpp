// What no pixel can get past is refused for the whole run, with the field named; what one pixel
// cannot get past is flagged with a reason; nothing non-finite reaches a decomposition
// (docs/solvers.md, "Input checks").
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synth.h"
#include "tof/solvers/fli.h"
#include "tof/solvers/model.h"
#include "tof/solvers/solve.h"

namespace tof::solvers {
namespace {

using test::cd;

const Method kAll[] = {Method::FourBucket, Method::Prony, Method::MPencil, Method::Esprit,
                       Method::Cadzow,     Method::Omp,   Method::Lasso,   Method::Nls};

SolverSettings settings_for(Method m, int K) {
  SolverSettings s;
  s.method = m;
  s.K = m == Method::FourBucket ? 1 : K;
  return s;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Frequencies of 1e-300 Hz: prony segfaulted (NaN poles into JacobiSVD) and cadzow sometimes.
// Now the list is refused before any pixel is solved, naming the entry, for every method.
TEST(InputChecks, TinyFrequenciesAreRefusedUpFront) {
  const std::vector<double> f = test::uniform_frequencies(1e-300, 1e-300, 9);
  std::vector<std::complex<float>> frame(2 * 9);
  for (int i = 0; i < 18; ++i) frame[i] = std::complex<float>(std::cos(0.3f * i), std::sin(0.7f * i));
  for (Method m : kAll) {
    const PhasorMeasurement in{frame.data(), 1, 2, 9, f};
    const Result r = solve(in, settings_for(m, 2));
    EXPECT_TRUE(contains(r.error, "frequencies_hz/0")) << method_name(m) << ": " << r.error;
    EXPECT_TRUE(r.status.empty()) << method_name(m);
  }
  // Both bounds of the admissible interval (types.h), and non-finite entries.
  EXPECT_EQ(frequency_list_error(std::vector<double>{kMinFrequencyHz, kMaxFrequencyHz}), "");
  EXPECT_TRUE(contains(frequency_list_error(std::vector<double>{1e6, 0.5}), "frequencies_hz/1"));
  EXPECT_TRUE(contains(frequency_list_error(std::vector<double>{1e6, 2e15}), "frequencies_hz/1"));
  EXPECT_TRUE(contains(frequency_list_error(std::vector<double>{std::nan("")}), "frequencies_hz/0"));
  EXPECT_FALSE(frequency_list_error({}).empty());
}

TEST(InputChecks, NonUniformFrequenciesWithASubspaceMethodAreRefused) {
  std::vector<double> f = test::uniform_frequencies(20e6, 10e6, 11);
  f[4] += 1.3e6;
  for (Method m : {Method::Prony, Method::MPencil, Method::Esprit, Method::Cadzow}) {
    EXPECT_TRUE(contains(PixelSolver(f, settings_for(m, 1)).error(), "uniformly spaced")) << method_name(m);
    SolverSettings s = settings_for(m, 1);
    s.auto_K = true;
    EXPECT_TRUE(contains(PixelSolver(f, s).error(), "uniformly spaced")) << method_name(m);
  }
  for (Method m : {Method::Omp, Method::Lasso, Method::Nls}) {
    SolverSettings s = settings_for(m, 1);
    s.range_max = 15;
    EXPECT_EQ(PixelSolver(f, s).error(), "") << method_name(m);
  }
}

// prony --K 2 on 2 frequencies, or any K above (N - 1) / 2: every pixel was invalid-input, exit 0.
TEST(InputChecks, KAboveWhatTheFrequenciesAllowIsRefused) {
  const std::vector<double> f2 = test::uniform_frequencies(20e6, 10e6, 2);
  const std::vector<double> f7 = test::uniform_frequencies(20e6, 10e6, 7);
  for (Method m :
       {Method::Prony, Method::MPencil, Method::Esprit, Method::Cadzow, Method::Omp, Method::Lasso, Method::Nls}) {
    const std::string e2 = PixelSolver(f2, settings_for(m, 2)).error();
    EXPECT_TRUE(contains(e2, "K: ") && contains(e2, "2K + 1 = 5") && contains(e2, "has 2")) << e2;
    // N = 7 allows K = 3 (2K + 1 = 7), not K = 4.
    EXPECT_EQ(PixelSolver(f7, settings_for(m, 3)).error(), "") << method_name(m);
    const std::string e4 = PixelSolver(f7, settings_for(m, 4)).error();
    EXPECT_TRUE(contains(e4, "largest K: 3")) << e4;
    SolverSettings a = settings_for(m, 1);
    a.auto_K = true;
    EXPECT_TRUE(contains(PixelSolver(f2, a).error(), "at least 3 frequencies")) << method_name(m);
  }
  // four-bucket needs one frequency only.
  EXPECT_EQ(PixelSolver(f2, settings_for(Method::FourBucket, 1)).error(), "");
}

// The amplitude fit never hands a NaN to its decompositions: it flags the pixel instead.
TEST(InputChecks, NonFiniteRangesNeverReachTheAmplitudeFit) {
  const std::vector<double> f = test::uniform_frequencies(20e6, 10e6, 9);
  const auto data = test::synth(f, {2.0}, {cd(1, 0)});
  Eigen::VectorXcd m(9);
  for (int i = 0; i < 9; ++i) m(i) = data[i];
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    PixelResult r;
    fit_amplitudes(f, m, {1.0, bad}, 1e8, r);
    EXPECT_EQ(r.status, Status::IllConditioned);
    EXPECT_EQ(r.K, 0);
    EXPECT_NE(r.reason, nullptr);
  }
  Eigen::VectorXcd mn = m;
  mn(3) = cd(std::nan(""), 0);
  PixelResult r;
  fit_amplitudes(f, mn, {1.0}, 1e8, r);
  EXPECT_EQ(r.status, Status::IllConditioned);
  EXPECT_EQ(r.K, 0);
}

// Every flagged pixel carries a reason (solve.json /status_reasons); ok pixels carry none.
TEST(InputChecks, FlaggedPixelsCarryAReason) {
  const std::vector<double> f = test::uniform_frequencies(20e6, 10e6, 9);
  auto good = test::synth(f, {2.0}, {cd(1, 0)});
  std::vector<std::complex<float>> frame;
  for (const cd& v : good) frame.emplace_back(v);
  for (std::size_t i = 0; i < 9; ++i) frame.emplace_back(0.0f, 0.0f);                           // all zero
  for (std::size_t i = 0; i < 9; ++i) frame.emplace_back(i == 2 ? std::nanf("") : 1.0f, 0.0f);  // NaN
  const PhasorMeasurement in{frame.data(), 1, 3, 9, f};
  const Result r = solve(in, settings_for(Method::MPencil, 1));
  ASSERT_EQ(r.error, "");
  ASSERT_EQ(r.reason.size(), 3u);
  EXPECT_EQ(r.status[0], Status::Ok);
  EXPECT_EQ(r.reason[0], nullptr);
  EXPECT_EQ(r.status[1], Status::BelowNoiseFloor);
  ASSERT_NE(r.reason[1], nullptr);
  EXPECT_TRUE(contains(r.reason[1], "zero"));
  EXPECT_EQ(r.status[2], Status::InvalidInput);
  ASSERT_NE(r.reason[2], nullptr);
  EXPECT_TRUE(contains(r.reason[2], "non-finite"));
  for (Status s :
       {Status::Ok, Status::KUncertain, Status::IllConditioned, Status::BelowNoiseFloor, Status::InvalidInput})
    EXPECT_FALSE(status_meaning(s).empty());
}

// fli --tau-min > --tau-max made every pixel invalid-input; now refused, naming the field.
TEST(InputChecks, FliSettingsAreValidatedUpFront) {
  const std::vector<double> f = test::uniform_frequencies(20e6, 20e6, 6);
  FliSettings s;
  EXPECT_EQ(validate(s, f), "");
  s.tau_min = 1e-6;
  s.tau_max = 1e-8;
  EXPECT_TRUE(contains(validate(s, f), "tau_max: ")) << validate(s, f);
  s = FliSettings{};
  s.tau_min = 0;
  EXPECT_TRUE(contains(validate(s, f), "tau_min: "));
  s = FliSettings{};
  EXPECT_TRUE(contains(validate(s, std::vector<double>{20e6, 40e6}), "at least 3 frequencies"));
  EXPECT_TRUE(contains(validate(s, std::vector<double>{1e-300, 2e-300, 3e-300}), "frequencies_hz/0"));
}

}  // namespace
}  // namespace tof::solvers
