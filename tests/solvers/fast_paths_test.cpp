// The fast paths of the matrix pencil pipeline against independent, plain
// implementations written here from their definitions:
//  - mpencil_poles (unitary real-valued form, stack matrices, closed-form K <= 2 eigenvalues)
//    against the textbook complex form: Jacobi SVD of the forward-backward snapshot matrix,
//    least-squares shift invariance U1 Psi = U2 by SVD, eig(Psi) (Hua & Sarkar 1990);
//  - fit_amplitudes (phase recurrence for V, normal equations or QR) against a Jacobi-SVD least
//    squares on V(n, k) = exp(-j 4 pi f_n r_k / c) (docs/conventions.md) built entry by entry.
// Both sides are the same estimator, so they must agree to rounding on noisy data as well.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "synth.h"
#include "tof/conventions.h"
#include "tof/solvers/model.h"
#include "tof/solvers/spectral.h"

namespace tof::solvers {
namespace {

using test::cd;

// Textbook matrix pencil with forward-backward averaging (Hua & Sarkar 1990; the
// forward-backward columns J conj(x_{j..j+L}) as documented in spectral.h).
std::vector<cd> reference_mpencil(const std::vector<cd>& x, int K) {
  const int n = static_cast<int>(x.size()), L = pencil_parameter(n, K), m = n - L;
  Eigen::MatrixXcd X(L + 1, 2 * m);
  for (int j = 0; j < m; ++j)
    for (int i = 0; i <= L; ++i) {
      X(i, j) = x[j + i];
      X(i, m + j) = std::conj(x[j + L - i]);
    }
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(X, Eigen::ComputeThinU);
  const Eigen::MatrixXcd u = svd.matrixU().leftCols(K);
  const Eigen::MatrixXcd u1 = u.topRows(L), u2 = u.bottomRows(L);
  const Eigen::MatrixXcd psi =
      Eigen::JacobiSVD<Eigen::MatrixXcd>(u1, Eigen::ComputeThinU | Eigen::ComputeThinV).solve(u2);
  const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(psi, false);
  std::vector<cd> z;
  for (int i = 0; i < K; ++i) z.push_back(es.eigenvalues()(i));
  return z;
}

std::vector<cd> sorted_by_arg(std::vector<cd> z) {
  std::sort(z.begin(), z.end(), [](cd a, cd b) { return std::arg(a) < std::arg(b); });
  return z;
}

// N covers odd and even covariance sizes L + 1 (7, 8, 9, 11) and the heap path beyond 24
// (N = 76: L + 1 = 26; N = 73: 25); K = 1, 2 use the closed-form eigenvalues, K >= 3 the QR.
// Noise 0.02 leaves a wide eigen-gap (the orthogonal iteration converges in 1 - 2 steps); at
// 0.3 the gap is narrow and it takes several, which tests its stopping rule.
TEST(MpencilFastPath, MatchesTextbookComplexFormOnNoisyData) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (double noise : {0.02, 0.3}) {
    for (int N : {7, 13, 19, 21, 25, 31, 59, 73, 76})
      for (int K = 1; K <= 4 && 2 * K + 1 <= N; ++K) {
        const std::vector<double> f = test::uniform_frequencies(20e6, 10e6, N);
        const double R = kSpeedOfLight / (2 * 10e6), cell = R / (N - 1);
        for (int trial = 0; trial < 20; ++trial) {
          // K ranges on a jittered grid with at least 2 resolution cells between neighbours.
          std::vector<double> r;
          const double start = u(rng) * R;
          for (int k = 0; k < K; ++k) r.push_back(std::fmod(start + k * (R / K) + 0.3 * u(rng) * cell, R));
          std::vector<cd> a;
          for (int k = 0; k < K; ++k) a.push_back(std::polar(0.5 + 0.5 * u(rng), 6.28 * u(rng)));
          std::vector<cd> x = test::synth(f, r, a);
          test::add_noise(x, noise, rng);
          const Eigen::VectorXcd xv = Eigen::Map<const Eigen::VectorXcd>(x.data(), N);
          const std::vector<cd> got = sorted_by_arg(mpencil_poles(xv, K)),
                                want = sorted_by_arg(reference_mpencil(x, K));
          ASSERT_EQ(got.size(), static_cast<std::size_t>(K)) << "N=" << N << " K=" << K;
          // Same estimator: agreement to rounding, amplified at most by the conditioning of the
          // K-dimensional subspace (eigen-gap) and of Psi's eigenvalues; 1e-9 is >1e5 eps.
          for (int k = 0; k < K; ++k)
            EXPECT_LT(std::abs(got[k] - want[k]), 1e-9)
                << "noise " << noise << " N=" << N << " K=" << K << " trial " << trial;
        }
      }
  }
}

Eigen::MatrixXcd reference_vandermonde(const std::vector<double>& f, const std::vector<double>& r) {
  Eigen::MatrixXcd v(f.size(), r.size());
  for (std::size_t n = 0; n < f.size(); ++n)
    for (std::size_t k = 0; k < r.size(); ++k)
      v(n, k) = std::polar(1.0, -2.0 * kPi * f[n] * 2.0 * r[k] / kSpeedOfLight);
  return v;
}

// Exactly uniform, nearly uniform (deviations 1e-10 relative, inside check_uniform's 1e-9, which
// exercises the phase correction of the recurrence) and non-uniform lists; a well-conditioned
// (normal equations) and an ill-conditioned (two returns 2e-4 cells apart: cond(V) > 1e3, QR)
// range set. Reference: Jacobi SVD least squares on the entry-by-entry V.
TEST(FitAmplitudesFastPath, MatchesSvdLeastSquares) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  const int N = 59;
  std::vector<std::vector<double>> lists(3, test::uniform_frequencies(1e6 / 0.05, 20e6, N));
  for (int n = 0; n < N; ++n) lists[1][n] *= 1.0 + 1e-10 * std::sin(1.0 + n);
  for (int n = 0; n < N; ++n) lists[2][n] = 20e6 + 10e6 * n + 3e6 * std::sin(0.7 * n);
  const double cell = kSpeedOfLight / (2 * 20e6 * (N - 1));
  const std::vector<std::vector<double>> range_sets = {{0.9, 2.3, 5.1}, {1.7, 1.7 + 2e-4 * cell, 4.0}};
  for (const auto& f : lists)
    for (const auto& r : range_sets) {
      Eigen::VectorXcd m(N);
      for (int n = 0; n < N; ++n) m(n) = cd(g(rng), g(rng));
      const Eigen::MatrixXcd v = reference_vandermonde(f, r);
      const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(v, Eigen::ComputeThinU | Eigen::ComputeThinV);
      const Eigen::VectorXcd a = svd.solve(m);
      const double cond = svd.singularValues()(0) / svd.singularValues()(2);
      PixelResult res;
      fit_amplitudes(f, m, r, 1e300, res);
      ASSERT_EQ(res.amplitudes.size(), 3u);
      // Least-squares perturbation bound ~ eps cond^2 ||m|| / s_min (Golub & Van Loan 5.3.8):
      // 1e-12 relative for the well-conditioned set, cond^2 1e-15 for the ill-conditioned one.
      const double tol = std::max(1e-12, 1e-15 * cond * cond) * a.norm();
      for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(res.amplitudes[k] - a(k)), tol) << "k=" << k << " cond " << cond;
      EXPECT_NEAR(res.residual, (m - v * a).norm(), 1e-9 * m.norm());
      EXPECT_NEAR(res.condition, cond, 1e-6 * cond);
    }
}

}  // namespace
}  // namespace tof::solvers
