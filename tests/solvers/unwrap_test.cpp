// Multi-frequency phase unwrapping (unwrap.h). Test data: phases from the docs/conventions.md
// convention, phi = 4 pi f r / c mod 2 pi (M = a exp(-j phi)), computed here independently.
#include "tof/solvers/unwrap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include "tof/conventions.h"

namespace tof::solvers {
namespace {

const std::vector<double> kKinect = {80e6, 16e6, 120e6};  // libfreenect2 order, docs/sensor.md

struct Data {
  std::vector<float> phase, amp;
  std::size_t P = 0;
};

// Noise-free or noisy (complex noise CN(0, sigma^2) on the unit-modulus phasor times a_i) data.
Data make(const std::vector<double>& f, const std::vector<double>& r, const std::vector<double>& a, double sigma,
          std::mt19937_64* rng) {
  Data d;
  d.P = r.size();
  const std::size_t F = f.size();
  d.phase.resize(F * d.P);
  d.amp.resize(F * d.P);
  std::normal_distribution<double> g(0.0, sigma / std::sqrt(2.0));
  for (std::size_t i = 0; i < F; ++i)
    for (std::size_t p = 0; p < d.P; ++p) {
      const double phi = std::fmod(4.0 * kPi * f[i] * r[p] / kSpeedOfLight, kTwoPi);
      std::complex<double> m = std::polar(a[i], -phi);
      if (rng) m += std::complex<double>(g(*rng), g(*rng));
      double ph = -std::arg(m);
      if (ph < 0) ph += kTwoPi;
      d.phase[i * d.P + p] = static_cast<float>(ph);
      d.amp[i * d.P + p] = static_cast<float>(std::abs(m));
    }
  return d;
}

// Circular range error (metres) on the period R0.
double circ_err(double est, double truth, double r0) {
  double e = std::fmod(std::abs(est - truth), r0);
  return std::min(e, r0 - e);
}

TEST(Unwrap, NamesRoundTrip) {
  for (UnwrapMethod m : {UnwrapMethod::Lattice, UnwrapMethod::Freenect2})
    EXPECT_EQ(parse_unwrap_method(unwrap_method_name(m)), m);
  EXPECT_EQ(unwrap_method_name(UnwrapMethod::Lattice), "lattice");
  EXPECT_EQ(unwrap_method_name(UnwrapMethod::Freenect2), "freenect2");
  EXPECT_FALSE(parse_unwrap_method("crt").has_value());
}

// Noise-free: exact out to the combined unambiguous range c / (2 gcd(f)) (analytic: the phases
// of all frequencies repeat together only after that range). Float phases: ~1e-7 relative.
TEST(Unwrap, NoiseFreeExactToUnambiguousRange) {
  struct Case {
    std::vector<double> f;
    double gcd;
  };
  const std::vector<Case> cases = {
      {kKinect, 8e6},             // 16/80/120 MHz: 18.737 m (18.75 m with c = 3e8)
      {{20e6, 50e6}, 10e6},       // two frequencies
      {{52e6, 72e6}, 4e6},        // Kinect One-like pair, 37.5 m
      {{10e6, 13e6, 17e6}, 1e6},  // coprime triple, 150 m
      {{30e6}, 30e6},             // one frequency: its own c / 2f
  };
  for (const Case& c : cases) {
    const double r0 = kSpeedOfLight / (2.0 * c.gcd);
    std::vector<double> r;
    const int n = 4001;
    for (int i = 0; i < n; ++i) r.push_back(r0 * (1.0 - 1e-6) * i / (n - 1));
    const Data d = make(c.f, r, std::vector<double>(c.f.size(), 1.0), 0, nullptr);
    for (UnwrapMethod m : {UnwrapMethod::Lattice, UnwrapMethod::Freenect2}) {
      if (m == UnwrapMethod::Freenect2 && c.f != kKinect) continue;
      UnwrapSettings s;
      s.method = m;
      const UnwrapFrame out = unwrap_frame(c.f, d.phase, d.amp, d.P, s);
      EXPECT_NEAR(out.unambiguous_range_m, r0, 1e-9 * r0);
      int bad = 0;
      for (std::size_t p = 0; p < d.P; ++p) {
        // Tolerance: float32 phase and range round-off (~1e-7 relative), with margin.
        const double tol = 2e-6 * r0 + 1e-5;
        const bool ok = (out.status[p] == Status::Ok) && circ_err(out.range_m[p], r[p], r0) <= tol;
        if (!ok && ++bad < 4) {
          ADD_FAILURE() << unwrap_method_name(m) << " f0=" << c.f[0] << " r=" << r[p] << " got " << out.range_m[p]
                        << " status " << status_name(out.status[p]);
        }
        if (m == UnwrapMethod::Lattice) {
          EXPECT_GT(out.confidence[p], 0.99f);
        }
      }
      EXPECT_EQ(bad, 0) << unwrap_method_name(m);
    }
  }
}

// max_range_m below the unambiguous range: the search is restricted, still exact inside it.
TEST(Unwrap, MaxRangeRestrictsSearch) {
  std::vector<double> r;
  for (int i = 0; i <= 1000; ++i) r.push_back(10.0 * i / 1000);
  const Data d = make(kKinect, r, {1, 1, 1}, 0, nullptr);
  UnwrapSettings s;
  s.max_range_m = 10.0;
  const UnwrapFrame out = unwrap_frame(kKinect, d.phase, d.amp, d.P, s);
  for (std::size_t p = 0; p < d.P; ++p) {
    EXPECT_EQ(out.status[p], Status::Ok);
    EXPECT_NEAR(out.range_m[p], r[p], 1e-4);
  }
  s.max_range_m = 19.0;  // above c / (2 * 8 MHz) = 18.737 m
  EXPECT_THROW(unwrap_frame(kKinect, d.phase, d.amp, d.P, s), std::invalid_argument);
}

TEST(Unwrap, RefusesBadArguments) {
  const Data d = make(kKinect, {1.0, 2.0}, {1, 1, 1}, 0, nullptr);
  UnwrapSettings s;
  EXPECT_THROW(unwrap_frame(kKinect, d.phase, d.amp, 3, s), std::invalid_argument);  // sizes
  EXPECT_THROW(unwrap_frame({}, d.phase, d.amp, 2, s), std::invalid_argument);
  const std::vector<double> nan_f = {80e6, NAN, 120e6};
  EXPECT_THROW(unwrap_frame(nan_f, d.phase, d.amp, 2, s), std::invalid_argument);
  s.threads = -1;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s = {};
  s.min_amplitude = -1;
  EXPECT_THROW(unwrap_frame(kKinect, d.phase, d.amp, 2, s), std::invalid_argument);
  s = {};
  s.method = UnwrapMethod::Freenect2;
  const std::vector<double> other = {20e6, 50e6, 60e6};
  const Data d2 = make(other, {1.0, 2.0}, {1, 1, 1}, 0, nullptr);
  EXPECT_THROW(unwrap_frame(other, d2.phase, d2.amp, 2, s), std::invalid_argument);
  try {
    s = {};
    s.max_range_m = -2;
    s.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_range_m"), std::string::npos);
  }
}

// Below-amplitude pixels: BelowNoiseFloor; NaN / negative amplitude: InvalidInput; range 0.
TEST(Unwrap, FlagsBelowAmplitudeAndNaN) {
  Data d = make(kKinect, {1.0, 2.0, 3.0, 4.0, 5.0, 6.0}, {1, 1, 1}, 0, nullptr);
  const std::size_t P = d.P;
  for (std::size_t i = 0; i < 3; ++i) d.amp[i * P + 1] = 0.05f;  // all below 0.1
  d.amp[0 * P + 2] = 0.05f;                                      // one below: still solved
  d.phase[1 * P + 3] = NAN;
  d.amp[2 * P + 4] = INFINITY;
  d.amp[0 * P + 5] = -1.0f;
  for (UnwrapMethod m : {UnwrapMethod::Lattice, UnwrapMethod::Freenect2}) {
    UnwrapSettings s;
    s.method = m;
    s.min_amplitude = 0.1;
    const UnwrapFrame out = unwrap_frame(kKinect, d.phase, d.amp, P, s);
    EXPECT_EQ(out.status[0], Status::Ok);
    EXPECT_NEAR(out.range_m[0], 1.0, 1e-4);
    EXPECT_EQ(out.status[1], Status::BelowNoiseFloor);
    // Lattice: the 80 MHz phase gets weight 0, the 16 + 120 MHz pair still spans 18.7 m.
    if (m == UnwrapMethod::Lattice) {
      EXPECT_EQ(out.status[2], Status::Ok);
      EXPECT_NEAR(out.range_m[2], 3.0, 1e-4);
    } else {
      EXPECT_EQ(out.status[2], Status::KUncertain);  // libfreenect2's individual threshold
    }
    for (std::size_t p : {3u, 4u, 5u}) EXPECT_EQ(out.status[p], Status::InvalidInput);
    for (std::size_t p : {1u, 3u, 4u, 5u}) {
      EXPECT_EQ(out.range_m[p], 0.0f);
      EXPECT_EQ(out.confidence[p], 0.0f);
    }
    for (std::size_t p = 0; p < P; ++p) {
      EXPECT_TRUE(std::isfinite(out.range_m[p]));
      EXPECT_TRUE(out.confidence[p] >= 0.0f && out.confidence[p] <= 1.0f);
    }
  }
  // All-zero amplitudes with min_amplitude = 0: nothing to weight -> BelowNoiseFloor.
  Data z = make(kKinect, {2.0}, {0, 0, 0}, 0, nullptr);
  EXPECT_EQ(unwrap_frame(kKinect, z.phase, z.amp, 1, {}).status[0], Status::BelowNoiseFloor);
}

TEST(Unwrap, BitIdenticalForOneAndTwoThreads) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ur(0.0, 18.7);
  std::vector<double> r(5000);
  for (double& v : r) v = ur(rng);
  const Data d = make(kKinect, r, {1.0, 0.7, 0.8}, 0.15, &rng);
  for (UnwrapMethod m : {UnwrapMethod::Lattice, UnwrapMethod::Freenect2}) {
    UnwrapSettings s;
    s.method = m;
    s.threads = 1;
    const UnwrapFrame a = unwrap_frame(kKinect, d.phase, d.amp, d.P, s);
    s.threads = 2;
    const UnwrapFrame b = unwrap_frame(kKinect, d.phase, d.amp, d.P, s);
    ASSERT_EQ(a.range_m.size(), b.range_m.size());
    EXPECT_EQ(std::memcmp(a.range_m.data(), b.range_m.data(), a.range_m.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(a.confidence.data(), b.confidence.data(), a.confidence.size() * sizeof(float)), 0);
    EXPECT_EQ(a.status, b.status);
  }
}

struct Rates {
  double wrap = 0;     // fraction of all pixels with a wrap error (Ok or KUncertain)
  double wrap_ok = 0;  // fraction of Ok pixels with a wrap error
  double flagged = 0;  // fraction KUncertain
};

Rates rates(const UnwrapFrame& out, const std::vector<double>& r, double r0, double thr) {
  Rates q;
  std::size_t nok = 0, wok = 0, w = 0, fl = 0;
  for (std::size_t p = 0; p < r.size(); ++p) {
    const bool wrong = circ_err(out.range_m[p], r[p], r0) > thr;
    if (out.status[p] == Status::Ok) {
      ++nok;
      wok += wrong;
    } else {
      ++fl;
    }
    w += wrong;
  }
  q.wrap = static_cast<double>(w) / static_cast<double>(r.size());
  q.wrap_ok = nok ? static_cast<double>(wok) / static_cast<double>(nok) : 0;
  q.flagged = static_cast<double>(fl) / static_cast<double>(r.size());
  return q;
}

// Same simulated data through both methods (seed fixed): ranges uniform in [0, 18.7) m,
// complex noise sigma on phasors of amplitude a_i. A wrap error is a circular range error above
// c / (8 f_max) = 0.31 m (a quarter of the 120 MHz wrap; the noise-only range std here is
// < 0.05 m). The lattice method is the ML wrap decision, so its rate must not exceed freenect2's.
TEST(Unwrap, LatticeWrapErrorRateNoHigherThanFreenect2) {
  const double r0 = kSpeedOfLight / (2.0 * 8e6), thr = kSpeedOfLight / (8.0 * 120e6);
  struct Level {
    double sigma;
    std::vector<double> a;  // per frequency (80, 16, 120 MHz)
  };
  const std::vector<Level> levels = {{0.10, {1, 1, 1}}, {0.20, {1, 1, 1}}, {0.30, {1, 1, 1}}, {0.20, {1.0, 0.5, 1.0}}};
  const std::size_t P = 20000;
  std::vector<double> lattice_flagged;  // equal-amplitude levels, sigma rising
  for (const Level& L : levels) {
    std::mt19937_64 rng(2026);
    std::uniform_real_distribution<double> ur(0.0, 18.7);
    std::vector<double> r(P);
    for (double& v : r) v = ur(rng);
    const Data d = make(kKinect, r, L.a, L.sigma, &rng);
    UnwrapSettings s;
    const Rates lat = rates(unwrap_frame(kKinect, d.phase, d.amp, P, s), r, r0, thr);
    s.method = UnwrapMethod::Freenect2;
    const Rates f2 = rates(unwrap_frame(kKinect, d.phase, d.amp, P, s), r, r0, thr);
    std::printf(
        "[unwrap] sigma=%.2f a=(%.1f,%.1f,%.1f): wrap-error rate lattice %.4f (Ok-only %.4f, flagged %.4f)"
        " freenect2 %.4f (Ok-only %.4f, flagged %.4f)\n",
        L.sigma, L.a[0], L.a[1], L.a[2], lat.wrap, lat.wrap_ok, lat.flagged, f2.wrap, f2.wrap_ok, f2.flagged);
    EXPECT_LE(lat.wrap, f2.wrap);
    // The confidence flag catches errors: Ok pixels are wrong less often than all pixels.
    EXPECT_LE(lat.wrap_ok, lat.wrap);
    if (L.a[1] == 1.0) lattice_flagged.push_back(lat.flagged);
  }
  // Stability: the lattice flag rate rises with the noise (measured 0, 0.7 %,
  // 9.5 % at sigma = 0.1, 0.2, 0.3; 20000 pixels, so a 0.7 % rate is ~140 +- 12 pixels).
  ASSERT_EQ(lattice_flagged.size(), 3u);
  EXPECT_LT(lattice_flagged[0], lattice_flagged[1]);
  EXPECT_LT(lattice_flagged[1], lattice_flagged[2]);
}

}  // namespace
}  // namespace tof::solvers
