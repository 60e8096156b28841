// Calibration of a coded-ToF camera's correlation function (thesis sec. 4.4.1: phi was measured
// on a flat target before solving). A flat target at known range r_p (delay tau_p = 2 r_p / c)
// gives, per pixel p and sample n = 0..N-1 at t_n = n Ts,
//   y_pn = beta_p phi(n Ts - tau_p) + D_p + noise,  phi(t) = sum_{|m|<=Omega} phi-hat_m exp(j m w0 t)
// (thesis eq. 4.5, 4.9; w0 = 2 pi / T). The least-squares Fourier coefficients of one pixel,
// b_pm = (V_IDFT^+ y_p)_m (eq. 4.12 without the division), equal beta_p phi-hat_m exp(-j m w0 tau_p)
// for m != 0 (m = 0 holds beta_p phi-hat_0 + D_p). So
//   phi-hat_m ~ mean_p b_pm exp(j m w0 tau_p),   m != 0,
// up to the mean gain; the result is normalised to max_{m>=1} |phi-hat_m| = 1 (the scale only
// scales SloSolver's amplitudes), phi-hat_0 is set to the normalised mean level (gain and offset
// cannot be separated; SloSolver with offset = true never uses it), and phi is sampled at n Ts.
#pragma once

#include <complex>
#include <span>
#include <string>
#include <vector>

namespace tof::solvers {

struct CorrelationCalibration {
  std::vector<std::complex<double>> phi_hat;  // m = -Omega..Omega, as CorrelationCode::phi_hat
  std::vector<double> phi;                    // phi(n Ts) from phi_hat, n = 0..N-1 (zero-mean
                                              // part plus the normalised level)
  double gain = 0;                            // mean |b_m| / |phi-hat_m| scale removed
  double residual = 0;                        // rms of y - (fitted Fourier series), all pixels
  std::string error;                          // non-empty: refused (named field), arrays empty
};

// samples: P x N row-major (P pixels, N samples each; float or averaged data converted by the
// caller), ranges_m: the target's range per pixel (size P) or one range for all (size 1).
// Needs N >= 2 Omega + 1, period_s > 0, sample_period_s > 0, finite samples.
CorrelationCalibration estimate_correlation(std::span<const double> samples, int P, int N, double period_s,
                                            double sample_period_s, int omega, std::span<const double> ranges_m);

}  // namespace tof::solvers
