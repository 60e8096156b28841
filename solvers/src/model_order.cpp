#include "tof/solvers/model_order.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "tof/solvers/spectral.h"

namespace tof::solvers {

namespace {
int covariance_lag(int N, int K_max) { return std::max(K_max, N / 2); }
}  // namespace

std::vector<double> fb_covariance_eigenvalues(const Eigen::VectorXcd& x, int K_max) {
  const int N = static_cast<int>(x.size());
  if (K_max < 1 || N < min_samples(K_max)) return {};
  const int L = covariance_lag(N, K_max);
  const Eigen::MatrixXcd X = fb_snapshots(x, L);
  const Eigen::MatrixXcd r = (X * X.adjoint()) / static_cast<double>(X.cols());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(r, Eigen::EigenvaluesOnly);
  std::vector<double> l;
  if (es.info() != Eigen::Success) return l;
  for (Eigen::Index i = es.eigenvalues().size() - 1; i >= 0; --i) l.push_back(std::max(0.0, es.eigenvalues()(i)));
  return l;
}

OrderEstimate select_order(const Eigen::VectorXcd& x, int K_max, OrderCriterion criterion, double sigma,
                           double threshold_factor) {
  OrderEstimate est;
  const int N = static_cast<int>(x.size());
  K_max = std::min(K_max, (N - 1) / 2);
  if (K_max < 1 || !(x.norm() > 0)) return est;
  std::vector<double> l = fb_covariance_eigenvalues(x, K_max);
  if (l.empty() || !(l[0] > 0)) return est;
  const int p = static_cast<int>(l.size());
  // Effective snapshot count: the N - L forward snapshots overlap (each sample enters p of
  // them) and the backward ones repeat them conjugated, so they are far from independent.
  // M = (N - L) / 4 was calibrated by simulation (docs/solvers.md): with M = N - L the MDL
  // over-estimates K in ~10 % of pixels at any SNR for N = 21; with (N - L) / 4 in <= 2 %.
  const double M = 0.25 * static_cast<double>(N - covariance_lag(N, K_max));
  const double floor = 1e-10 * l[0];
  for (double& v : l) v = std::max(v, floor);

  auto tail_mean = [&](int k) {
    double s = 0;
    for (int i = k; i < p; ++i) s += l[i];
    return s / (p - k);
  };
  int best = 1;
  if (criterion == OrderCriterion::Threshold && sigma > 0) {
    // Marchenko-Pastur upper edge of the noise eigenvalues, times the margin.
    const double edge = sigma * sigma * std::pow(1.0 + std::sqrt(p / M), 2) * (1.0 + threshold_factor);
    best = 0;
    for (int i = 0; i < p; ++i)
      if (l[i] > edge) ++best;
    best = std::clamp(best, 1, K_max);
  } else {
    // Wax & Kailath 1985, eq. 16 (MDL) and eq. 15 (AIC), k = 0..K_max; k = 0 excluded from the
    // answer since the energy test of the caller has already decided a return is present.
    double best_score = std::numeric_limits<double>::infinity();
    for (int k = 1; k <= K_max; ++k) {
      double log_geo = 0;
      for (int i = k; i < p; ++i) log_geo += std::log(l[i]);
      log_geo /= (p - k);
      const double log_ratio = log_geo - std::log(tail_mean(k));  // <= 0
      const double free = k * (2.0 * p - k);
      const double score = criterion == OrderCriterion::Aic ? -2.0 * (p - k) * M * log_ratio + 2.0 * free
                                                            : -(p - k) * M * log_ratio + 0.5 * free * std::log(M);
      if (score < best_score) {
        best_score = score;
        best = k;
      }
    }
  }
  est.K = best;
  est.at_limit = best == K_max && K_max < p - 1;
  est.noise_variance = tail_mean(best);
  return est;
}

}  // namespace tof::solvers
