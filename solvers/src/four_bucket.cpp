#include "tof/solvers/four_bucket.h"

#include <cmath>
#include <stdexcept>

#include "tof/conventions.h"

namespace tof::solvers {

double phasor_phase(std::complex<double> m) {
  // M = A exp(-j phi)  =>  phi = -arg(M), wrapped to [0, 2 pi).
  double phi = -std::arg(m);
  if (phi < 0) phi += kTwoPi;
  if (phi >= kTwoPi) phi -= kTwoPi;
  return phi;
}

double phase_to_range(double phase, double frequency_hz) {
  // phi = 2 pi f tau, tau = 2 r / c  =>  r = c phi / (4 pi f).
  return kSpeedOfLight * phase / (2.0 * kTwoPi * frequency_hz);
}

SingleReturn n_bucket(std::span<const double> samples, std::span<const double> offsets, double frequency_hz) {
  const size_t q = samples.size();
  if (q < 3 || offsets.size() != q)
    throw std::invalid_argument("n_bucket: need Q >= 3 samples and as many phase offsets");
  if (!(frequency_hz > 0)) throw std::invalid_argument("n_bucket: frequency must be > 0");
  // Model c_q = D + x cos(theta_q) + y sin(theta_q) with M = x - j y:
  // Re(M e^{j theta}) = x cos(theta) + y sin(theta). Solve the 3x3 normal equations.
  double a[3][3] = {}, b[3] = {};
  for (size_t i = 0; i < q; ++i) {
    const double row[3] = {1.0, std::cos(offsets[i]), std::sin(offsets[i])};
    for (int r = 0; r < 3; ++r) {
      b[r] += row[r] * samples[i];
      for (int c = 0; c < 3; ++c) a[r][c] += row[r] * row[c];
    }
  }
  // Cramer's rule; the determinant is scale-free after normalising by Q^3.
  auto det3 = [](const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  };
  const double det = det3(a);
  if (!(std::abs(det) > 1e-12 * static_cast<double>(q * q * q)))
    throw std::invalid_argument("n_bucket: phase offsets are degenerate (cannot separate D, cos and sin)");
  double sol[3];
  for (int k = 0; k < 3; ++k) {
    double m[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m[r][c] = (c == k) ? b[r] : a[r][c];
    sol[k] = det3(m) / det;
  }
  SingleReturn out;
  out.phasor = {sol[1], -sol[2]};
  out.amplitude = std::abs(out.phasor);
  out.phase = phasor_phase(out.phasor);
  out.range = phase_to_range(out.phase, frequency_hz);
  return out;
}

}  // namespace tof::solvers
