// Internal: extreme eigenvalues and Cholesky factorisation of a small Hermitian (or real
// symmetric) matrix, shared by the normal-equation amplitude fit (model.cpp) and the
// real-amplitude refinement.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Eigenvalues>

#include "tof/conventions.h"

namespace tof::solvers::detail {

// Smallest and largest eigenvalue of a 1 x 1 to 3 x 3 Hermitian or real symmetric matrix in
// closed form, of a larger one by Eigen's QR iteration (reading the lower triangle): for 2 x 2
// mean -/+ sqrt(((g00 - g11) / 2)^2 + |g01|^2); for 3 x 3 the trigonometric solution of the
// characteristic cubic (Smith 1961, CACM 4(4) 168): B = (G - m I) / p, m = trace / 3,
// p^2 = ||G - m I||_F^2 / 6, lambda = m + 2 p cos(acos(det(B) / 2) / 3 + 2 pi j / 3).
// Absolute error ~ eps lambda_max, as for the QR-iteration eigenvalues it replaces.
// false when the iterative solver fails.
template <class Mat>
bool extreme_eigenvalues(const Mat& g, double& lmin, double& lmax) {
  using std::conj, std::norm, std::real;
  const auto n = g.rows();
  if (n == 1) {
    lmin = lmax = real(g(0, 0));
    return true;
  }
  if (n == 2) {
    const double m = 0.5 * (real(g(0, 0)) + real(g(1, 1))), d = 0.5 * (real(g(0, 0)) - real(g(1, 1)));
    const double r = std::sqrt(d * d + norm(g(1, 0)));
    lmin = m - r;
    lmax = m + r;
    return true;
  }
  if (n == 3) {
    using cd = std::complex<double>;
    const double m = (real(g(0, 0)) + real(g(1, 1)) + real(g(2, 2))) / 3.0;
    const double a = real(g(0, 0)) - m, b = real(g(1, 1)) - m, c = real(g(2, 2)) - m;
    const cd d = g(1, 0), e = g(2, 0), f = g(2, 1);  // lower triangle: G(1,0), G(2,0), G(2,1)
    const double off = norm(d) + norm(e) + norm(f);
    const double p2 = (a * a + b * b + c * c + 2.0 * off) / 6.0;
    if (!(p2 > 0)) {
      lmin = lmax = m;
      return true;
    }
    const double p = std::sqrt(p2);
    // det(G - m I) for Hermitian G = a (b c - |f|^2) - conj(d) (d c - conj(f) e) + conj(e) (d f - b e), real.
    const double det = (a * (b * c - norm(f)) - conj(d) * (d * c - conj(f) * e) + conj(e) * (d * f - b * e)).real();
    const double r = std::clamp(det / (2.0 * p2 * p), -1.0, 1.0);
    const double phi = std::acos(r) / 3.0;
    lmax = m + 2.0 * p * std::cos(phi);
    lmin = m + 2.0 * p * std::cos(phi + kTwoPi / 3.0);  // the smallest of the three
    return true;
  }
  const Eigen::SelfAdjointEigenSolver<Mat> es(g, Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) return false;
  lmin = es.eigenvalues()(0);
  lmax = es.eigenvalues()(n - 1);
  return true;
}

// Cholesky factorisation A = L L^H of a small Hermitian (or real symmetric) positive definite
// matrix in plain loops, reading the lower triangle (unrolled for fixed sizes; Eigen's LLT goes
// through its blocked triangular kernels even at 3 x 3). ok() is false when A is not
// (numerically) positive definite.
template <class Mat>
class SmallCholesky {
 public:
  using Scalar = typename Mat::Scalar;
  using Vec = Eigen::Matrix<Scalar, Mat::RowsAtCompileTime, 1, 0, Mat::MaxRowsAtCompileTime, 1>;
  explicit SmallCholesky(const Mat& a) : l_(a) {
    using Eigen::numext::conj, std::norm, std::real;
    const Eigen::Index n = a.rows();
    for (Eigen::Index j = 0; j < n; ++j) {
      double d = real(l_(j, j));
      for (Eigen::Index k = 0; k < j; ++k) d -= norm(l_(j, k));
      if (!(d > 0)) return;
      l_(j, j) = std::sqrt(d);
      for (Eigen::Index i = j + 1; i < n; ++i) {
        Scalar v = l_(i, j);
        for (Eigen::Index k = 0; k < j; ++k) v -= l_(i, k) * conj(l_(j, k));
        l_(i, j) = v / real(l_(j, j));
      }
    }
    ok_ = true;
  }
  bool ok() const { return ok_; }
  // A^-1 b (forward substitution with L, back substitution with L^H).
  Vec solve(const Vec& b) const {
    using Eigen::numext::conj, std::real;
    const Eigen::Index n = l_.rows();
    Vec y = b;
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index k = 0; k < i; ++k) y(i) -= l_(i, k) * y(k);
      y(i) /= real(l_(i, i));
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      for (Eigen::Index k = i + 1; k < n; ++k) y(i) -= conj(l_(k, i)) * y(k);
      y(i) /= real(l_(i, i));
    }
    return y;
  }
  Mat solve_columns(const Mat& b) const {
    Mat x = b;
    for (Eigen::Index c = 0; c < b.cols(); ++c) x.col(c) = solve(Vec(b.col(c)));
    return x;
  }
  // diag(A^-1)_i = sum_k |(L^-1)_{k i}|^2, column i of L^-1 by forward substitution.
  Eigen::Matrix<double, Mat::RowsAtCompileTime, 1, 0, Mat::MaxRowsAtCompileTime, 1> inverse_diagonal() const {
    using std::norm, std::real;
    const Eigen::Index n = l_.rows();
    Eigen::Matrix<double, Mat::RowsAtCompileTime, 1, 0, Mat::MaxRowsAtCompileTime, 1> d(n);
    Vec y = Vec::Zero(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index k = 0; k < i; ++k) y(k) = Scalar(0);
      y(i) = 1.0 / real(l_(i, i));
      double acc = norm(y(i));
      for (Eigen::Index k = i + 1; k < n; ++k) {
        Scalar v = Scalar(0);
        for (Eigen::Index j = i; j < k; ++j) v -= l_(k, j) * y(j);
        y(k) = v / real(l_(k, k));
        acc += norm(y(k));
      }
      d(i) = acc;
    }
    return d;
  }

 private:
  Mat l_;
  bool ok_ = false;
};

}  // namespace tof::solvers::detail
