// Parametric transient imaging (thesis ch. 1, Example IV; docs/conventions.md): the scene response
//   h(t) = aD delta(t - 2 dD / c) + sum_k ak delta(t - 2 dk / c)
//          + delta(t - 2 dS / c) * aS exp(-bS t) 1(t >= 0)
// observed through the camera PSF psi(t) = C0 exp(-t^2 / (2 sigma^2)) with C0 = 1 (any gain is
// absorbed in the amplitudes), as point samples m_i = (h * psi)(t0 + i dt), i = 0..T-1 (a
// histogram or streak-camera time series). The model is closed form:
//   m(t) = aD g(t - tD) + sum_k ak g(t - tk) + aS E(t - tS),  g(x) = exp(-x^2 / 2 sigma^2),
//   E(x) = integral_0^inf exp(-bS u) g(x - u) du
//        = sigma sqrt(pi / 2) exp(bS^2 sigma^2 / 2 - bS x) erfc((bS sigma^2 - x) / (sigma sqrt 2))
// (the exponentially modified Gaussian, evaluated through erfcx, transient.cpp). Ranges are
// d = c t / 2. The fit: peak picking for the K + 1 spikes (the earliest is the direct return),
// linear least squares for the amplitudes, Levenberg-Marquardt on all parameters, once without
// and (several starting decays) with the subsurface tail; BIC chooses between the two models.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "tof/solvers/types.h"

namespace tof::solvers {

struct TransientSettings {
  int K = 0;                     // further returns (inter-reflections) besides the direct one
  bool allow_subsurface = true;  // false: never fit the tail
  // true: the tail starts at the direct return (tS = tD, the surface; 2 tail parameters). With
  // a free onset tS at tD the model is degenerate to first order (d/dtS (aS E) = -aS g + bS aS E
  // is a combination of the direct spike's and the tail's amplitude columns), so a free onset is
  // only well determined when it differs from every spike time by a fraction of sigma.
  bool tie_onset = true;
  double noise_sigma = -1;   // std of the sample noise; < 0: estimated from the data (MAD of
                             // first differences), used for the peak threshold only
  int max_iterations = 200;  // Levenberg-Marquardt
  double tolerance = 1e-12;  // relative cost decrease to stop
};

struct TransientFit {
  double direct_range = 0, direct_amplitude = 0;  // metres, sample units
  std::vector<double> ranges, amplitudes;         // K further returns, sorted by range
  bool subsurface = false;                        // the tail was selected (BIC)
  double subsurface_range = 0;                    // onset dS (metres)
  double subsurface_amplitude = 0;                // aS
  double subsurface_decay = 0;                    // bS (1/s)
  double residual = 0;                            // || m - model ||_2
  double bic_with = 0, bic_without = 0;           // BIC of both models (with: 0 if not fitted)
  int iterations = 0;
  Status status = Status::Ok;  // InvalidInput: non-finite sample, T < number of parameters + 1,
                               // dt/sigma <= 0; BelowNoiseFloor: no peak above the threshold;
                               // KUncertain: fewer than K + 1 peaks found (ranges then shorter);
                               // IllConditioned: the fit diverged or left the time window
};

// The model (closed form above) at time t for the given parameters; exposed for tests/callers.
double transient_model(double t, double sigma, double tD, double aD, std::span<const double> tk,
                       std::span<const double> ak, double tS, double aS, double bS);

// Fits one time series.
TransientFit fit_transient(std::span<const double> samples, double t0, double dt, double sigma,
                           const TransientSettings& settings);

// Batched over an (H, W, T) row-major float32 array with TBB (bit-identical for any thread
// count: each pixel is fitted sequentially). Result[y * W + x].
std::vector<TransientFit> fit_transient_batch(const float* data, int H, int W, int T, double t0, double dt,
                                              double sigma, const TransientSettings& settings);

}  // namespace tof::solvers
