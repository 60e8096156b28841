// Model-order (K) selection for uniformly spaced phasor samples x_n = sum_k c_k z_k^n
// (docs/solvers.md, "Model order").
//
// The eigenvalues l_1 >= ... >= l_p of the forward-backward smoothed covariance
// R = X X^H / (2 (N - L)), X = fb_snapshots(x, L), p = L + 1, L = max(K_max, floor(N / 2)),
// are tested with
//   MDL (Wax & Kailath 1985):  MDL(k) = -(p-k) M log(g_k / a_k) + k (2p - k) log(M) / 2,
//   AIC:                       AIC(k) = -2 (p-k) M log(g_k / a_k) + 2 k (2p - k),
// g_k, a_k the geometric and arithmetic means of l_{k+1..p}, M = (N - L) / 4 an effective
// snapshot count (the smoothed snapshots overlap, so they are not independent; the factor is
// calibrated by simulation, docs/solvers.md), or with
//   Threshold: K = #{ l_i > (1 + t) sigma^2 (1 + sqrt(p / M))^2 }, the Marchenko-Pastur edge of
//   the noise eigenvalues scaled by a margin t.
// Eigenvalues below 1e-10 l_1 are clamped to that floor so that noiseless data (whose noise
// eigenvalues are round-off) select the true K.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "tof/solvers/types.h"

namespace tof::solvers {

struct OrderEstimate {
  int K = 0;                  // selected order in [1, K_max] (0 only when x is all zero)
  bool at_limit = false;      // K == K_max: there may be more returns
  double noise_variance = 0;  // mean of the eigenvalues beyond K (estimate of sigma^2)
};

// Eigenvalues of R above, descending. Empty when N < 2 K_max + 1.
std::vector<double> fb_covariance_eigenvalues(const Eigen::VectorXcd& x, int K_max);

// Selects K in [1, K_max'] with K_max' = min(K_max, (N - 1) / 2). sigma < 0 means unknown
// (then Threshold falls back to MDL). Returns K = 0 when N < 3 or x is all zero.
OrderEstimate select_order(const Eigen::VectorXcd& x, int K_max, OrderCriterion criterion, double sigma,
                           double threshold_factor);

}  // namespace tof::solvers
