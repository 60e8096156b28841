// Lock-in correlation: c_q = D + A cos(theta_q - phi) made from a phasor H = A exp(-j phi).
#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "sim/sensor/lockin.h"
#include "tof/conventions.h"
#include "tof/solvers/four_bucket.h"

namespace {

using tof::sensor::correlate;
using tof::sensor::LockInSettings;

TEST(LockIn, SamplesFollowTheCosineModel) {
  // Expected: docs/conventions.md, c_q = D + A cos(theta_q - phi) evaluated directly.
  const double A = 0.3, phi = 2.1, D = 0.7;
  const std::vector<std::complex<float>> h{std::polar<float>(A, -phi)};
  const std::vector<float> steady{static_cast<float>(D)};
  LockInSettings s;
  s.phase_steps = 5;
  const auto fr = correlate(h.data(), steady.data(), 1, 1, 1, s);
  ASSERT_EQ(fr.samples.size(), 5u);
  for (int q = 0; q < 5; ++q) {
    const double theta = tof::kTwoPi * q / 5;
    EXPECT_NEAR(fr.offsets[0][q], theta, 1e-15);
    EXPECT_NEAR(fr.samples[q], D + A * std::cos(theta - phi), 1e-6);
  }
}

TEST(LockIn, FourBucketClosedFormRecoversThePhasor) {
  // Expected: docs/conventions.md four-bucket formula M = ((c0 - c2) - j (c1 - c3)) / 2 gives back H.
  const std::complex<float> h = std::polar<float>(0.25f, -4.0f);
  const float steady = 1.0f;
  const auto fr = correlate(&h, &steady, 1, 1, 1, LockInSettings{});
  const auto& c = fr.samples;
  const std::complex<double> m(0.5 * (c[0] - c[2]), -0.5 * (c[1] - c[3]));
  EXPECT_NEAR(m.real(), h.real(), 1e-6);
  EXPECT_NEAR(m.imag(), h.imag(), 1e-6);
}

TEST(LockIn, ArbitraryOffsetsPerFrequencyAndLayout) {
  // Two frequencies, 2x1 pixels: layout (F,Q,H,W); Kinect-like offsets 0, 2pi/3, 4pi/3.
  LockInSettings s;
  s.phase_steps = 3;
  s.phase_offsets = {{0.0, 2.0944, 4.1888}, {0.1, 1.0, 2.0}};
  const std::vector<std::complex<float>> h{{0.1f, 0.0f}, {0.0f, -0.2f}, {0.3f, 0.0f}, {0.0f, 0.4f}};
  const std::vector<float> steady{1.0f, 2.0f};
  const auto fr = correlate(h.data(), steady.data(), 2, 1, 2, s);
  ASSERT_EQ(fr.samples.size(), 2u * 3u * 2u);
  for (int f = 0; f < 2; ++f)
    for (int q = 0; q < 3; ++q)
      for (int i = 0; i < 2; ++i) {
        const std::complex<double> hv(h[f * 2 + i].real(), h[f * 2 + i].imag());
        const double expect = steady[i] + std::abs(hv) * std::cos(s.phase_offsets[f][q] + std::arg(hv));
        EXPECT_NEAR(fr.samples[(f * 3 + q) * 2 + i], expect, 1e-6);
      }
}

TEST(LockIn, RangeOfASingleReturnIsExact) {
  // A return at range r has H = a exp(-j 4 pi f r / c) (docs/conventions.md); four-bucket range is r.
  const double f = 20e6, r = 3.217;
  const std::complex<float> h = std::polar<float>(0.5f, static_cast<float>(-4 * tof::kPi * f * r / tof::kSpeedOfLight));
  const float steady = 0.5f;
  const auto fr = correlate(&h, &steady, 1, 1, 1, LockInSettings{});
  const std::vector<double> c(fr.samples.begin(), fr.samples.end());
  const auto est = tof::solvers::n_bucket(c, fr.offsets[0], f);
  EXPECT_NEAR(est.range, r, 1e-5);  // float phasor: |dphi| ~ 1e-7 rad -> ~1e-7 * 7.5 m / (2 pi)
}

TEST(LockIn, RejectsBadSettings) {
  LockInSettings s;
  s.phase_steps = 2;
  EXPECT_THROW(tof::sensor::validate(s, 1), std::invalid_argument);
  s.phase_steps = 4;
  s.phase_offsets = {{0, 1, 2}};
  EXPECT_THROW(tof::sensor::validate(s, 1), std::invalid_argument);
  s.phase_offsets = {{0, 1, 2, NAN}};
  EXPECT_THROW(tof::sensor::validate(s, 1), std::invalid_argument);
  s.phase_offsets = {{0, 1, 2, 3}};
  EXPECT_THROW(tof::sensor::validate(s, 2), std::invalid_argument);
  EXPECT_NO_THROW(tof::sensor::validate(s, 1));
}

}  // namespace
