#include "tof/solvers/spectral.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>

namespace tof::solvers {

using cd = std::complex<double>;
using Eigen::Index;

namespace {

std::vector<cd> eigenvalues_of(const Eigen::MatrixXcd& a) {
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(a, /*computeEigenvectors=*/false);
  std::vector<cd> z;
  if (es.info() != Eigen::Success) return z;
  for (Index i = 0; i < es.eigenvalues().size(); ++i) z.push_back(es.eigenvalues()(i));
  return z;
}

bool usable(const Eigen::VectorXcd& x, int K) { return K >= 1 && x.size() >= min_samples(K); }

}  // namespace

int pencil_parameter(int N, int K) {
  return std::max(K, static_cast<int>(std::lround(N / 3.0)));
}

Eigen::MatrixXcd fb_snapshots(const Eigen::VectorXcd& x, int L) {
  const Index n = x.size(), m = n - L;
  Eigen::MatrixXcd X(L + 1, 2 * m);
  for (Index j = 0; j < m; ++j)
    for (Index i = 0; i <= L; ++i) {
      X(i, j) = x(j + i);
      X(i, m + j) = std::conj(x(j + L - i));  // J conj(.) of the same snapshot
    }
  return X;
}

std::vector<cd> prony_poles(const Eigen::VectorXcd& x, int K) {
  if (!usable(x, K)) return {};
  const Index n = x.size();
  // thesis eq. 5.11: sum_i q_i x_{l-i} = 0 for l = K..N-1.
  Eigen::MatrixXcd t(n - K, K + 1);
  for (Index l = K; l < n; ++l)
    for (Index i = 0; i <= K; ++i) t(l - K, i) = x(l - i);
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(t, Eigen::ComputeFullV);
  const Eigen::VectorXcd q = svd.matrixV().col(K);  // smallest singular value
  if (!(std::abs(q(0)) > 1e-300)) return {};
  // z^K Q(z) = q_0 z^K + q_1 z^{K-1} + ... + q_K: companion matrix.
  Eigen::MatrixXcd c = Eigen::MatrixXcd::Zero(K, K);
  for (int i = 0; i < K; ++i) c(0, i) = -q(i + 1) / q(0);
  for (int i = 1; i < K; ++i) c(i, i - 1) = 1.0;
  return eigenvalues_of(c);
}

std::vector<cd> mpencil_poles(const Eigen::VectorXcd& x, int K) {
  if (!usable(x, K)) return {};
  const int L = pencil_parameter(static_cast<int>(x.size()), K);
  const Eigen::MatrixXcd X = fb_snapshots(x, L);
  Eigen::BDCSVD<Eigen::MatrixXcd> svd(X, Eigen::ComputeThinU);
  const Eigen::MatrixXcd us = svd.matrixU().leftCols(K);
  // Shift invariance of the Vandermonde subspace: U1 Psi = U2, eig(Psi) = z_k.
  const Eigen::MatrixXcd psi = us.topRows(L).completeOrthogonalDecomposition().solve(us.bottomRows(L));
  return eigenvalues_of(psi);
}

std::vector<cd> esprit_poles(const Eigen::VectorXcd& x, int K) {
  if (!usable(x, K)) return {};
  const int L = pencil_parameter(static_cast<int>(x.size()), K);
  const Eigen::MatrixXcd X = fb_snapshots(x, L);
  const Eigen::MatrixXcd r = (X * X.adjoint()) / static_cast<double>(X.cols());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(r);
  if (es.info() != Eigen::Success) return {};
  const Eigen::MatrixXcd e = es.eigenvectors().rightCols(K);  // eigenvalues ascending
  Eigen::MatrixXcd c(L, 2 * K);
  c << e.topRows(L), e.bottomRows(L);
  // TLS solution of E1 Psi = E2 (Roy & Kailath 1989, eq. 27).
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(c, Eigen::ComputeFullV);
  const Eigen::MatrixXcd v = svd.matrixV();
  const Eigen::MatrixXcd v12 = v.block(0, K, K, K), v22 = v.block(K, K, K, K);
  const Eigen::MatrixXcd psi = -v12 * v22.partialPivLu().inverse();
  return eigenvalues_of(psi);
}

Eigen::VectorXcd cadzow_denoise(const Eigen::VectorXcd& x, int K, int max_iterations, double tol) {
  if (!usable(x, K)) return x;
  const Index n = x.size(), L = n / 2, m = n - L;
  Eigen::VectorXcd y = x, prev = x;
  Eigen::MatrixXcd h(L + 1, m);
  for (int it = 0; it < max_iterations; ++it) {
    for (Index i = 0; i <= L; ++i)
      for (Index j = 0; j < m; ++j) h(i, j) = y(i + j);
    Eigen::BDCSVD<Eigen::MatrixXcd> svd(h, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const auto& s = svd.singularValues();
    // Already rank K (to tol): the Hankel lift is consistent with K exponentials.
    if (s.size() <= K || !(s(K) > tol * s(K - 1))) break;
    const Eigen::MatrixXcd low =
        svd.matrixU().leftCols(K) * s.head(K).asDiagonal() * svd.matrixV().leftCols(K).adjoint();
    // Project back onto Hankel matrices: mean of each anti-diagonal i + j = const.
    y.setZero();
    Eigen::VectorXd count = Eigen::VectorXd::Zero(n);
    for (Index i = 0; i <= L; ++i)
      for (Index j = 0; j < m; ++j) {
        y(i + j) += low(i, j);
        count(i + j) += 1;
      }
    for (Index k = 0; k < n; ++k) y(k) /= count(k);
    // Converged: the projections no longer move the sequence (1e-6 relative).
    const double change = (y - prev).norm();
    prev = y;
    if (change <= 1e-6 * y.norm()) break;
  }
  return y;
}

}  // namespace tof::solvers
