#include "tof/solvers/fli.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "batch.h"
#include "levenberg_marquardt.h"
#include "tof/conventions.h"
#include "tof/solvers/model.h"
#include "tof/solvers/sparse.h"

namespace tof::solvers {

using cd = std::complex<double>;
using Eigen::Index;

namespace {

// Variable projection: residual of the best linear coefficients for (d, ln tau).
struct Projection {
  std::span<const double> f;
  const Eigen::VectorXcd& h;
  bool with_rho;

  // Returns the residual vector and writes the coefficients (mu, mu rho).
  Eigen::VectorXcd residual(double d, double s, cd* mu, cd* mu_rho) const {
    const Index n = h.size();
    const double tau = std::exp(s);
    Eigen::VectorXcd u1(n), u2(n);
    for (Index i = 0; i < n; ++i) {
      const double w = kTwoPi * f[static_cast<std::size_t>(i)];
      const cd delay = std::polar(1.0, -w * 2.0 * d / kSpeedOfLight);  // exp(-j w 2d/c), eq. 6.5
      u1(i) = delay / cd(1.0 / tau, w);
      u2(i) = delay;
    }
    cd a = 0, b = 0;
    if (!with_rho) {
      a = u1.dot(h) / u1.squaredNorm();  // Eigen dot conjugates the first argument
    } else {
      Eigen::Matrix2cd g;
      g << u1.squaredNorm(), u1.dot(u2), u2.dot(u1), u2.squaredNorm();
      Eigen::Vector2cd rhs(u1.dot(h), u2.dot(h));
      const Eigen::Vector2cd c = g.ldlt().solve(rhs);
      a = c(0);
      b = c(1);
    }
    if (mu) *mu = a;
    if (mu_rho) *mu_rho = b;
    return h - a * u1 - b * u2;
  }
};

Eigen::VectorXd stack(const Eigen::VectorXcd& z) {
  Eigen::VectorXd r(2 * z.size());
  r << z.real(), z.imag();
  return r;
}

// The projected cost over (d, ln tau) for levenberg_marquardt.h: central-difference Jacobian
// (steps hd, hs), ln tau clamped to [s_lo, s_hi]; converged on a relative decrease below 1e-14.
struct LifetimeProblem {
  const Projection& proj;
  double d, sl;   // current point
  double dn, sn;  // candidate
  double s_lo, s_hi, hd, hs;

  void linearize(Eigen::Matrix2d& A, Eigen::Vector2d& g) const {
    const Eigen::VectorXd r = stack(proj.residual(d, sl, nullptr, nullptr));
    Eigen::MatrixXd J(r.size(), 2);
    J.col(0) =
        (stack(proj.residual(d + hd, sl, nullptr, nullptr)) - stack(proj.residual(d - hd, sl, nullptr, nullptr))) /
        (2 * hd);
    J.col(1) =
        (stack(proj.residual(d, sl + hs, nullptr, nullptr)) - stack(proj.residual(d, sl - hs, nullptr, nullptr))) /
        (2 * hs);
    A = J.transpose() * J;
    g = -J.transpose() * r;
  }

  double trial(const Eigen::Vector2d& step) {
    dn = d + step(0);
    sn = std::clamp(sl + step(1), s_lo, s_hi);
    return proj.residual(dn, sn, nullptr, nullptr).squaredNorm();
  }

  bool accept(const Eigen::Vector2d&, double cost, double cn) {
    d = dn;
    sl = sn;
    return (cost - cn) / std::max(cost, 1e-300) < 1e-14;
  }
};

}  // namespace

std::string validate(const FliSettings& s, std::span<const double> f) {
  const auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return std::string(b);
  };
  if (!std::isfinite(s.tau_min) || !(s.tau_min > 0))
    return "tau_min: expected a finite lifetime > 0 s, got " + num(s.tau_min);
  if (!std::isfinite(s.tau_max) || !(s.tau_max > s.tau_min))
    return "tau_max: expected a finite lifetime > tau_min = " + num(s.tau_min) + " s, got " + num(s.tau_max);
  if (!std::isfinite(s.range_min) || s.range_min < 0) return "range_min: expected >= 0 metres";
  if (!std::isfinite(s.range_max) || (s.range_max >= 0 && !(s.range_max > s.range_min)))
    return "range_max: expected > range_min (or < 0 for the unambiguous range)";
  if (s.max_iterations < 1) return "max_iterations: expected >= 1";
  if (const std::string e = frequency_list_error(f); !e.empty()) return e;
  const int nparam = s.with_rho ? 4 : 3;
  if (2 * static_cast<int>(f.size()) < nparam + 2)
    return "frequencies_hz: the lifetime fit needs at least " + std::to_string((nparam + 3) / 2) + " frequencies" +
           (s.with_rho ? " with rho" : "") + ", got " + std::to_string(f.size());
  return {};
}

FliResult fit_fli(std::span<const double> f, std::span<const cd> data, const FliSettings& s) {
  FliResult out;
  const Index n = static_cast<Index>(f.size());
  const int nparam = s.with_rho ? 4 : 3;  // complex coefficients + d + tau, in real unknowns
  out.status = Status::InvalidInput;
  if (static_cast<Index>(data.size()) != n || 2 * n < nparam + 2 || !(s.tau_min > 0) || !(s.tau_max > s.tau_min) ||
      s.max_iterations < 1)
    return out;
  Eigen::VectorXcd h(n);
  double fmax = 0;
  for (Index i = 0; i < n; ++i) {
    const cd v = data[static_cast<std::size_t>(i)];
    const double fi = f[static_cast<std::size_t>(i)];
    if (!std::isfinite(v.real()) || !std::isfinite(v.imag()) || !std::isfinite(fi) || !(fi > 0)) return out;
    h(i) = v;
    fmax = std::max(fmax, fi);
  }
  if (!(h.norm() > 0)) {
    out.status = Status::BelowNoiseFloor;
    return out;
  }
  const double rmax = s.range_max >= 0 ? s.range_max : default_range_max(f);
  if (!(rmax > s.range_min)) return out;
  const Projection proj{f, h, s.with_rho};

  // Grid search over (d, ln tau).
  const double dstep = kSpeedOfLight / (16.0 * fmax);
  const double s_lo = std::log(s.tau_min), s_hi = std::log(s.tau_max);
  const int ns = 48;
  double best = std::numeric_limits<double>::infinity(), bd = s.range_min, bs = s_lo;
  for (double d = s.range_min; d < rmax; d += dstep)
    for (int j = 0; j < ns; ++j) {
      const double sj = s_lo + (s_hi - s_lo) * j / (ns - 1);
      const double c = proj.residual(d, sj, nullptr, nullptr).squaredNorm();
      if (c < best) {
        best = c;
        bd = d;
        bs = sj;
      }
    }

  // Levenberg-Marquardt on (d, ln tau) with central differences.
  LifetimeProblem pb{proj, bd, bs, 0, 0, s_lo, s_hi, 1e-4 * dstep, 1e-5};
  double cost = best;
  detail::LmControl control;
  control.max_iterations = s.max_iterations;
  control.stop_on_nonfinite_step = true;
  detail::levenberg_marquardt<Eigen::Matrix2d, Eigen::Vector2d>(pb, cost, control);
  const double d = pb.d, sl = pb.sl;
  cd mu = 0, mu_rho = 0;
  out.residual = proj.residual(d, sl, &mu, &mu_rho).norm();
  out.range = d;
  out.lifetime = std::exp(sl);
  out.mu = mu;
  out.rho = std::abs(mu) > 0 ? (mu_rho / mu).real() : 0;
  out.status = Status::Ok;
  // A lifetime pinned at the search interval's end is not an estimate.
  if (sl <= s_lo + 1e-6 || sl >= s_hi - 1e-6) out.status = Status::IllConditioned;
  if (!std::isfinite(out.range) || !std::isfinite(out.lifetime) || !std::isfinite(out.residual)) {
    out = FliResult{};
    out.status = Status::IllConditioned;
  }
  return out;
}

std::vector<FliResult> fit_fli_batch(const PhasorMeasurement& in, const FliSettings& settings) {
  std::vector<FliResult> out;
  if (!in.data || in.H <= 0 || in.W <= 0 || in.F <= 0 || static_cast<int>(in.frequencies_hz.size()) != in.F) return out;
  const std::size_t np = static_cast<std::size_t>(in.H) * static_cast<std::size_t>(in.W);
  const std::size_t F = static_cast<std::size_t>(in.F);
  out.resize(np);
  detail::for_each_pixel_block(np, 8, [&](std::size_t begin, std::size_t end) {
    std::vector<cd> buf(F);
    for (std::size_t p = begin; p != end; ++p) {
      const std::complex<float>* src = in.data + p * F;
      for (std::size_t i = 0; i < F; ++i) buf[i] = cd(src[i].real(), src[i].imag());
      out[p] = fit_fli(in.frequencies_hz, buf, settings);
    }
  });
  return out;
}

}  // namespace tof::solvers
