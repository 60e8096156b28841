#include "tof/solvers/calibrate.h"

#include <cmath>

#include <Eigen/Core>
#include <Eigen/QR>

#include "tof/conventions.h"

namespace tof::solvers {

using cd = std::complex<double>;
using Eigen::Index;

CorrelationCalibration estimate_correlation(std::span<const double> y, int P, int N, double T, double Ts, int omega,
                                            std::span<const double> ranges) {
  CorrelationCalibration out;
  if (P < 1 || N < 1 || y.size() != static_cast<std::size_t>(P) * static_cast<std::size_t>(N)) {
    out.error = "samples: expected P x N values";
    return out;
  }
  if (!(T > 0) || !std::isfinite(T))
    out.error = "period_s: expected > 0";
  else if (!(Ts > 0) || !std::isfinite(Ts))
    out.error = "sample_period_s: expected > 0";
  else if (omega < 1 || N < 2 * omega + 1)
    out.error = "omega: expected 1 <= omega and N >= 2 omega + 1";
  else if (ranges.size() != 1 && ranges.size() != static_cast<std::size_t>(P))
    out.error = "ranges_m: expected 1 or P entries";
  if (out.error.empty())
    for (double v : y)
      if (!std::isfinite(v)) out.error = "samples: non-finite value";
  if (out.error.empty())
    for (double r : ranges)
      if (!std::isfinite(r)) out.error = "ranges_m: non-finite value";
  if (!out.error.empty()) return out;
  const double w0 = kTwoPi / T;
  const Index M = 2 * omega + 1;
  // V_IDFT(n, m) = exp(j m w0 n Ts) (eq. 4.11), least squares by column-pivoted QR.
  Eigen::MatrixXcd V(N, M);
  for (Index n = 0; n < N; ++n)
    for (Index m = 0; m < M; ++m)
      V(n, m) = std::polar(1.0, static_cast<double>(m - omega) * w0 * static_cast<double>(n) * Ts);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXcd> qr(V);
  if (qr.rank() < M) {
    out.error = "sample_period_s: the N samples do not determine 2 omega + 1 Fourier coefficients";
    return out;
  }
  Eigen::VectorXcd acc = Eigen::VectorXcd::Zero(M);
  double sq = 0;
  for (int p = 0; p < P; ++p) {
    Eigen::VectorXcd yp(N);
    for (Index n = 0; n < N; ++n) yp(n) = y[static_cast<std::size_t>(p) * N + static_cast<std::size_t>(n)];
    const Eigen::VectorXcd b = qr.solve(yp);
    sq += (yp - V * b).squaredNorm();
    const double tau = 2.0 * ranges[ranges.size() == 1 ? 0 : static_cast<std::size_t>(p)] / kSpeedOfLight;
    for (Index m = 0; m < M; ++m) acc(m) += b(m) * std::polar(1.0, static_cast<double>(m - omega) * w0 * tau);
  }
  acc /= static_cast<double>(P);
  double mx = 0;
  for (Index m = omega + 1; m < M; ++m) mx = std::max(mx, std::abs(acc(m)));
  // No modulation (flat samples, up to round-off of the m = 0 level): nothing to calibrate.
  if (!(mx > 1e-12 * std::abs(acc(omega)))) {
    out.error = "samples: no signal at m != 0 (flat data)";
    return out;
  }
  out.gain = mx;
  out.phi_hat.resize(static_cast<std::size_t>(M));
  for (Index m = 0; m < M; ++m) out.phi_hat[static_cast<std::size_t>(m)] = acc(m) / mx;
  // m = 0 carries gain * phi-hat_0 + offset, averaged; the level is real.
  out.phi_hat[static_cast<std::size_t>(omega)] = cd(out.phi_hat[static_cast<std::size_t>(omega)].real(), 0);
  out.phi.assign(static_cast<std::size_t>(N), 0.0);
  for (Index n = 0; n < N; ++n) {
    cd s = 0;
    for (Index m = 0; m < M; ++m)
      s += out.phi_hat[static_cast<std::size_t>(m)] *
           std::polar(1.0, static_cast<double>(m - omega) * w0 * static_cast<double>(n) * Ts);
    out.phi[static_cast<std::size_t>(n)] = s.real();
  }
  out.residual = std::sqrt(sq / (static_cast<double>(P) * N));
  return out;
}

}  // namespace tof::solvers
