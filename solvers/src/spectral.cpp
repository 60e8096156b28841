#include "tof/solvers/spectral.h"

#include <algorithm>
#include <array>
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

// ---- matrix pencil in the unitary (real-valued) formulation ----------------------------------
// Covariance sizes L + 1 <= kMaxStackP use fixed-capacity (stack) matrices: at the sizes of ToF
// (L + 1 = 7 for N = 19) heap allocation would cost as much as the arithmetic.
constexpr int kMaxStackP = 24;

// a * conj(b) and a * b in real arithmetic (no NaN-recovery call of the C99 complex product).
inline cd mul_conj(cd a, cd b) {
  return {a.real() * b.real() + a.imag() * b.imag(), a.imag() * b.real() - a.real() * b.imag()};
}
inline cd mul(cd a, cd b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.imag() * b.real() + a.real() * b.imag()};
}

// Eigenvalues of a 3 x 3 complex matrix as the roots of its characteristic polynomial
// z^3 + c2 z^2 + c1 z + c0 (c2 = -trace, c1 = sum of the principal 2 x 2 minors, c0 = -det):
// Cardano on the depressed cubic (cube root of the larger-modulus branch, the second term from
// u v = -p / 3), then 3 Newton steps per root on the cubic. Accurate to rounding for distinct
// roots (the root error of a perturbed polynomial is ~ eps / |p'(z)|, i.e. eps / (|z_i - z_j|
// |z_i - z_k|), against eps cond(eigenvectors) for QR; for ToF poles on the unit circle one
// resolution cell apart |p'| >= (2 pi / N)^2). Empty (the caller falls back to the complex
// Schur QR) when a Newton step fails or the roots do not reproduce the trace and determinant.
// |z| as sqrt(|z|^2): no hypot call; exact enough for comparisons of quantities far from the
// overflow threshold (pole polynomial coefficients, |z| ~ 1).
inline double mag(cd z) { return std::sqrt(std::norm(z)); }

template <class CMat>
std::vector<cd> cubic_eigenvalues(const CMat& m) {
  const cd c2 = -(m(0, 0) + m(1, 1) + m(2, 2));
  const cd c1 = mul(m(0, 0), m(1, 1)) - mul(m(0, 1), m(1, 0)) + mul(m(0, 0), m(2, 2)) - mul(m(0, 2), m(2, 0)) +
                mul(m(1, 1), m(2, 2)) - mul(m(1, 2), m(2, 1));
  const cd det = m(0, 0) * (mul(m(1, 1), m(2, 2)) - mul(m(1, 2), m(2, 1))) -
                 m(0, 1) * (mul(m(1, 0), m(2, 2)) - mul(m(1, 2), m(2, 0))) +
                 m(0, 2) * (mul(m(1, 0), m(2, 1)) - mul(m(1, 1), m(2, 0)));
  const cd c0 = -det;
  // z = t - c2 / 3: t^3 + p t + q = 0.
  const cd sh = c2 / 3.0;
  const cd p = c1 - c2 * sh, q = (2.0 * sh * sh - c1) * sh + c0;
  const cd disc = std::sqrt(0.25 * q * q + p * p * p / 27.0);
  const cd w1 = -0.5 * q + disc, w2 = -0.5 * q - disc;
  const cd w = std::norm(w1) >= std::norm(w2) ? w1 : w2;
  std::vector<cd> z(3);
  if (std::norm(w) == 0) {
    z = {-sh, -sh, -sh};  // p = q = 0: triple root
  } else {
    const cd u = std::pow(w, 1.0 / 3.0);
    const cd v = -p / (3.0 * u);
    const cd om(-0.5, std::sqrt(3.0) / 2.0), om2 = std::conj(om);
    z = {u + v - sh, u * om + v * om2 - sh, u * om2 + v * om - sh};
  }
  const double scale = 1.0 + mag(c2) + mag(c1) + mag(c0);
  for (cd& r : z)
    for (int it = 0; it < 3; ++it) {
      const cd f = ((r + c2) * r + c1) * r + c0, df = (3.0 * r + 2.0 * c2) * r + c1;
      if (mag(f) <= 1e-17 * scale) break;
      if (!(std::norm(df) > 0)) return {};
      r -= f / df;
    }
  const cd sum = z[0] + z[1] + z[2], prod = z[0] * z[1] * z[2];
  for (const cd& r : z)
    if (!std::isfinite(r.real()) || !std::isfinite(r.imag())) return {};
  if (mag(sum + c2) > 1e-10 * scale || mag(prod - det) > 1e-10 * scale) return {};
  return z;
}

// Eigenvalues of a small complex matrix: closed form for K = 1, 2, 3 (cubic_eigenvalues) (the 2 x 2 characteristic
// polynomial, with the root of larger modulus first and the other from the product, Vieta, to
// avoid cancellation), Eigen's complex Schur QR (fixed capacity) otherwise or as fallback.
template <class CMat>
std::vector<cd> small_eigenvalues(const CMat& a) {
  const Index K = a.rows();
  if (K == 1) return {a(0, 0)};
  if (K == 2) {
    // z^2 - t z + d = 0, t = trace, d = det.
    const cd t = a(0, 0) + a(1, 1), d = mul(a(0, 0), a(1, 1)) - mul(a(0, 1), a(1, 0));
    const cd disc = std::sqrt(mul(t, t) - 4.0 * d);
    const cd q = 0.5 * (std::real(std::conj(t) * disc) >= 0 ? t + disc : t - disc);
    if (!(std::norm(q) > 0)) return {cd(0, 0), cd(0, 0)};
    return {q, d / q};
  }
  if (K == 3) {
    std::vector<cd> z = cubic_eigenvalues(a);
    if (!z.empty()) return z;
  }
  Eigen::ComplexEigenSolver<CMat> es(a, /*computeEigenvectors=*/false);
  std::vector<cd> z;
  if (es.info() != Eigen::Success) return z;
  for (Index i = 0; i < K; ++i) z.push_back(es.eigenvalues()(i));
  return z;
}

// Orthonormal basis (P x K, written to e) of the span of the K largest eigenvalues of the real
// symmetric positive semidefinite C, by orthogonal iteration on C^2 (Golub & Van Loan, Matrix
// Computations, sec. 8.2.4; convergence factor (lambda_{K+1} / lambda_K)^2 per step), started
// from the K columns of C^2 of largest norm and orthonormalised by modified Gram-Schmidt, twice
// (a column losing all but 1e-8 of its norm to the previous ones counts as vanished).
// Stops when a step moves the basis by ||E' - E (E^T E')||_F <= 1e-13; returns false (the caller
// then runs the full eigendecomposition) after 40 steps, or when a column vanishes. Only the
// subspace is needed: the poles do not depend on the basis chosen in it.
template <class RMat>
bool principal_subspace(const RMat& C, Index K, RMat& e) {
  const Index P = C.rows();
  if (K >= P) return false;
  // Coefficient-based (lazy) products: at these sizes the blocked GEMM/GEMV kernels' set-up costs
  // more than the arithmetic.
  const RMat C2 = C.lazyProduct(C);
  // Start: the K columns of C^2 with the largest norms.
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, RMat::MaxRowsAtCompileTime, 1> nrm = C2.colwise().squaredNorm().transpose();
  e.resize(P, K);
  for (Index k = 0; k < K; ++k) {
    Index best;
    nrm.maxCoeff(&best);
    e.col(k) = C2.col(best);
    nrm(best) = -1;
  }
  auto orthonormalise = [&](RMat& a) {
    for (int pass = 0; pass < 2; ++pass)
      for (Index k = 0; k < K; ++k) {
        const double n0 = a.col(k).norm();
        for (Index j = 0; j < k; ++j) a.col(k) -= a.col(j).dot(a.col(k)) * a.col(j);
        const double n = a.col(k).norm();
        if (!(n > 1e-8 * n0) || !(n > 0)) return false;  // (numerically) dependent column
        a.col(k) /= n;
      }
    return true;
  };
  if (!orthonormalise(e)) return false;
  RMat next(P, K), proj(K, K);
  for (int it = 0; it < 40; ++it) {
    next.noalias() = C2.lazyProduct(e);
    if (!orthonormalise(next)) return false;
    proj.noalias() = e.transpose().lazyProduct(next);
    const double move = (next - e.lazyProduct(proj)).norm();
    e = next;
    if (move <= 1e-13) return true;
  }
  return false;
}

// Matrix pencil with forward-backward averaging (Hua & Sarkar 1990), computed in the unitary
// real-valued form of Lee 1980 / Haardt & Nossek 1995 ("Unitary ESPRIT", IEEE TSP 43(5)):
//  1. R = F + J conj(F) J, F = X_f X_f^H the forward snapshot covariance
//     (F(i,k) = sum_{j<N-L} x_{j+i} conj(x_{j+k})), is the Gram matrix X X^H of fb_snapshots().
//     F is built from its first row and F(i+1,k+1) = F(i,k) - x_i conj(x_k) + x_{M+i} conj(x_{M+k})
//     (M = N - L): O(N L) instead of O(N L^2).
//  2. R is centro-Hermitian (J conj(R) J = R), so C = Q^H R Q is real symmetric for the sparse
//     unitary, left Pi-real Q of Haardt & Nossek eq. (7)-(8):
//       Q_{2n} = [I jI; J -jJ] / sqrt 2,  Q_{2n+1} = [I 0 jI; 0 sqrt2 0; J 0 -jJ] / sqrt 2.
//     C has R's eigenvalues, with eigenvectors Q e; a real symmetric eigenproblem is several
//     times cheaper than the complex Hermitian one of R.
//  3. U_s = Q E_s (E_s: an orthonormal basis of the K principal eigenvectors' span of C, by
//     principal_subspace, or the full eigendecomposition) is an orthonormal basis of the same
//     signal subspace as the K principal eigenvectors (or left singular vectors) of X, so the
//     poles are exactly those of the complex formulation: eig(U1^+ U2).
// GCC 12 reports Eigen's fixed-capacity eigensolver workspace as maybe-uninitialized (a false
// positive: SelfAdjointEigenSolver writes every entry it reads); silenced here only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
template <int MaxP>
std::vector<cd> unitary_mpencil(const Eigen::VectorXcd& x, int K, int L) {
  using CMat = Eigen::Matrix<cd, Eigen::Dynamic, Eigen::Dynamic, 0, MaxP, MaxP>;
  using RMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxP, MaxP>;
  const Index n = x.size(), P = L + 1, M = n - L, h = P / 2;
  // 1. Forward covariance F (upper triangle by the recursion, lower by Hermitian symmetry).
  CMat F(P, P);
  for (Index k = 0; k < P; ++k) {
    cd acc = 0;
    for (Index j = 0; j < M; ++j) acc += mul_conj(x(j), x(j + k));
    F(0, k) = acc;
  }
  for (Index i = 0; i < L; ++i)
    for (Index k = i; k < L; ++k) F(i + 1, k + 1) = F(i, k) - mul_conj(x(i), x(k)) + mul_conj(x(M + i), x(M + k));
  for (Index i = 1; i < P; ++i)
    for (Index k = 0; k < i; ++k) F(i, k) = std::conj(F(k, i));
  // 2. C(a, b) = Re(q_a^H R q_b), R(i, k) = F(i, k) + conj(F(L-i, L-k)). Column c of Q has the
  //    entries w at rows p: c < h: (c, s), (P-1-c, s); P odd, c = h: (h, 1); c = P-h+i (i < h):
  //    (i, j s), (P-1-i, -j s); s = 1 / sqrt 2.
  const double s = std::sqrt(0.5);
  struct QCol {
    Index p[2];
    cd w[2];
    int cnt;
  };
  std::array<QCol, (MaxP > 0 ? MaxP : 1)> qfixed;  // entries 0..P-1 are all assigned below
  std::vector<QCol> qdyn;
  QCol* q = qfixed.data();
  if constexpr (MaxP <= 0) {
    qdyn.resize(static_cast<std::size_t>(P));
    q = qdyn.data();
  }
  for (Index c = 0; c < h; ++c) q[c] = QCol{{c, P - 1 - c}, {cd(s, 0), cd(s, 0)}, 2};
  if (P % 2 == 1) q[h] = QCol{{h, h}, {cd(1, 0), cd(0, 0)}, 1};
  for (Index i = 0; i < h; ++i) q[P - h + i] = QCol{{i, P - 1 - i}, {cd(0, s), cd(0, -s)}, 2};
  auto r = [&](Index i, Index k) { return F(i, k) + std::conj(F(L - i, L - k)); };
  RMat C(P, P);
  for (Index a = 0; a < P; ++a)
    for (Index b = a; b < P; ++b) {
      cd acc = 0;
      for (int u = 0; u < q[a].cnt; ++u)
        for (int v = 0; v < q[b].cnt; ++v) acc += mul(mul_conj(q[b].w[v], q[a].w[u]), r(q[a].p[u], q[b].p[v]));
      C(a, b) = C(b, a) = acc.real();  // the imaginary part is zero (rounding)
    }
  // 3. Orthonormal basis E_s of the K-dimensional principal subspace of C, U_s = Q E_s.
  RMat es;
  if (!principal_subspace(C, K, es)) {
    Eigen::SelfAdjointEigenSolver<RMat> full(C);  // eigenvalues ascending: the last K columns
    if (full.info() != Eigen::Success) return {};
    es = full.eigenvectors().rightCols(K);
  }
  CMat us(P, K);
  for (Index k = 0; k < K; ++k) {
    const Index col = k;
    for (Index i = 0; i < h; ++i) {
      const double e1 = es(i, col), e2 = es(P - h + i, col);
      us(i, k) = cd(s * e1, s * e2);
      us(P - 1 - i, k) = cd(s * e1, -s * e2);
    }
    if (P % 2 == 1) us(h, k) = cd(es(h, col), 0);
  }
  // 4. Shift invariance: least squares U1 Psi = U2 (U1 = rows 0..L-1, U2 = rows 1..L),
  //    eig(Psi) = z_k (Hua & Sarkar 1990). U^H U = I gives U1^H U1 = I - v v^H with v^H the last
  //    row of U, whose inverse is I + v v^H / (1 - |v|^2) (Sherman-Morrison): no K x K
  //    factorisation. Empty when |v| ~ 1 (U1 rank deficient).
  CMat v = us.row(L).adjoint();
  const double d = 1.0 - v.squaredNorm();
  if (!(d > 1e-12)) return {};
  CMat g = us.topRows(L).adjoint().lazyProduct(us.bottomRows(L));  // U1^H U2
  CMat vg = v.adjoint().lazyProduct(g);
  CMat psi = g + v.lazyProduct(vg) / d;
  return small_eigenvalues(psi);
}
#pragma GCC diagnostic pop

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
  // Covariance sizes up to kMaxStackP on the stack (the ToF and coded cases), else on the heap.
  if (L + 1 <= 8) return unitary_mpencil<8>(x, K, L);
  if (L + 1 <= kMaxStackP) return unitary_mpencil<kMaxStackP>(x, K, L);
  return unitary_mpencil<Eigen::Dynamic>(x, K, L);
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
