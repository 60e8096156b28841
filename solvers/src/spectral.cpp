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

// Poles from an orthonormal basis U (rows 0..L) of the signal subspace: least squares
// U1 Psi = U2 (U1 = rows 0..L-1, U2 = rows 1..L), eig(Psi) = z_k (shift invariance of the
// Vandermonde subspace, Hua & Sarkar 1990). U^H U = I gives U1^H U1 = I - v v^H with v^H the last
// row of U, whose inverse is I + v v^H / (1 - |v|^2) (Sherman-Morrison): no K x K factorisation.
// Empty when |v| ~ 1 (U1 rank deficient).
std::vector<cd> shift_invariance_poles(const Eigen::MatrixXcd& us) {
  const Index L = us.rows() - 1;
  const Eigen::VectorXcd v = us.row(L).adjoint();
  const double d = 1.0 - v.squaredNorm();
  if (!(d > 1e-12)) return {};
  const Eigen::MatrixXcd g = us.topRows(L).adjoint() * us.bottomRows(L);  // U1^H U2
  const Eigen::MatrixXcd psi = g + v * (v.adjoint() * g) / d;
  return eigenvalues_of(psi);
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
  // Smallest right singular vector of t = eigenvector of the smallest eigenvalue of the
  // (K+1) x (K+1) Gram matrix t^H t (eigenvalues ascending): much cheaper than an SVD of t.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(t.adjoint() * t);
  if (es.info() != Eigen::Success) return {};
  const Eigen::VectorXcd q = es.eigenvectors().col(0);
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
  // The K principal left singular vectors of X are the K principal eigenvectors of the
  // (L+1) x (L+1) Gram matrix X X^H (same subspace; one small Hermitian tridiagonal QL instead
  // of an SVD of the (L+1) x 2(N-L) matrix). Eigenvalues ascending: the last K columns.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(X * X.adjoint());
  if (es.info() != Eigen::Success) return {};
  const Eigen::MatrixXcd us = es.eigenvectors().rightCols(K);
  return shift_invariance_poles(us);
}

std::vector<cd> esprit_poles(const Eigen::VectorXcd& x, int K) {
  if (!usable(x, K)) return {};
  return esprit_poles(x, K, pencil_parameter(static_cast<int>(x.size()), K));
}

std::vector<cd> esprit_poles(const Eigen::VectorXcd& x, int K, int L) {
  if (!usable(x, K) || L < K || x.size() - L < 1) return {};
  const Index M = x.size() - L;  // forward snapshots
  Eigen::MatrixXcd r(L + 1, L + 1);
  if (L < 32) {
    const Eigen::MatrixXcd X = fb_snapshots(x, L);
    r.noalias() = X * X.adjoint();
  } else {
    // Large L: O(N L) instead of O(N L^2). Forward part F(i,k) = sum_{j<M} x_{j+i} conj(x_{j+k})
    // from its first row and F(i+1,k+1) = F(i,k) - x_i conj(x_k) + x_{M+i} conj(x_{M+k}); the
    // backward snapshots J conj(x_{j..j+L}) add B(i,k) = conj(F(L-i, L-k)).
    Eigen::MatrixXcd F(L + 1, L + 1);
    for (Index k = 0; k <= L; ++k) {
      cd acc = 0;
      for (Index j = 0; j < M; ++j) acc += x(j) * std::conj(x(j + k));
      F(0, k) = acc;
    }
    for (Index i = 0; i < L; ++i)
      for (Index k = i; k < L; ++k) F(i + 1, k + 1) = F(i, k) - x(i) * std::conj(x(k)) + x(M + i) * std::conj(x(M + k));
    for (Index i = 0; i <= L; ++i)
      for (Index k = 0; k < i; ++k) F(i, k) = std::conj(F(k, i));  // Hermitian
    for (Index i = 0; i <= L; ++i)
      for (Index k = 0; k <= L; ++k) r(i, k) = F(i, k) + std::conj(F(L - i, L - k));
  }
  r /= static_cast<double>(2 * M);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(r);
  if (es.info() != Eigen::Success) return {};
  const Eigen::MatrixXcd e = es.eigenvectors().rightCols(K);  // eigenvalues ascending
  Eigen::MatrixXcd c(L, 2 * K);
  c << e.topRows(L), e.bottomRows(L);
  // TLS solution of E1 Psi = E2 (Roy & Kailath 1989, eq. 27).
  // Right singular vectors of c = eigenvectors of the 2K x 2K Gram matrix c^H c; the TLS
  // solution uses the K smallest (eigenvalues ascending: columns 0..K-1). Psi = -V12 V22^-1 does
  // not depend on the basis chosen within that subspace.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> tls(c.adjoint() * c);
  if (tls.info() != Eigen::Success) return {};
  const Eigen::MatrixXcd& v = tls.eigenvectors();
  const Eigen::MatrixXcd v12 = v.block(0, 0, K, K), v22 = v.block(K, 0, K, K);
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
