#include "tof/solvers/nls.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "tof/conventions.h"
#include "tof/solvers/model.h"

namespace tof::solvers {

using Eigen::Index;

NlsResult nls_refine(std::span<const double> f, const Eigen::VectorXcd& m, std::span<const double> ranges0,
                     int max_iterations, double tol) {
  NlsResult out;
  const Index n = m.size(), K = static_cast<Index>(ranges0.size());
  out.ranges.assign(ranges0.begin(), ranges0.end());
  if (K < 1 || n < 1) return out;
  // Start: least-squares amplitudes at the initial ranges.
  Eigen::VectorXcd a = vandermonde(f, out.ranges).colPivHouseholderQr().solve(m);
  std::vector<double> r = out.ranges;
  auto cost_of = [&](const std::vector<double>& rr, const Eigen::VectorXcd& aa) {
    return (m - vandermonde(f, rr) * aa).squaredNorm();
  };
  double cost = cost_of(r, a), mu = -1;
  Eigen::VectorXd w(n);
  for (Index i = 0; i < n; ++i) w(i) = 2.0 * kTwoPi * f[static_cast<std::size_t>(i)] / kSpeedOfLight;
  double nu = 2;
  for (int it = 0; it < max_iterations; ++it) {
    out.iterations = it + 1;
    const Eigen::MatrixXcd v = vandermonde(f, r);
    const Eigen::VectorXcd e = m - v * a;
    // Real Jacobian of the model over [r_k, Re a_k, Im a_k], stacked [Re; Im].
    Eigen::MatrixXcd d(n, 3 * K);
    for (Index k = 0; k < K; ++k) {
      d.col(k) = (v.col(k).array() * w.array().cast<std::complex<double>>() * std::complex<double>(0, -1) * a(k)).matrix();
      d.col(K + k) = v.col(k);
      d.col(2 * K + k) = v.col(k) * std::complex<double>(0, 1);
    }
    const Eigen::MatrixXd A = (d.adjoint() * d).real();
    const Eigen::VectorXd g = (d.adjoint() * e).real();
    if (mu < 0) mu = 1e-3 * A.diagonal().maxCoeff();  // Nielsen's initial damping
    bool accepted = false;
    for (int inner = 0; inner < 30 && !accepted; ++inner) {
      Eigen::MatrixXd Ad = A;
      Ad.diagonal() += mu * A.diagonal().cwiseMax(1e-300);  // Marquardt scaling
      const Eigen::VectorXd step = Ad.ldlt().solve(g);
      if (!step.allFinite()) {
        mu *= nu;
        nu *= 2;
        continue;
      }
      std::vector<double> rn = r;
      for (Index k = 0; k < K; ++k) rn[static_cast<std::size_t>(k)] += step(k);
      Eigen::VectorXcd an = a;
      for (Index k = 0; k < K; ++k) an(k) += std::complex<double>(step(K + k), step(2 * K + k));
      const double cn = cost_of(rn, an);
      if (cn < cost) {
        const double rel = (cost - cn) / std::max(cost, 1e-300);
        double rstep = 0, rsize = 0;
        for (Index k = 0; k < K; ++k) {
          rstep += step(k) * step(k);
          rsize += rn[static_cast<std::size_t>(k)] * rn[static_cast<std::size_t>(k)];
        }
        r = rn;
        a = an;
        cost = cn;
        mu = std::max(mu / 3.0, 1e-300);
        nu = 2;
        accepted = true;
        if (rel < tol && std::sqrt(rstep) <= std::sqrt(tol) * (std::sqrt(rsize) + 1e-3)) out.converged = true;
      } else {
        mu *= nu;
        nu *= 2;
      }
    }
    if (!accepted || out.converged) {
      out.converged = true;  // no descent direction left: a (local) minimum to working precision
      break;
    }
  }
  out.ranges = r;
  out.amplitudes.assign(a.data(), a.data() + a.size());
  return out;
}

}  // namespace tof::solvers
