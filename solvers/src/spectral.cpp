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
// Covariance sizes L + 1 <= kMaxStackP use a stack workspace: at the sizes of ToF (L + 1 = 7
// for N = 19) heap allocation would cost as much as the arithmetic.
constexpr int kMaxStackP = 24;

// a * b in real arithmetic (no NaN-recovery call of the C99 complex product).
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
    const cd u = std::polar(std::cbrt(mag(w)), std::arg(w) / 3.0);  // principal cube root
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

// Workspace of the unitary matrix pencil for covariance size P: real and imaginary planes of
// the forward covariance F and of U_s, the real C, C^2, two P x K bases and one P-vector, all
// column-major. Plain doubles: a std::complex array would be zeroed on construction.
struct PencilWork {
  double *fr, *fi, *c, *c2, *e, *next, *vec, *ur, *ui;
  static std::size_t doubles(Index P) { return static_cast<std::size_t>(8 * P * P + P); }
  PencilWork(double* w, Index P) {
    const Index p2 = P * P;
    fr = w, fi = w + p2, c = w + 2 * p2, c2 = w + 3 * p2, e = w + 4 * p2, next = w + 5 * p2;
    ur = w + 6 * p2, ui = w + 7 * p2, vec = w + 8 * p2;
  }
};

// Orthonormal basis (P x K, in w.e) of the span of the K largest eigenvalues of the real
// symmetric positive semidefinite C = w.c, by orthogonal iteration on C^2 (Golub & Van Loan,
// Matrix Computations, sec. 8.2.4; convergence factor rho = (lambda_{K+1} / lambda_K)^2 per
// step), started from the K columns of C^2 of largest norm and orthonormalised by modified
// Gram-Schmidt, with a second pass for a column that lost more than 1 - 1/sqrt 2 of its norm
// (Daniel, Gragg, Kaufman & Stewart 1976; "twice is enough"); a column losing all but 1e-8 of
// its norm in a pass counts as vanished. Stops when the basis error left after a step, estimated
// as rho move / (1 - rho) from the step ||E' - E (E^T E')||_F and the observed rho (the ratio of
// two successive steps, when < 1/2), or the step itself is <= 1e-13; returns false (the caller
// then runs the full eigendecomposition) after 40 steps, or when a column vanishes. Only the
// subspace is needed: the poles do not depend on the basis chosen in it. Plain loops: at
// P <= 24 Eigen's expression and kernel set-up cost more than the arithmetic.
constexpr double kReorthogonalise = 0.7071067811865476;  // 1 / sqrt 2
template <int FixedP, int FixedK>
bool principal_subspace(Index P_, Index K_, const PencilWork& w) {
  const Index P = FixedP > 0 ? FixedP : P_, K = FixedK > 0 ? FixedK : K_;
  if (K >= P) return false;
  const double* C = w.c;
  double *c2 = w.c2, *e = w.e, *next = w.next, *vec = w.vec;
  for (Index b = 0; b < P; ++b)
    for (Index a = 0; a <= b; ++a) {
      double acc = 0;
      for (Index k = 0; k < P; ++k) acc += C[k * P + a] * C[b * P + k];  // C(a, k) = C(k, a)
      c2[b * P + a] = c2[a * P + b] = acc;
    }
  const auto dot = [P](const double* a, const double* b) {
    double acc = 0;
    for (Index i = 0; i < P; ++i) acc += a[i] * b[i];
    return acc;
  };
  // Start: the K columns of C^2 with the largest norms.
  for (Index b = 0; b < P; ++b) vec[b] = dot(c2 + b * P, c2 + b * P);
  for (Index k = 0; k < K; ++k) {
    const Index best = std::max_element(vec, vec + P) - vec;
    std::copy(c2 + best * P, c2 + best * P + P, e + k * P);
    vec[best] = -1;
  }
  const auto orthonormalise = [&](double* a) {
    for (Index k = 0; k < K; ++k) {
      double* ak = a + k * P;
      double n = std::sqrt(dot(ak, ak));
      for (int pass = 0; pass < 2; ++pass) {
        const double n0 = n;
        for (Index j = 0; j < k; ++j) {
          const double* aj = a + j * P;
          const double t = dot(aj, ak);
          for (Index i = 0; i < P; ++i) ak[i] -= t * aj[i];
        }
        n = std::sqrt(dot(ak, ak));
        if (!(n > 1e-8 * n0) || !(n > 0)) return false;  // (numerically) dependent column
        if (n >= kReorthogonalise * n0) break;
      }
      for (Index i = 0; i < P; ++i) ak[i] /= n;
    }
    return true;
  };
  if (!orthonormalise(e)) return false;
  double prev2 = 0;
  for (int it = 0; it < 40; ++it) {
    for (Index k = 0; k < K; ++k) {  // next = C^2 E
      double* nk = next + k * P;
      std::fill(nk, nk + P, 0.0);
      for (Index j = 0; j < P; ++j) {
        const double t = e[k * P + j];
        const double* col = c2 + j * P;
        for (Index i = 0; i < P; ++i) nk[i] += col[i] * t;
      }
    }
    if (!orthonormalise(next)) return false;
    double move2 = 0;  // ||E' - E (E^T E')||_F^2, column by column
    for (Index k = 0; k < K; ++k) {
      const double* nk = next + k * P;
      std::copy(nk, nk + P, vec);
      for (Index j = 0; j < K; ++j) {
        const double* ej = e + j * P;
        const double t = dot(ej, nk);
        for (Index i = 0; i < P; ++i) vec[i] -= t * ej[i];
      }
      move2 += dot(vec, vec);
    }
    std::copy(next, next + P * K, e);
    // The error left in E after this step is ~ rho move / (1 - rho), with rho = move / previous
    // move the observed convergence factor: stop when that or the move itself is <= 1e-13.
    if (move2 <= 1e-26) return true;
    if (it > 0) {  // a convergence factor needs two steps
      const double rho2 = move2 / prev2;
      if (rho2 < 0.25 && move2 * rho2 <= 1e-26 * (1 - std::sqrt(rho2)) * (1 - std::sqrt(rho2))) return true;
    }
    prev2 = move2;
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
//     Since J conj(Q) = Q, q_a^H J conj(F) J q_b = conj(q_a^H F q_b): C = 2 Re(Q^H F Q), so R
//     itself is never formed. C has R's eigenvalues, with eigenvectors Q e; a real symmetric
//     eigenproblem is several times cheaper than the complex Hermitian one of R.
//  3. U_s = Q E_s (E_s: an orthonormal basis of the K principal eigenvectors' span of C, by
//     principal_subspace, or the full eigendecomposition) is an orthonormal basis of the same
//     signal subspace as the K principal eigenvectors (or left singular vectors) of X, so the
//     poles are exactly those of the complex formulation: eig(U1^+ U2).
template <int FixedP, int FixedK>
std::vector<cd> unitary_mpencil(const Eigen::VectorXcd& x, int K_, int L_, const PencilWork& w) {
  const Index P = FixedP > 0 ? FixedP : L_ + 1, L = P - 1, K = FixedK > 0 ? FixedK : K_;
  const Index n = x.size(), M = n - L, h = P / 2;
  const auto xr = [&](Index i) { return x(i).real(); };
  const auto xi = [&](Index i) { return x(i).imag(); };
  // 1. Upper triangle of F (F(i,k) at fr/fi[k P + i], i <= k); F(i,k), i > k, is conj(F(k,i)).
  for (Index k = 0; k < P; ++k) {
    double ar = 0, ai = 0;
    for (Index j = 0; j < M; ++j) {  // x_j conj(x_{j+k})
      ar += xr(j) * xr(j + k) + xi(j) * xi(j + k);
      ai += xi(j) * xr(j + k) - xr(j) * xi(j + k);
    }
    w.fr[k * P] = ar;
    w.fi[k * P] = ai;
  }
  for (Index i = 0; i < L; ++i)
    for (Index k = i; k < L; ++k) {
      const Index a = M + i, b = M + k;
      w.fr[(k + 1) * P + i + 1] = w.fr[k * P + i] - (xr(i) * xr(k) + xi(i) * xi(k)) + (xr(a) * xr(b) + xi(a) * xi(b));
      w.fi[(k + 1) * P + i + 1] = w.fi[k * P + i] - (xi(i) * xr(k) - xr(i) * xi(k)) + (xi(a) * xr(b) - xr(a) * xi(b));
    }
  for (Index k = 0; k < P; ++k)  // lower triangle by Hermitian symmetry
    for (Index i = k + 1; i < P; ++i) {
      w.fr[k * P + i] = w.fr[i * P + k];
      w.fi[k * P + i] = -w.fi[i * P + k];
    }
  const auto fr = [&](Index i, Index k) { return w.fr[k * P + i]; };
  const auto fi = [&](Index i, Index k) { return w.fi[k * P + i]; };
  // 2. C(a, b) = 2 Re(q_a^H F q_b), q_c the columns of Q: for c < h, s (e_c + e_c'); P odd, c = h:
  //    e_h; c = P-h+i (i < h): j s (e_i - e_i'); s = 1/sqrt 2, i' = P-1-i. Expanded per pair of
  //    column kinds (A: c < h, M: the middle, B: the rest), with row indices i of q_a and k of
  //    q_b: AA: Re(F_ik + F_ik' + F_i'k + F_i'k'); AM: sqrt2 Re(F_ih + F_i'h);
  //    AB: -Im(F_ik - F_ik' + F_i'k - F_i'k'); MM: 2 Re F_hh; MB: -sqrt2 Im(F_hk - F_hk');
  //    BB: Re(F_ik - F_ik' - F_i'k + F_i'k').
  const double s = std::sqrt(0.5), r2 = std::sqrt(2.0);
  enum Kind { A, Mid, B };
  const auto kind = [&](Index c, Index& i) {
    if (c < h) return i = c, A;
    if (P % 2 == 1 && c == h) return i = h, Mid;
    return i = c - (P - h), B;
  };
  for (Index b = 0; b < P; ++b) {
    Index k;
    const Kind kb = kind(b, k);
    const Index kc = P - 1 - k;
    for (Index a = 0; a <= b; ++a) {
      Index i;
      const Kind ka = kind(a, i);
      const Index ic = P - 1 - i;
      double v;
      if (ka == A && kb == A)
        v = fr(i, k) + fr(i, kc) + fr(ic, k) + fr(ic, kc);
      else if (ka == A && kb == Mid)
        v = r2 * (fr(i, h) + fr(ic, h));
      else if (ka == A)
        v = -(fi(i, k) - fi(i, kc) + fi(ic, k) - fi(ic, kc));
      else if (ka == Mid && kb == Mid)
        v = 2.0 * fr(h, h);
      else if (ka == Mid)
        v = -r2 * (fi(h, k) - fi(h, kc));
      else
        v = fr(i, k) - fr(i, kc) - fr(ic, k) + fr(ic, kc);
      w.c[b * P + a] = w.c[a * P + b] = v;
    }
  }
  // 3. Orthonormal basis E_s of the K-dimensional principal subspace of C, U_s = Q E_s.
  if (!principal_subspace<FixedP, FixedK>(P, K, w)) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> full(Eigen::Map<const Eigen::MatrixXd>(w.c, P, P));
    if (full.info() != Eigen::Success) return {};
    Eigen::Map<Eigen::MatrixXd>(w.e, P, K) = full.eigenvectors().rightCols(K);  // eigenvalues ascending
  }
  for (Index k = 0; k < K; ++k) {
    const double* ek = w.e + k * P;
    double *ur = w.ur + k * P, *ui = w.ui + k * P;
    for (Index i = 0; i < h; ++i) {
      const double e1 = s * ek[i], e2 = s * ek[P - h + i];
      ur[i] = e1, ui[i] = e2;
      ur[P - 1 - i] = e1, ui[P - 1 - i] = -e2;
    }
    if (P % 2 == 1) ur[h] = ek[h], ui[h] = 0;
  }
  // 4. Shift invariance: least squares U1 Psi = U2 (U1 = rows 0..L-1, U2 = rows 1..L),
  //    eig(Psi) = z_k (Hua & Sarkar 1990). U^H U = I gives U1^H U1 = I - v v^H with v^H the last
  //    row of U, whose inverse is I + v v^H / (1 - |v|^2) (Sherman-Morrison): no K x K
  //    factorisation. Empty when |v| ~ 1 (U1 rank deficient).
  const auto u = [&](Index r, Index k) { return cd(w.ur[k * P + r], w.ui[k * P + r]); };
  double v2 = 0;
  for (Index k = 0; k < K; ++k) v2 += std::norm(u(L, k));
  const double d = 1.0 - v2;
  if (!(d > 1e-12)) return {};
  const auto pole_matrix = [&](auto psi) {
    for (Index b = 0; b < K; ++b)
      for (Index a = 0; a < K; ++a) {
        double gr = 0, gi = 0;  // g(a, b) = (U1^H U2)(a, b)
        const double *ar = w.ur + a * P, *ai = w.ui + a * P, *br = w.ur + b * P + 1, *bi = w.ui + b * P + 1;
        for (Index r = 0; r < L; ++r) {
          gr += ar[r] * br[r] + ai[r] * bi[r];
          gi += ar[r] * bi[r] - ai[r] * br[r];
        }
        psi(a, b) = cd(gr, gi);
      }
    // Psi = g + v (v^H g) / d, v = conj(row L of U): (v^H g)(b) = sum_a U(L, a) g(a, b).
    for (Index b = 0; b < K; ++b) {
      cd vg = 0;
      for (Index a = 0; a < K; ++a) vg += mul(u(L, a), psi(a, b));
      vg /= d;
      for (Index a = 0; a < K; ++a) psi(a, b) += mul(std::conj(u(L, a)), vg);
    }
    return small_eigenvalues(psi);
  };
  if (K <= 3) return pole_matrix(Eigen::Matrix<cd, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>(K, K));
  return pole_matrix(Eigen::MatrixXcd(K, K));
}

}  // namespace

int pencil_parameter(int N, int K) { return std::max(K, static_cast<int>(std::lround(N / 3.0))); }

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
  // Workspace on the stack for covariance sizes up to kMaxStackP (the ToF and coded cases),
  // else on the heap; left uninitialised (every entry read is written first).
  const std::size_t need = PencilWork::doubles(L + 1);
  constexpr std::size_t kStack = 8 * kMaxStackP * kMaxStackP + kMaxStackP;
  if (need <= kStack) {
    double buf[kStack];
    const PencilWork w(buf, L + 1);
    // Compile-time sizes for the common ToF case (K = 3, N = 19 phasors or 19 coefficients of the
    // coded case: L + 1 = 7): the short loops unroll.
    if (L + 1 == 7 && K == 3) return unitary_mpencil<7, 3>(x, K, L, w);
    return unitary_mpencil<0, 0>(x, K, L, w);
  }
  std::vector<double> heap(need);
  return unitary_mpencil<0, 0>(x, K, L, PencilWork(heap.data(), L + 1));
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
