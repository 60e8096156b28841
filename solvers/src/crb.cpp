#include "tof/solvers/crb.h"

#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

#include "tof/conventions.h"

namespace tof::solvers {

using cd = std::complex<double>;
using Eigen::Index;

std::vector<double> range_crb(std::span<const double> f, std::span<const double> r, std::span<const cd> a, double sigma,
                              std::span<const cd> gains) {
  const Index n = static_cast<Index>(f.size()), K = static_cast<Index>(r.size());
  if (K < 1 || a.size() != r.size() || !(sigma > 0) || (!gains.empty() && gains.size() != f.size())) return {};
  // D(n, i) = d mu_n / d theta_i for mu_n = g_n sum_k a_k exp(-j w_n r_k), w_n = 4 pi f_n / c.
  Eigen::MatrixXcd d(n, 3 * K);
  for (Index i = 0; i < n; ++i) {
    const double w = 2.0 * kTwoPi * f[static_cast<std::size_t>(i)] / kSpeedOfLight;
    const cd g = gains.empty() ? cd(1, 0) : gains[static_cast<std::size_t>(i)];
    for (Index k = 0; k < K; ++k) {
      const double ph = -w * r[static_cast<std::size_t>(k)];
      const cd v = g * cd(std::cos(ph), std::sin(ph));
      d(i, k) = cd(0, -w) * a[static_cast<std::size_t>(k)] * v;  // d/d r_k
      d(i, K + k) = v;                                           // d/d Re a_k
      d(i, 2 * K + k) = cd(0, 1) * v;                            // d/d Im a_k
    }
  }
  // Kay 1993 eq. 15.52: J = (2 / sigma^2) Re(D^H D) for complex Gaussian noise CN(0, sigma^2 I).
  const Eigen::MatrixXd J = (2.0 / (sigma * sigma)) * (d.adjoint() * d).real();
  // Jacobi equilibration S J S, S = diag(J_ii^-1/2): range and amplitude parameters have
  // different units, so the LU's relative pivot threshold must see a unit-diagonal matrix for the
  // singularity test to be independent of |a|, sigma and the units (J^-1 = S (S J S)^-1 S).
  Eigen::VectorXd s(3 * K);
  for (Index i = 0; i < 3 * K; ++i) {
    if (!(J(i, i) > 0) || !std::isfinite(J(i, i))) return {};
    s(i) = 1.0 / std::sqrt(J(i, i));
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(s.asDiagonal() * J * s.asDiagonal());
  lu.setThreshold(1e-12);
  if (!lu.isInvertible()) return {};
  const Eigen::MatrixXd inv = lu.inverse();
  std::vector<double> out;
  for (Index k = 0; k < K; ++k) {
    const double v = inv(k, k) * s(k) * s(k);
    if (!(v > 0) || !std::isfinite(v)) return {};
    out.push_back(std::sqrt(v));
  }
  return out;
}

double range_crb_single(std::span<const double> f, double amplitude_abs, double sigma) {
  if (f.size() < 2 || !(amplitude_abs > 0)) return 0;
  double mean = 0;
  for (double v : f) mean += v;
  mean /= static_cast<double>(f.size());
  double s = 0;
  for (double v : f) s += (v - mean) * (v - mean);
  if (!(s > 0)) return 0;
  // Schur complement of the amplitude block of J (docs/solvers.md, "Cramer-Rao bound").
  return kSpeedOfLight * sigma / (2.0 * kTwoPi * amplitude_abs * std::sqrt(2.0 * s));
}

std::optional<CrbModel> crb_model(const tof::Measurement& m, std::string_view method, std::string& why) {
  if (method == "fli") {
    why = "crb.h has no bound for the fluorescence model";
    return std::nullopt;
  }
  CrbModel c;
  switch (m.kind) {
    case tof::MeasurementKind::Phasor:
      c.f = m.frequencies_hz;
      c.description = "phasor model, g_n = 1, bound at the true ranges with the estimated amplitudes";
      return c;
    case tof::MeasurementKind::Correlation: {
      // Thesis sec. 4.4.2 via Parseval: the N real samples over one period are the phasor model
      // at f = m / T with gains phi-hat_m, amplitude N beta and complex noise std sqrt(2 N) sigma.
      const double T = m.period_s, Ts = m.sample_period_s;
      const int N = m.S;
      if (m.phi_hat.empty()) {
        why = "no phi_hat";
        return std::nullopt;
      }
      if (std::abs(N * Ts - T) > 1e-6 * T) {
        why = "samples do not span exactly one period (N Ts != T): the DFT mapping of the bound does not hold";
        return std::nullopt;
      }
      const int omega = static_cast<int>(m.phi_hat.size() / 2);
      for (int mm = -omega; mm <= omega; ++mm) {
        if (mm == 0) continue;
        c.f.push_back(mm / T);
        c.g.push_back(m.phi_hat[mm + omega]);
      }
      c.amp_scale = N;
      c.sigma_scale = std::sqrt(2.0 * N);
      c.real_amplitude = true;
      c.description =
          "coded: phasor model at m / T, gains phi_hat_m (m != 0), amplitude N beta, noise sqrt(2N) sigma "
          "(thesis sec. 4.4.2)";
      return c;
    }
    case tof::MeasurementKind::TimeSeries: {
      // T point samples of a Gaussian PSF of std s: by Parseval, the phasor model at
      // f_m = m / (T dt) with the PSF's transform as gains (band-limited to < 1e-4 at Nyquist
      // when s > 1.3 dt), amplitude a and noise sqrt(2T) sigma.
      const double t0 = m.t0_s, dt = m.dt_s, s = m.psf_sigma_s;
      const int T = m.S;
      for (int mm = -(T / 2); mm < T - T / 2; ++mm) {
        const double f = mm / (T * dt);
        const double mag = s * std::sqrt(2 * kPi) / dt * std::exp(-2 * kPi * kPi * s * s * f * f);
        if (mag < 1e-12 * s * std::sqrt(2 * kPi) / dt) continue;
        c.f.push_back(f);
        c.g.push_back(std::polar(mag, 2 * kPi * f * t0));
      }
      c.sigma_scale = std::sqrt(2.0 * T);
      c.real_amplitude = true;
      c.description = "time-series: Gaussian PSF spectrum as gains, noise sqrt(2T) sigma; spikes only (no tail)";
      return c;
    }
  }
  why = std::string("no bound for kind ") + tof::kind_name(m.kind);
  return std::nullopt;
}

std::vector<double> crb(const CrbModel& model, std::span<const double> true_ranges,
                        std::span<const cd> estimated_amplitudes, double sigma) {
  if (true_ranges.size() != estimated_amplitudes.size()) return {};
  std::vector<cd> aa(estimated_amplitudes.size());
  for (std::size_t k = 0; k < aa.size(); ++k) {
    const cd a = estimated_amplitudes[k];
    aa[k] = (model.real_amplitude ? cd(a.real(), 0) : a) * model.amp_scale;
  }
  return range_crb(model.f, true_ranges, aa, sigma * model.sigma_scale, model.g);
}

std::vector<double> crb(const tof::Measurement& m, std::string_view method, std::span<const double> true_ranges,
                        std::span<const cd> estimated_amplitudes, double sigma) {
  std::string why;
  const std::optional<CrbModel> model = crb_model(m, method, why);
  return model ? crb(*model, true_ranges, estimated_amplitudes, sigma) : std::vector<double>{};
}

}  // namespace tof::solvers
