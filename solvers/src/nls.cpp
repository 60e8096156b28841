#include "tof/solvers/nls.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "levenberg_marquardt.h"
#include "tof/conventions.h"
#include "tof/solvers/model.h"

namespace tof::solvers {

using Eigen::Index;

namespace {

// min || m - V(r) a ||^2 over [r_k, Re a_k, Im a_k] (levenberg_marquardt.h's problem).
struct NlsProblem {
  std::span<const double> f;
  const Eigen::VectorXcd& m;
  Eigen::VectorXd w;          // 4 pi f_n / c
  std::vector<double> r, rn;  // current and candidate ranges
  Eigen::VectorXcd a, an;     // current and candidate amplitudes
  double tol = 0;

  double cost_of(const std::vector<double>& rr, const Eigen::VectorXcd& aa) const {
    return (m - vandermonde(f, rr) * aa).squaredNorm();
  }

  // Real Jacobian of the model over [r_k, Re a_k, Im a_k], stacked [Re; Im]: A = Re(D^H D),
  // g = Re(D^H e).
  void linearize(Eigen::MatrixXd& A, Eigen::VectorXd& g) const {
    const Index n = m.size(), K = a.size();
    const Eigen::MatrixXcd v = vandermonde(f, r);
    const Eigen::VectorXcd e = m - v * a;
    Eigen::MatrixXcd d(n, 3 * K);
    for (Index k = 0; k < K; ++k) {
      d.col(k) =
          (v.col(k).array() * w.array().cast<std::complex<double>>() * std::complex<double>(0, -1) * a(k)).matrix();
      d.col(K + k) = v.col(k);
      d.col(2 * K + k) = v.col(k) * std::complex<double>(0, 1);
    }
    A = (d.adjoint() * d).real();
    g = (d.adjoint() * e).real();
  }

  double trial(const Eigen::VectorXd& step) {
    const Index K = a.size();
    rn = r;
    for (Index k = 0; k < K; ++k) rn[static_cast<std::size_t>(k)] += step(k);
    an = a;
    for (Index k = 0; k < K; ++k) an(k) += std::complex<double>(step(K + k), step(2 * K + k));
    return cost_of(rn, an);
  }

  // Converged when the relative cost decrease is below tol and the range step below sqrt(tol)
  // of the ranges' size (plus 1 mm).
  bool accept(const Eigen::VectorXd& step, double cost, double cn) {
    const Index K = a.size();
    const double rel = (cost - cn) / std::max(cost, 1e-300);
    double rstep = 0, rsize = 0;
    for (Index k = 0; k < K; ++k) {
      rstep += step(k) * step(k);
      rsize += rn[static_cast<std::size_t>(k)] * rn[static_cast<std::size_t>(k)];
    }
    r = rn;
    a = an;
    return rel < tol && std::sqrt(rstep) <= std::sqrt(tol) * (std::sqrt(rsize) + 1e-3);
  }
};

}  // namespace

NlsResult nls_refine(std::span<const double> f, const Eigen::VectorXcd& m, std::span<const double> ranges0,
                     int max_iterations, double tol) {
  NlsResult out;
  const Index n = m.size(), K = static_cast<Index>(ranges0.size());
  out.ranges.assign(ranges0.begin(), ranges0.end());
  if (K < 1 || n < 1) return out;
  // Start: least-squares amplitudes at the initial ranges.
  NlsProblem pb{f,  m,  Eigen::VectorXd(n), out.ranges, {}, vandermonde(f, out.ranges).colPivHouseholderQr().solve(m),
                {}, tol};
  double cost = pb.cost_of(pb.r, pb.a);
  for (Index i = 0; i < n; ++i) pb.w(i) = 2.0 * kTwoPi * f[static_cast<std::size_t>(i)] / kSpeedOfLight;
  detail::LmControl control;
  control.max_iterations = max_iterations;
  const detail::LmOutcome lm = detail::levenberg_marquardt<Eigen::MatrixXd, Eigen::VectorXd>(pb, cost, control);
  out.iterations = lm.iterations;
  out.converged = lm.stopped;  // no descent direction left, or the tolerances met
  out.ranges = pb.r;
  out.amplitudes.assign(pb.a.data(), pb.a.data() + pb.a.size());
  return out;
}

}  // namespace tof::solvers
