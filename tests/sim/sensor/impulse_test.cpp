// Impulse ToF: Gaussian-blurred, binned returns (docs/sensor.md).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "sim/sensor/impulse.h"
#include "tof/conventions.h"

namespace {

using namespace tof::sensor;

TEST(Impulse, PlaneIsAGaussianOfTheRigWidthAt2dOverC) {
  // impulse-streak rig: 2 ps bins, sigma 3 ps. A plane at d = 1.2 m seen head-on: one return of
  // weight 0.37 at tau = 2d/c. Expected: sum of bins = weight (unit-area kernel), the peak in the
  // bin containing 2d/c, mean = 2d/c and rms = sigma (moments of the binned Gaussian; binning adds
  // bin^2/12 to the variance, Sheppard's correction).
  ImpulseSettings s;
  s.start_s = 7.9e-9;
  s.bins = 200;
  const double d = 1.2, tau = tof::range_to_delay(d), w = 0.37;
  const auto b = impulse_from_returns({tau}, {w}, s);
  double sum = 0, m1 = 0, m2 = 0;
  int peak = 0;
  for (int j = 0; j < s.bins; ++j) {
    const double t = s.start_s + (j + 0.5) * s.bin_width_s;
    sum += b[j];
    m1 += b[j] * t;
    if (b[j] > b[peak]) peak = j;
  }
  m1 /= sum;
  for (int j = 0; j < s.bins; ++j) {
    const double t = s.start_s + (j + 0.5) * s.bin_width_s;
    m2 += b[j] * (t - m1) * (t - m1);
  }
  m2 /= sum;
  EXPECT_NEAR(sum, w, 1e-12);
  EXPECT_EQ(peak, static_cast<int>((tau - s.start_s) / s.bin_width_s));
  EXPECT_NEAR(m1, tau, 1e-16);
  EXPECT_NEAR(std::sqrt(m2 - s.bin_width_s * s.bin_width_s / 12), 3e-12, 0.01e-12);
}

TEST(Impulse, HistogramRouteMatchesReturnsAtBinCentres) {
  // SPAD-like: 50 ps jitter, 20 ps pulse, 16 ps bins. Histogram of 3 mm path-length bins holding two
  // returns exactly at bin centres: identical to the returns route (float rounding).
  ImpulseSettings s;
  s.response_sigma_s = 50e-12;
  s.pulse_sigma_s = 20e-12;
  s.bin_width_s = 16e-12;
  s.bins = 800;  // 12.8 ns: covers both pixels' returns (2.7 ns and 8.7 ns) with > 8 sigma margin
  EXPECT_NEAR(total_sigma_s(s), std::sqrt(50.0 * 50 + 20 * 20) * 1e-12, 1e-20);
  const double start_m = 0.5, bw = 0.003;
  std::vector<float> hist(2 * 1000, 0.0f);
  hist[100] = 0.5f;          // pixel 0
  hist[1000 + 700] = 0.25f;  // pixel 1
  hist[1000 + 705] = 0.125f;
  const auto out = impulse_from_histogram(tof::SparseTransient::from_dense(1, 2, 1000, hist.data()), 0, start_m, bw, s);
  auto centre = [&](int i) { return (start_m + (i + 0.5) * bw) / tof::kSpeedOfLight; };
  const auto r0 = impulse_from_returns({centre(100)}, {0.5}, s);
  const auto r1 = impulse_from_returns({centre(700), centre(705)}, {0.25, 0.125}, s);
  double s1 = 0;
  for (int j = 0; j < s.bins; ++j) {
    EXPECT_NEAR(out[j], r0[j], 1e-7);
    EXPECT_NEAR(out[s.bins + j], r1[j], 1e-7);
    s1 += out[s.bins + j];
  }
  EXPECT_NEAR(s1, 0.375, 1e-6);
}

TEST(Impulse, DeltaSensorBinsExactly) {
  ImpulseSettings s;
  s.response_sigma_s = 0;
  s.bins = 10;
  const auto b = impulse_from_returns({5.5e-12, 30e-12}, {1.0, 2.0}, s);  // second is outside
  EXPECT_DOUBLE_EQ(b[2], 1.0);
  double sum = 0;
  for (double v : b) sum += v;
  EXPECT_DOUBLE_EQ(sum, 1.0);
  s.bins = 0;
  EXPECT_THROW(validate(s), std::invalid_argument);
}

}  // namespace
