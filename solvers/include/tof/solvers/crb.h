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
#include <span>
#include <vector>

namespace tof::solvers {

// Std bound (metres) per range, in the order given. Empty when the sizes disagree, sigma <= 0,
// or J is singular (coincident ranges, a zero amplitude, too few frequencies).
std::vector<double> range_crb(std::span<const double> frequencies_hz, std::span<const double> ranges,
                              std::span<const std::complex<double>> amplitudes, double sigma,
                              std::span<const std::complex<double>> gains = {});

// The K = 1 closed form above (g_n = 1). Returns 0 when fewer than 2 distinct frequencies.
double range_crb_single(std::span<const double> frequencies_hz, double amplitude_abs, double sigma);

}  // namespace tof::solvers
