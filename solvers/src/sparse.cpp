#include "tof/solvers/sparse.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/QR>

#include "tof/conventions.h"
#include "tof/solvers/model.h"

namespace tof::solvers {

using Eigen::Index;

double default_range_max(std::span<const double> f) {
  const FrequencyGrid g = check_uniform(f);
  if (g.uniform) return kSpeedOfLight / (2.0 * g.df);
  std::vector<double> s(f.begin(), f.end());
  std::sort(s.begin(), s.end());
  double dmin = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < s.size(); ++i)
    if (s[i] - s[i - 1] > 0) dmin = std::min(dmin, s[i] - s[i - 1]);
  if (!std::isfinite(dmin)) return s.empty() ? 0 : kSpeedOfLight / (2.0 * s[0]);
  return kSpeedOfLight / (2.0 * dmin);
}

double lipschitz_bound(const Eigen::MatrixXcd& psi) {
  if (psi.size() == 0) return 0;
  Eigen::VectorXcd v = Eigen::VectorXcd::Ones(psi.cols()).normalized();
  double lam = 0;
  for (int it = 0; it < 200; ++it) {
    Eigen::VectorXcd w = psi.adjoint() * (psi * v);
    const double nw = w.norm();
    if (!(nw > 0)) break;
    v = w / nw;
    const bool done = std::abs(nw - lam) <= 1e-12 * nw;
    lam = nw;
    if (done) break;
  }
  return lam * 1.01;
}

RangeDictionary make_dictionary(std::span<const double> f, double range_min, double range_max, int oversampling) {
  RangeDictionary d;
  const std::size_t n = f.size();
  if (n < 2 || !(range_max > range_min) || oversampling < 1) return d;
  const auto [lo, hi] = std::minmax_element(f.begin(), f.end());
  const double df = (*hi - *lo) / static_cast<double>(n - 1);
  if (!(df > 0)) return d;
  d.step = kSpeedOfLight / (2.0 * oversampling * static_cast<double>(n) * df);
  const double count = std::ceil((range_max - range_min) / d.step);
  if (!(count >= 1) || count > 200000) return d;
  for (Index g = 0; g < static_cast<Index>(count); ++g) {
    const double r = range_min + static_cast<double>(g) * d.step;
    if (r >= range_max) break;
    d.ranges.push_back(r);
  }
  d.psi = vandermonde(f, d.ranges) / std::sqrt(static_cast<double>(n));
  d.lipschitz = lipschitz_bound(d.psi);
  return d;
}

std::vector<double> omp_ranges(const RangeDictionary& d, const Eigen::VectorXcd& m, int K, double stop_residual) {
  std::vector<Index> sel;
  Eigen::VectorXcd r = m;
  for (int k = 0; k < K; ++k) {
    if (stop_residual > 0 && r.norm() <= stop_residual) break;
    // Atom most correlated with the residual (thesis sec. 3.3).
    const Eigen::VectorXd c = (d.psi.adjoint() * r).cwiseAbs();
    Index best = -1;
    double bv = -1;
    for (Index g = 0; g < c.size(); ++g)
      if (c(g) > bv && std::find(sel.begin(), sel.end(), g) == sel.end()) {
        bv = c(g);
        best = g;
      }
    if (best < 0 || !(bv > 0)) break;
    sel.push_back(best);
    Eigen::MatrixXcd a(d.psi.rows(), static_cast<Index>(sel.size()));
    for (std::size_t i = 0; i < sel.size(); ++i) a.col(static_cast<Index>(i)) = d.psi.col(sel[i]);
    const Eigen::VectorXcd x = a.colPivHouseholderQr().solve(m);
    r = m - a * x;
  }
  std::vector<double> out;
  for (Index g : sel) out.push_back(d.ranges[static_cast<std::size_t>(g)]);
  return out;
}

Eigen::VectorXcd lasso_fista(const RangeDictionary& d, const Eigen::VectorXcd& m, double lambda, int max_iterations,
                             double tol) {
  const Index G = d.psi.cols();
  Eigen::VectorXcd x = Eigen::VectorXcd::Zero(G), y = x, xn(G);
  if (!(d.lipschitz > 0)) return x;
  const double step = 1.0 / d.lipschitz, thr = lambda * step;
  double t = 1;
  for (int it = 0; it < max_iterations; ++it) {
    // Gradient step on 0.5 ||m - Psi y||^2, then the prox of lambda ||.||_1 (complex soft threshold).
    const Eigen::VectorXcd z = y - step * (d.psi.adjoint() * (d.psi * y - m));
    for (Index g = 0; g < G; ++g) {
      const double a = std::abs(z(g));
      xn(g) = a > thr ? z(g) * ((a - thr) / a) : std::complex<double>(0, 0);
    }
    const double tn = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
    y = xn + ((t - 1.0) / tn) * (xn - x);
    const double change = (xn - x).norm(), size = xn.norm();
    x = xn;
    t = tn;
    if (change <= tol * size) break;
  }
  return x;
}

std::vector<double> lasso_peaks(const RangeDictionary& d, const Eigen::VectorXcd& x, int K) {
  const Index G = x.size();
  const Eigen::VectorXd a = x.cwiseAbs();
  std::vector<Index> peaks;
  for (Index g = 0; g < G; ++g) {
    if (!(a(g) > 0)) continue;
    const double left = g > 0 ? a(g - 1) : 0, right = g + 1 < G ? a(g + 1) : 0;
    if (a(g) >= left && a(g) > right) peaks.push_back(g);
  }
  std::stable_sort(peaks.begin(), peaks.end(), [&](Index i, Index j) { return a(i) > a(j); });
  if (static_cast<int>(peaks.size()) > K) peaks.resize(static_cast<std::size_t>(K));
  std::vector<double> out;
  for (Index p : peaks) {
    double w = 0, s = 0;
    for (Index g = p; g >= std::max<Index>(0, p - 2) && a(g) > 0; --g) {
      w += a(g);
      s += a(g) * d.ranges[static_cast<std::size_t>(g)];
    }
    for (Index g = p + 1; g <= std::min<Index>(G - 1, p + 2) && a(g) > 0; ++g) {
      w += a(g);
      s += a(g) * d.ranges[static_cast<std::size_t>(g)];
    }
    out.push_back(s / w);
  }
  return out;
}

double universal_lambda(double sigma, int G) { return sigma * std::sqrt(2.0 * std::log(std::max(2, G))); }

}  // namespace tof::solvers
