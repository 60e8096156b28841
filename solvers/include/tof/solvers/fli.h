// Fluorescence lifetime and range (thesis ch. 6, eq. 6.4 - 6.5):
//   h(w) = (mu rho + mu / (1/tau + j w)) exp(-j w 2 d / c),   w = 2 pi f,
// d the range (metres), tau the lifetime (s), mu the complex fluorescence gain and rho the
// relative direct (non-fluorescent) reflection. Input: the spectrum h at any frequency list,
// e.g. phasor frames M(f) (docs/conventions.md convention) or the coefficients b_m of coded ToF
// (SloSolver::coefficients, f = m / T, which is the thesis' D_{1/phi} V^+ m).
//
// Fit: variable projection (Golub & Pereyra 1973) on the complex residual, i.e. for each
// (d, tau) the linear coefficients mu (and mu rho when with_rho) are solved by least squares and
// the projected cost ||h - U(d, tau) coef||^2 is minimised over (d, ln tau): a grid search
// (d step c / (16 f_max), 48 log-spaced tau) followed by Levenberg-Marquardt with central
// finite-difference Jacobian. This uses amplitude and phase; the thesis fitted the phase only
// (J = || angle h + w 2d/c + atan(w tau) ||^2, rho = 0), which is the special case of a
// unit-modulus weighting and needs phase unwrapping; the complex fit needs none.
#pragma once

#include <complex>
#include <span>
#include <string>
#include <vector>

#include "tof/solvers/types.h"

namespace tof::solvers {

struct FliSettings {
  bool with_rho = false;   // fit rho != 0 (direct reflection of the sample)
  double tau_min = 1e-10;  // s, lifetime search interval
  double tau_max = 1e-6;
  double range_min = 0;   // metres
  double range_max = -1;  // < 0: c / (2 min frequency spacing)
  int max_iterations = 100;
};

struct FliResult {
  double range = 0;             // d, metres
  double lifetime = 0;          // tau, seconds
  std::complex<double> mu = 0;  // fluorescence gain
  double rho = 0;               // Re(mu rho / mu) (0 unless with_rho)
  double residual = 0;          // || h - model ||
  Status status = Status::Ok;   // InvalidInput (non-finite / < 3 or 4 frequencies),
                                // BelowNoiseFloor (zero data), IllConditioned (tau at a bound)
};

// Empty when the settings and frequency list can fit some pixel; else a message naming the
// field (tau_min, tau_max, range_min, range_max, max_iterations, frequencies_hz): what would
// make every pixel invalid-input is refused for the whole run.
std::string validate(const FliSettings& settings, std::span<const double> frequencies_hz);

FliResult fit_fli(std::span<const double> frequencies_hz, std::span<const std::complex<double>> h,
                  const FliSettings& settings);

// Batched over an (H, W, F) row-major complex64 frame (PhasorMeasurement, types.h) with TBB:
// result[y * W + x] = fit_fli(in.frequencies_hz, pixel (y, x) as complex<double>, settings),
// bit-identical for any thread count (each pixel is fitted sequentially, no reductions).
// Empty when in.data is null, H, W or F <= 0 or frequencies_hz.size() != F.
std::vector<FliResult> fit_fli_batch(const PhasorMeasurement& in, const FliSettings& settings);

}  // namespace tof::solvers
