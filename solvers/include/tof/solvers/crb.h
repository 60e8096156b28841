// Deterministic Cramer-Rao bound for K returns observed as
//   M(f_n) = g_n sum_k a_k exp(-j 4 pi f_n r_k / c) + e_n,  e_n ~ CN(0, sigma^2) i.i.d.,
// (E|e_n|^2 = sigma^2), unknown real ranges r_k and complex amplitudes a_k, known gains g_n
// (1 for the phasor model; phi-hat_m for coded ToF, thesis eq. 4.13). The Fisher information of
// the 3K real parameters theta = [r_k, Re a_k, Im a_k] is (Kay 1993, eq. 15.52)
//   J = (2 / sigma^2) Re(D^H D),  D(n, i) = d mu_n / d theta_i,
// and the bound is sqrt([J^-1]_kk) on the std of each range (metres).
//
// For K = 1 and g_n = 1 the bound has the closed form (derivation in docs/solvers.md)
//   std(r) >= c sigma / (4 pi |a| sqrt(2 sum_n (f_n - f_mean)^2)),
// which for a symmetric frequency set with weights |phi_m|^2 is thesis sec. 4.4.2's
//   Delta t0 / T >= 1 / (2 pi sqrt(S_m N PSNR)).
#pragma once

#include <complex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tof/measurement.h"

namespace tof::solvers {

// Std bound (metres) per range, in the order given. Empty when the sizes disagree, sigma <= 0,
// or J is singular (coincident ranges, a zero amplitude, too few frequencies).
std::vector<double> range_crb(std::span<const double> frequencies_hz, std::span<const double> ranges,
                              std::span<const std::complex<double>> amplitudes, double sigma,
                              std::span<const std::complex<double>> gains = {});

// The K = 1 closed form above (g_n = 1). Returns 0 when fewer than 2 distinct frequencies.
double range_crb_single(std::span<const double> frequencies_hz, double amplitude_abs, double sigma);

// The bound of a measurement kind as the model above (docs/solvers.md, "Link to thesis sec.
// 4.4.2"): frequencies f_n, known gains g_n, the factor from an estimate's amplitude to the
// bound's amplitude, and from the measurement's noise std (one value) to the bound's complex
// noise std.
//   phasor       f_n the frequencies, g_n = 1;
//   correlation  f = m / T, m = -Omega..Omega, m != 0 (the offset takes m = 0), g = phi-hat_m,
//                amplitude N beta (beta real), noise sqrt(2 N) sigma; needs N Ts = T;
//   time-series  f_m = m / (T dt), g = the Gaussian PSF's transform (s sqrt(2 pi) / dt)
//                exp(-2 pi^2 s^2 f^2) exp(+j 2 pi f t0) above 1e-12 of its peak, amplitude real,
//                noise sqrt(2T) sigma; the spikes only (no subsurface tail).
struct CrbModel {
  std::vector<double> f;
  std::vector<std::complex<double>> g;
  double amp_scale = 1, sigma_scale = 1;
  bool real_amplitude = false;  // correlation / time-series: beta_k real
  std::string description;
};

// The model for a measurement solved with `method` (a front_door.h name), or nullopt with `why`
// (fli: no bound for the fluorescence model; no phi_hat; N Ts != T).
std::optional<CrbModel> crb_model(const tof::Measurement& m, std::string_view method, std::string& why);

// Std bound (metres) per return of one pixel: the true ranges, the estimated amplitudes (in the
// measurement's units; real part only for real-amplitude kinds) and the noise std of one
// measurement value. Empty as range_crb.
std::vector<double> crb(const CrbModel& model, std::span<const double> true_ranges,
                        std::span<const std::complex<double>> estimated_amplitudes, double sigma);
// The same with the model built from the measurement (empty when it has none).
std::vector<double> crb(const tof::Measurement& m, std::string_view method, std::span<const double> true_ranges,
                        std::span<const std::complex<double>> estimated_amplitudes, double sigma);

}  // namespace tof::solvers
