// Nonlinear least squares refinement of K returns (ranges and complex amplitudes):
//   min_{r, a} || m - V(r) a ||^2,  V(n, k) = exp(-j 4 pi f_n r_k / c),
// by Levenberg-Marquardt (Marquardt 1963, diagonal scaling; Nielsen's damping update) on the 3K
// real parameters [r_k, Re a_k, Im a_k]. Any frequency list. The maximum-likelihood estimator in
// complex white Gaussian noise, so its variance approaches the Cramer-Rao bound (crb.h) at high
// SNR. Cost per iteration O(N K^2 + K^3).
#pragma once

#include <complex>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace tof::solvers {

struct NlsResult {
  std::vector<double> ranges;  // metres (unsorted, as the start)
  std::vector<std::complex<double>> amplitudes;
  int iterations = 0;
  bool converged = false;  // step or cost change fell below tol
};

// Starts from ranges0 with least-squares amplitudes; stops after max_iterations or when the
// relative cost decrease and the relative step are both below tol.
NlsResult nls_refine(std::span<const double> frequencies_hz, const Eigen::VectorXcd& m, std::span<const double> ranges0,
                     int max_iterations, double tol);

}  // namespace tof::solvers
