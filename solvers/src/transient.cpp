#include "tof/solvers/transient.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>

#include "batch.h"
#include "levenberg_marquardt.h"
#include "tof/conventions.h"

namespace tof::solvers {

using Eigen::Index;

namespace {

// erfcx(z) = exp(z^2) erfc(z) for z >= 0 without overflow: direct below 5 (exp(25) erfc(5) is
// well inside double range and std::erfc keeps ~1e-15 relative accuracy there), else the
// Laplace continued fraction erfc(z) = exp(-z^2)/sqrt(pi) / (z + (1/2)/(z + 1/(z + (3/2)/(z + ...))))
// (Abramowitz & Stegun 7.1.14), 60 levels: converged to double precision for z >= 5.
double erfcx(double z) {
  if (z < 5.0) return std::exp(z * z) * std::erfc(z);
  double f = z;
  for (int k = 60; k >= 1; --k) f = z + 0.5 * k / f;
  return 1.0 / (std::sqrt(kPi) * f);
}

// E(x) = integral_0^inf exp(-b u) exp(-(x - u)^2 / (2 s^2)) du (header). With
// z = (b s^2 - x) / (s sqrt 2): b^2 s^2 / 2 - b x = z^2 - x^2 / (2 s^2), so for z > 0
// E = s sqrt(pi/2) exp(-x^2 / 2 s^2) erfcx(z) (no overflow of exp * erfc), and for z <= 0 the
// exponent b^2 s^2 / 2 - b x <= -b^2 s^2 / 2 <= 0 and erfc(z) in [1, 2]: the direct form is safe.
double emg(double x, double s, double b) {
  const double z = (b * s * s - x) / (s * std::sqrt(2.0));
  const double c = s * std::sqrt(kPi / 2.0);
  if (z > 0) return c * std::exp(-x * x / (2 * s * s)) * erfcx(z);
  return c * std::exp(b * b * s * s / 2 - b * x) * std::erfc(z);
}

double gauss(double x, double s) { return std::exp(-x * x / (2 * s * s)); }

// Parameter vector: [t_0, a_0, ..., t_K, a_K, (tS, aS, ln bS)] (spike 0 need not be the
// earliest during the fit; sorted at the end).
struct Problem {
  std::span<const double> y;
  double t0, dt, sigma;
  int spikes;
  bool tail;
  bool tie = false;  // onset tS = time of spike 0 (not a parameter)
  // Indices of tS, aS, ln bS in the parameter vector.
  Index its() const { return tie ? 0 : 2 * spikes; }
  Index ias() const { return tie ? 2 * spikes : 2 * spikes + 1; }
  Index ilb() const { return ias() + 1; }
  double model(const Eigen::VectorXd& p, double t) const {
    double v = 0;
    for (int j = 0; j < spikes; ++j) v += p(2 * j + 1) * gauss(t - p(2 * j), sigma);
    if (tail) v += p(ias()) * emg(t - p(its()), sigma, std::exp(p(ilb())));
    return v;
  }
  Eigen::VectorXd residual(const Eigen::VectorXd& p) const {
    Eigen::VectorXd r(static_cast<Index>(y.size()));
    for (std::size_t i = 0; i < y.size(); ++i)
      r(static_cast<Index>(i)) = y[i] - model(p, t0 + dt * static_cast<double>(i));
    return r;
  }
};

// Linear least-squares amplitudes for fixed times / decay (the start of LM).
void fit_linear(const Problem& pr, Eigen::VectorXd& p) {
  const Index n = static_cast<Index>(pr.y.size()), m = pr.spikes + (pr.tail ? 1 : 0);
  Eigen::MatrixXd A(n, m);
  Eigen::VectorXd y(n);
  for (Index i = 0; i < n; ++i) {
    const double t = pr.t0 + pr.dt * static_cast<double>(i);
    y(i) = pr.y[static_cast<std::size_t>(i)];
    for (int j = 0; j < pr.spikes; ++j) A(i, j) = gauss(t - p(2 * j), pr.sigma);
    if (pr.tail) A(i, pr.spikes) = emg(t - p(pr.its()), pr.sigma, std::exp(p(pr.ilb())));
  }
  const Eigen::VectorXd a = A.colPivHouseholderQr().solve(y);
  for (int j = 0; j < pr.spikes; ++j) p(2 * j + 1) = a(j);
  if (pr.tail) p(pr.ias()) = a(pr.spikes);
}

// The fit of all parameters for levenberg_marquardt.h: central-difference Jacobian (steps 1e-5
// sigma for times, 1e-6 of the largest starting amplitude, 1e-5 for ln bS); converged when the
// cost decreases by at most tol of itself.
struct SeriesProblem {
  const Problem& pr;
  Eigen::VectorXd& p;
  Eigen::VectorXd r, pn, rn;  // residual at p; candidate point and its residual
  Eigen::MatrixXd J;
  double amax = 0, tol = 0;

  void linearize(Eigen::MatrixXd& A, Eigen::VectorXd& g) {
    const Index P = p.size();
    for (Index q = 0; q < P; ++q) {
      const bool is_time = (q < 2 * pr.spikes && q % 2 == 0) || (pr.tail && !pr.tie && q == pr.its());
      const bool is_amp = (q < 2 * pr.spikes && q % 2 == 1) || (pr.tail && q == pr.ias());
      const double h = is_time ? 1e-5 * pr.sigma : is_amp ? 1e-6 * std::max(amax, 1e-300) : 1e-5;
      Eigen::VectorXd pp = p, pm = p;
      pp(q) += h;
      pm(q) -= h;
      J.col(q) = (pr.residual(pm) - pr.residual(pp)) / (2 * h);  // d model / d p = -d r / d p
    }
    A = J.transpose() * J;
    g = J.transpose() * r;
  }

  double trial(const Eigen::VectorXd& step) {
    pn = p + step;
    rn = pr.residual(pn);
    return rn.squaredNorm();
  }

  bool accept(const Eigen::VectorXd&, double cost, double cn) {
    p = pn;
    r = rn;
    return (cost - cn) <= tol * cn;
  }
};

// Levenberg-Marquardt on every parameter (levenberg_marquardt.h); returns the final cost ||r||^2.
double levenberg_marquardt(const Problem& pr, Eigen::VectorXd& p, int max_it, double tol, int& iterations) {
  const Index P = p.size(), n = static_cast<Index>(pr.y.size());
  SeriesProblem sp{pr, p, pr.residual(p), {}, {}, Eigen::MatrixXd(n, P), 0, tol};
  double cost = sp.r.squaredNorm();
  for (int j = 0; j < pr.spikes; ++j) sp.amax = std::max(sp.amax, std::abs(p(2 * j + 1)));
  detail::LmControl control;
  control.max_iterations = max_it;
  control.cost_floor = 1e-30 * std::max(Eigen::Map<const Eigen::VectorXd>(pr.y.data(), n).squaredNorm(), 1e-300);
  const detail::LmOutcome lm = detail::levenberg_marquardt<Eigen::MatrixXd, Eigen::VectorXd>(sp, cost, control);
  if (lm.iterations > 0) iterations = lm.iterations;
  return cost;
}

}  // namespace

double transient_model(double t, double sigma, double tD, double aD, std::span<const double> tk,
                       std::span<const double> ak, double tS, double aS, double bS) {
  double v = aD * gauss(t - tD, sigma);
  for (std::size_t k = 0; k < tk.size() && k < ak.size(); ++k) v += ak[k] * gauss(t - tk[k], sigma);
  if (aS != 0 && bS > 0) v += aS * emg(t - tS, sigma, bS);
  return v;
}

namespace {
// The fit in PSF units (time origin t0, unit sigma): the Jacobian columns of times and
// amplitudes then have comparable scales. Times (returned in the range fields) are in sigma
// units from t0, the decay is b sigma and the tail amplitude aS sigma (E scales with sigma).
TransientFit fit_scaled(std::span<const double> y, double t0, double dt, double sigma, const TransientSettings& s);
}  // namespace

TransientFit fit_transient(std::span<const double> y, double t0, double dt, double sigma, const TransientSettings& s) {
  if (!(dt > 0) || !(sigma > 0) || !std::isfinite(t0) || !std::isfinite(dt) || !std::isfinite(sigma)) {
    TransientFit bad;
    bad.status = Status::InvalidInput;
    return bad;
  }
  TransientFit f = fit_scaled(y, 0.0, dt / sigma, 1.0, s);
  // Back to SI: t = t0 + sigma t', d = c t / 2; the scaled fit wrote d' = c t' / 2.
  const double half_c = kSpeedOfLight / 2;
  auto range = [&](double d_scaled) { return half_c * (t0 + sigma * d_scaled / half_c); };
  if (f.status == Status::InvalidInput || f.status == Status::BelowNoiseFloor || f.status == Status::IllConditioned)
    return f;
  f.direct_range = range(f.direct_range);
  for (double& r : f.ranges) r = range(r);
  if (f.subsurface) {
    f.subsurface_range = range(f.subsurface_range);
    f.subsurface_decay /= sigma;
    f.subsurface_amplitude /= sigma;
  }
  return f;
}

namespace {
// Noise level: given (> 0), or the MAD of first differences (diff of white noise has std
// sqrt 2 s).
double noise_level(std::span<const double> y, double given) {
  if (given > 0) return given;
  std::vector<double> d;
  for (std::size_t i = 1; i < y.size(); ++i) d.push_back(std::abs(y[i] - y[i - 1]));
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return 1.4826 * d[d.size() / 2] / std::sqrt(2.0);
}

// Peak picking: local maxima above the threshold, parabolic vertex, strongest first with a
// separation of at least 2 sigma (closer spikes are not resolved by the PSF); at most `spikes`
// times, sorted.
std::vector<double> peak_times(std::span<const double> y, double t0, double dt, double sigma, double thr, int spikes) {
  const std::size_t n = y.size();
  struct Peak {
    double t, h;
  };
  std::vector<Peak> peaks;
  for (std::size_t i = 0; i < n; ++i) {
    const double l = i > 0 ? y[i - 1] : -1e300, r = i + 1 < n ? y[i + 1] : -1e300;
    if (y[i] > thr && y[i] >= l && y[i] > r) {
      double off = 0;
      if (i > 0 && i + 1 < n) {
        const double den = l - 2 * y[i] + r;
        if (den < 0) off = std::clamp(0.5 * (l - r) / den, -0.5, 0.5);
      }
      peaks.push_back({t0 + dt * (static_cast<double>(i) + off), y[i]});
    }
  }
  std::sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.h > b.h; });
  std::vector<double> times;
  for (const Peak& pk : peaks) {
    bool far = true;
    for (double t : times) far = far && std::abs(pk.t - t) >= 2 * sigma;
    if (far) times.push_back(pk.t);
    if (static_cast<int>(times.size()) == spikes) break;
  }
  std::sort(times.begin(), times.end());
  return times;
}

TransientFit fit_scaled(std::span<const double> y, double t0, double dt, double sigma, const TransientSettings& s) {
  TransientFit out;
  const int spikes = s.K + 1;
  const std::size_t n = y.size();
  if (!(dt > 0) || !(sigma > 0) || !std::isfinite(t0) || s.K < 0 || n < static_cast<std::size_t>(2 * spikes + 4)) {
    out.status = Status::InvalidInput;
    return out;
  }
  double ymax = 0;
  for (double v : y) {
    if (!std::isfinite(v)) {
      out.status = Status::InvalidInput;
      return out;
    }
    ymax = std::max(ymax, v);
  }
  const double thr = std::max(4.0 * noise_level(y, s.noise_sigma), 1e-9 * ymax);
  if (!(ymax > thr)) {
    out.status = Status::BelowNoiseFloor;
    return out;
  }
  const std::vector<double> times = peak_times(y, t0, dt, sigma, thr, spikes);
  const int found = static_cast<int>(times.size());

  // Model without the tail.
  Problem pr{y, t0, dt, sigma, found, false};
  Eigen::VectorXd p0(2 * found);
  for (int j = 0; j < found; ++j) p0(2 * j) = times[static_cast<std::size_t>(j)];
  fit_linear(pr, p0);
  int it0 = 0;
  const double c0 = levenberg_marquardt(pr, p0, s.max_iterations, s.tolerance, it0);
  // BIC = n ln(RSS / n) + P ln n, RSS floored at n (1e-10 max y)^2 so that two exact fits of
  // noiseless data compare by their parameter count alone.
  const double nd = static_cast<double>(n), rss_floor = nd * std::pow(1e-10 * ymax, 2);
  auto bic = [&](double rss, int P) { return nd * std::log(std::max(rss, rss_floor) / nd) + P * std::log(nd); };
  out.bic_without = bic(c0, 2 * found);
  Eigen::VectorXd best = p0;
  double best_cost = c0;
  bool tail = false;
  out.iterations = it0;
  if (s.allow_subsurface) {
    // Tail starts: onset at the direct spike (the surface), decays b sigma in {2, 0.5, 0.1} and
    // 3 / window; amplitudes by least squares; the lowest cost wins.
    Problem pt{y, t0, dt, sigma, found, true, s.tie_onset};
    const Index P1 = 2 * found + (s.tie_onset ? 2 : 3);
    Eigen::VectorXd b1;
    double c1 = std::numeric_limits<double>::infinity();
    int it1 = 0;
    for (double b : {2.0 / sigma, 0.5 / sigma, 0.1 / sigma, 3.0 / (dt * nd)}) {
      Eigen::VectorXd p(P1);
      p.head(2 * found) = p0;
      if (!s.tie_onset) p(pt.its()) = p0(0);  // spike 0 is the earliest at the start
      p(pt.ilb()) = std::log(b);
      fit_linear(pt, p);
      int it = 0;
      const double c = levenberg_marquardt(pt, p, s.max_iterations, s.tolerance, it);
      if (c < c1 && p.allFinite() && p(pt.ias()) > 0) {
        c1 = c;
        b1 = p;
        it1 = it;
      }
    }
    if (std::isfinite(c1)) {
      out.bic_with = bic(c1, static_cast<int>(P1));
      if (out.bic_with < out.bic_without) {
        best = b1;
        best_cost = c1;
        tail = true;
        out.iterations = it1;
      }
    }
  }
  // Unpack: spikes sorted by time, the earliest is the direct return.
  std::vector<std::pair<double, double>> sp;
  for (int j = 0; j < found; ++j) sp.emplace_back(best(2 * j), best(2 * j + 1));
  std::sort(sp.begin(), sp.end());
  const double half_c = kSpeedOfLight / 2;
  out.direct_range = half_c * sp[0].first;
  out.direct_amplitude = sp[0].second;
  for (int j = 1; j < found; ++j) {
    out.ranges.push_back(half_c * sp[static_cast<std::size_t>(j)].first);
    out.amplitudes.push_back(sp[static_cast<std::size_t>(j)].second);
  }
  out.subsurface = tail;
  const Index its = tail && s.tie_onset ? 0 : 2 * found;
  if (tail) {
    out.subsurface_range = half_c * best(its);
    out.subsurface_amplitude = best(best.size() - 2);
    out.subsurface_decay = std::exp(best(best.size() - 1));
  }
  out.residual = std::sqrt(best_cost);
  // Sanity: every time inside the window (+- 5 sigma), finite values.
  const double lo = t0 - 5 * sigma, hi = t0 + dt * nd + 5 * sigma;
  bool ok = best.allFinite() && std::isfinite(out.residual);
  for (auto& [t, a] : sp) ok = ok && t >= lo && t <= hi;
  if (tail) ok = ok && best(its) >= lo && best(its) <= hi && std::isfinite(out.subsurface_decay);
  if (!ok) {
    TransientFit bad;
    bad.status = Status::IllConditioned;
    bad.iterations = out.iterations;
    return bad;
  }
  if (found < spikes) out.status = Status::KUncertain;
  return out;
}

}  // namespace

std::vector<TransientFit> fit_transient_batch(const float* data, int H, int W, int T, double t0, double dt,
                                              double sigma, const TransientSettings& settings) {
  std::vector<TransientFit> out;
  if (!data || H <= 0 || W <= 0 || T <= 0) return out;
  const std::size_t np = static_cast<std::size_t>(H) * static_cast<std::size_t>(W), nt = static_cast<std::size_t>(T);
  out.resize(np);
  detail::for_each_pixel_block(np, 16, [&](std::size_t begin, std::size_t end) {
    std::vector<double> buf(nt);
    for (std::size_t p = begin; p != end; ++p) {
      for (std::size_t i = 0; i < nt; ++i) buf[i] = data[p * nt + i];
      out[p] = fit_transient(buf, t0, dt, sigma, settings);
    }
  });
  return out;
}

}  // namespace tof::solvers
