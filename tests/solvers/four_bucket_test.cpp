#include "tof/solvers/four_bucket.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "tof/conventions.h"

namespace tof::solvers {
namespace {

// Samples of c_q = D + A cos(theta_q - phi) written from the definition (docs/conventions.md),
// independently of the estimator.
std::vector<double> samples_for(double d, double a, double phi, const std::vector<double>& theta) {
  std::vector<double> c;
  for (double t : theta) c.push_back(d + a * std::cos(t - phi));
  return c;
}

TEST(FourBucket, ReferenceFormulaForFourBuckets) {
  // docs/conventions.md: theta = 0, pi/2, pi, 3pi/2 give M = ((c0 - c2) - j (c1 - c3)) / 2.
  const std::vector<double> theta = {0, kPi / 2, kPi, 3 * kPi / 2};
  const auto c = samples_for(3.0, 1.25, 2.1, theta);
  const auto r = n_bucket(c, theta, 20e6);
  const std::complex<double> expected((c[0] - c[2]) / 2, -(c[1] - c[3]) / 2);
  EXPECT_NEAR(r.phasor.real(), expected.real(), 1e-12);
  EXPECT_NEAR(r.phasor.imag(), expected.imag(), 1e-12);
  EXPECT_NEAR(r.amplitude, 1.25, 1e-12);
  EXPECT_NEAR(r.phase, 2.1, 1e-12);
}

TEST(FourBucket, RangeOfAPlaneIsExactBelowTheAmbiguity) {
  // A return at range r has phase phi = 2 pi f (2 r / c) (thesis sec. 2.2.1 with exact c).
  const double f = 30e6;
  for (double r : {0.0, 0.37, 1.5, 2.9, 4.99}) {
    const double phi = kTwoPi * f * 2.0 * r / kSpeedOfLight;
    for (int q : {3, 4, 5, 8}) {
      std::vector<double> theta;
      for (int i = 0; i < q; ++i) theta.push_back(kTwoPi * i / q);
      const auto est = n_bucket(samples_for(0.7, 0.2, phi, theta), theta, f);
      EXPECT_NEAR(est.range, r, 1e-9) << "Q=" << q;
    }
  }
}

TEST(FourBucket, RangeWrapsAtTheUnambiguousRange) {
  // c / 2f is the unambiguous range: r and r + c/2f give the same samples.
  const double f = 50e6, r = 0.8;
  const std::vector<double> theta = {0, kPi / 2, kPi, 3 * kPi / 2};
  const double phi = kTwoPi * f * 2.0 * (r + unambiguous_range(f)) / kSpeedOfLight;
  EXPECT_NEAR(n_bucket(samples_for(1, 1, phi, theta), theta, f).range, r, 1e-9);
}

TEST(FourBucket, RejectsDegenerateInput) {
  const std::vector<double> two = {1, 2};
  EXPECT_THROW(n_bucket(two, two, 1e6), std::invalid_argument);
  const std::vector<double> same = {0, 0, 0};
  EXPECT_THROW(n_bucket(same, same, 1e6), std::invalid_argument);
}

}  // namespace
}  // namespace tof::solvers
