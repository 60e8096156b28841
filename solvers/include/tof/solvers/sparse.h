// Sparse-regularised multi-return estimation on an oversampled range grid (thesis ch. 3,
// eq. 3.11): M = Psi g' + noise, Psi(n, g) = exp(-j 4 pi f_n r_g / c) / sqrt(N), with g' K-sparse.
// Works on any frequency list (uniform or not). Resolution is limited by the grid: an
// isolated off-grid return is found within half a grid step (OMP) or one step (LASSO, after the
// cluster centroid); close returns interfere and can shift the picks further.
#pragma once

#include <complex>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace tof::solvers {

// Grid r_g = range_min + g * step, step = c / (2 oversampling N df), df = (f_max - f_min) / (N - 1),
// g = 0.. while r_g < range_max. Built once per run and shared (read-only) by all pixels.
struct RangeDictionary {
  std::vector<double> ranges;  // metres
  double step = 0;             // metres
  Eigen::MatrixXcd psi;        // N x G, unit-norm columns
  double lipschitz = 0;        // ||Psi||_2^2 (largest eigenvalue of Psi^H Psi), for FISTA
};

// FISTA's step bound for a dictionary: 1.01 ||Psi||_2^2, the largest eigenvalue of Psi^H Psi by
// power iteration from a fixed start (deterministic; at most 200 steps, relative change 1e-12),
// with a 1 % margin because the iteration approaches from below. 0 for an empty Psi.
double lipschitz_bound(const Eigen::MatrixXcd& psi);

// Builds the dictionary. range_max <= range_min or a grid above 200000 columns returns an empty
// dictionary (psi.size() == 0). Frequencies need not be uniform; N >= 2.
RangeDictionary make_dictionary(std::span<const double> frequencies_hz, double range_min, double range_max,
                                int oversampling);

// Default upper range of the grid: c / (2 df) for uniform lists, else c / (2 min |f_i - f_j|).
double default_range_max(std::span<const double> frequencies_hz);

// Orthogonal matching pursuit (Pati et al. 1993; thesis sec. 3.3): K greedy atoms, each
// followed by least squares on the selected atoms. If stop_residual > 0 the pursuit also stops
// (possibly before K atoms) once ||residual|| <= stop_residual. Returns the grid ranges of the
// selected atoms (fewer than K when the residual vanishes first).
std::vector<double> omp_ranges(const RangeDictionary& dict, const Eigen::VectorXcd& m, int K, double stop_residual);

// FISTA (Beck & Teboulle 2009) for min_x 0.5 ||m - Psi x||^2 + lambda ||x||_1 with complex soft
// thresholding; at most max_iterations, stops when ||x_{i+1} - x_i|| <= tol ||x_{i+1}||.
Eigen::VectorXcd lasso_fista(const RangeDictionary& dict, const Eigen::VectorXcd& m, double lambda, int max_iterations,
                             double tol);

// Returns of a LASSO solution: local maxima of |x| (largest first, at most K), each placed at the
// |x|-weighted centroid of its contiguous support (at most 2 grid steps either side).
std::vector<double> lasso_peaks(const RangeDictionary& dict, const Eigen::VectorXcd& x, int K);

// Universal threshold for complex white noise of variance sigma^2 on G unit-norm atoms:
// lambda = sigma sqrt(2 ln G), so P(max_g |psi_g^H e| > lambda) <= G exp(-lambda^2/sigma^2) = 1/G.
double universal_lambda(double sigma, int G);

}  // namespace tof::solvers
