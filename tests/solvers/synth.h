// Test-side synthesis of phasor data, written from the convention formula of REFERENCE.md
// (M(f) = sum_k a_k exp(-j 2 pi f 2 r_k / c)) independently of the library's forward model.
#pragma once

#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include "tof/conventions.h"

namespace tof::solvers::test {

using cd = std::complex<double>;

inline std::vector<double> uniform_frequencies(double f0, double df, int n) {
  std::vector<double> f;
  for (int i = 0; i < n; ++i) f.push_back(f0 + df * i);
  return f;
}

// REFERENCE.md: a return at range r has delay tau = 2 r / c and phasor a exp(-j 2 pi f tau).
inline std::vector<cd> synth(const std::vector<double>& f, const std::vector<double>& r, const std::vector<cd>& a) {
  std::vector<cd> m(f.size(), cd(0, 0));
  for (std::size_t n = 0; n < f.size(); ++n)
    for (std::size_t k = 0; k < r.size(); ++k) {
      const double tau = 2.0 * r[k] / kSpeedOfLight;
      m[n] += a[k] * std::polar(1.0, -2.0 * kPi * f[n] * tau);
    }
  return m;
}

// Adds CN(0, sigma^2) noise (each of Re, Im has variance sigma^2 / 2) from a seeded generator.
inline void add_noise(std::vector<cd>& m, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, sigma / std::sqrt(2.0));
  for (cd& v : m) v += cd(g(rng), g(rng));
}

}  // namespace tof::solvers::test
