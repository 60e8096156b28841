// N-bucket single-return estimation (thesis sec. 2.2.1, eq. 3.4 / 5.4).
//
// Input: Q >= 3 correlation samples c_q = D + A cos(theta_q - phi) at phase offsets theta_q
// (radians), one modulation frequency f. Output: the measurement phasor
// M = A exp(-j phi), amplitude A, phase phi in [0, 2 pi) and range r = c phi / (4 pi f),
// wrapped to [0, c / 2f). For equally spaced offsets the estimate is the least-squares fit;
// four buckets (0, pi/2, pi, 3pi/2) give M = ((c0 - c2) - j (c1 - c3)) / 2 (docs/conventions.md).
#pragma once

#include <complex>
#include <span>

namespace tof::solvers {

struct SingleReturn {
  std::complex<double> phasor;  // M = A exp(-j phi)
  double amplitude = 0;         // A >= 0
  double phase = 0;             // phi in [0, 2 pi)
  double range = 0;             // metres, in [0, c / 2f)
};

// Least-squares fit of D + Re(M exp(j theta_q)) to the samples (any Q >= 3 distinct offsets
// that make the 3x3 normal equations regular). Throws std::invalid_argument when
// Q < 3, sizes differ or the offsets are degenerate.
SingleReturn n_bucket(std::span<const double> samples, std::span<const double> offsets, double frequency_hz);

// Phase phi (wrapped to [0, 2 pi)) of a measurement phasor M = A exp(-j phi), and its range.
double phasor_phase(std::complex<double> m);
double phase_to_range(double phase, double frequency_hz);

}  // namespace tof::solvers
