#include "tof/solvers/model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/SVD>

#include "tof/conventions.h"

namespace tof::solvers {

namespace {
// Reported condition number of a rank-deficient V (finite, survives a float32 cast).
constexpr double kConditionCap = 1e30;
}  // namespace

bool frequencies_valid(std::span<const double> f) {
  if (f.empty()) return false;
  for (double v : f)
    if (!std::isfinite(v) || !(v > 0)) return false;
  return true;
}

FrequencyGrid check_uniform(std::span<const double> f) {
  FrequencyGrid g;
  const std::size_t n = f.size();
  if (n < 2 || !frequencies_valid(f)) return g;
  const double df = (f[n - 1] - f[0]) / static_cast<double>(n - 1);
  if (!(df > 0)) return g;
  const double tol = 1e-9 * (f[0] + static_cast<double>(n) * df);
  for (std::size_t i = 0; i < n; ++i)
    if (std::abs(f[i] - f[0] - static_cast<double>(i) * df) > tol) return g;
  g.uniform = true;
  g.f0 = f[0];
  g.df = df;
  return g;
}

Eigen::MatrixXcd vandermonde(std::span<const double> f, std::span<const double> r) {
  Eigen::MatrixXcd v(static_cast<Eigen::Index>(f.size()), static_cast<Eigen::Index>(r.size()));
  for (std::size_t k = 0; k < r.size(); ++k)
    for (std::size_t n = 0; n < f.size(); ++n) {
      // REFERENCE.md: exp(-j 2 pi f tau), tau = 2 r / c.
      const double ph = -2.0 * kTwoPi * f[n] * r[k] / kSpeedOfLight;
      v(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(k)) = cd(std::cos(ph), std::sin(ph));
    }
  return v;
}

Eigen::VectorXcd phasor_model(std::span<const double> f, std::span<const double> r, std::span<const cd> a) {
  Eigen::VectorXcd m = Eigen::VectorXcd::Zero(static_cast<Eigen::Index>(f.size()));
  const Eigen::MatrixXcd v = vandermonde(f, r);
  for (std::size_t k = 0; k < r.size() && k < a.size(); ++k) m += v.col(static_cast<Eigen::Index>(k)) * a[k];
  return m;
}

double pole_to_range(cd z, double df) {
  // z = exp(-j 2 pi df 2 r / c)  =>  2 pi df 2 r / c = -arg z (mod 2 pi).
  double ph = -std::arg(z);
  if (ph < 0) ph += kTwoPi;
  if (ph >= kTwoPi) ph -= kTwoPi;
  double r = kSpeedOfLight * ph / (2.0 * kTwoPi * df);
  const double r_amb = kSpeedOfLight / (2.0 * df);
  if (!(r < r_amb)) r = 0;  // ph rounded to 2 pi
  return r;
}

void fit_amplitudes(std::span<const double> f, const Eigen::VectorXcd& m, std::vector<double> ranges,
                    double max_condition, PixelResult& res) {
  std::sort(ranges.begin(), ranges.end());
  const Eigen::MatrixXcd v = vandermonde(f, ranges);
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(v, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& s = svd.singularValues();
  const double smax = s.size() ? s(0) : 0;
  const double smin = s.size() ? s(s.size() - 1) : 0;
  res.K = static_cast<int>(ranges.size());
  res.ranges = ranges;
  res.amplitudes.assign(ranges.size(), cd(0, 0));
  // Rank-deficient V (coincident ranges): report, and solve with the SVD's pseudo-inverse.
  const bool deficient = !(smin > 1e-13 * smax);
  res.condition = deficient ? kConditionCap : std::min(smax / smin, kConditionCap);
  svd.setThreshold(1e-13);
  const Eigen::VectorXcd a = svd.solve(m);
  for (std::size_t k = 0; k < ranges.size(); ++k) res.amplitudes[k] = a(static_cast<Eigen::Index>(k));
  res.residual = (m - v * a).norm();
  if (deficient || res.condition > max_condition) res.status = Status::IllConditioned;
}

}  // namespace tof::solvers
