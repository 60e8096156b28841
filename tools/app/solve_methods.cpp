#include "tools/app/solve_methods.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "tof/conventions.h"
#include "tof/solvers/fli.h"
#include "tof/solvers/solve.h"
#include "tof/solvers/transient.h"
#include "tof/solvers/unwrap.h"
#include "tof/solvers/four_bucket.h"

namespace tof::app {

namespace {

solvers::Result empty_result(int H, int W, int K) {
  solvers::Result r;
  const std::size_t P = static_cast<std::size_t>(H) * W;
  r.H = H;
  r.W = W;
  r.K_max = K;
  r.k.assign(P, 0);
  r.status.assign(P, solvers::Status::Ok);
  r.ranges.assign(P * K, 0.0);
  r.amplitudes.assign(P * K, {0.0, 0.0});
  r.residual.assign(P, 0.0);
  r.condition.assign(P, 0.0);
  r.lambda.assign(P, 0.0);
  return r;
}

// The float32 an extra array stores; a value float32 cannot hold becomes an infinity or NaN that
// the solve job's representability check turns into a flagged, zeroed pixel (never a silent 0).
float stored(double v) {
  return std::isfinite(v) && std::abs(v) <= std::numeric_limits<float>::max() ? static_cast<float>(v)
                                                                              : std::numeric_limits<float>::quiet_NaN();
}

}  // namespace

std::invalid_argument settings_error(const std::string& message, const Measurement& m) {
  static const std::pair<const char*, const char*> kOptions[] = {
      {"K_max", "--K-max"},           {"K", "--K"},
      {"tau_min", "--tau-min"},       {"tau_max", "--tau-max"},
      {"range_min", "--range-min"},   {"range_max", "--range-max"},
      {"max_iterations", "--max-iterations"}, {"noise_sigma", "--sigma"},
      {"lasso_lambda", "--lambda"},   {"oversampling", "--oversampling"},
      {"criterion", "--criterion"},   {"method", "--method"},
      {"range grid", "--range-min/--range-max/--oversampling"}};
  for (const auto& [field, option] : kOptions) {
    const std::string f = std::string(field) + ": ";
    if (message.rfind(f, 0) == 0)
      return std::invalid_argument(std::string(option) + ": " + message.substr(f.size()) + " (measurement " + m.source + ")");
  }
  return std::invalid_argument(m.source + ": " + message);
}

solvers::CorrelationCode correlation_code(const Measurement& m) {
  if (m.phi_hat.empty())
    throw std::invalid_argument(m.source + ": the correlation measurement has no phi_hat; estimate one with "
                                "`tof calibrate` and pass it with --code");
  solvers::CorrelationCode c;
  c.period_s = m.period_s;
  c.sample_period_s = m.sample_period_s;
  c.phi_hat = m.phi_hat;
  c.offset = m.offset;
  // A code with a zero harmonic (an N-chip code at m = N, e.g. fli-coded's 31 chips with
  // Omega = 31) cannot be divided by (eq. 4.12). When the samples span exactly one period
  // (N Ts = T) the DFT columns are orthogonal, so dropping m >= the first zero harmonic leaves
  // the lower b_m unchanged: truncate phi-hat there.
  const int omega = static_cast<int>(c.phi_hat.size() / 2);
  double pmax = 0;
  for (const auto& v : c.phi_hat) pmax = std::max(pmax, std::abs(v));
  if (std::abs(m.S * m.sample_period_s - m.period_s) <= 1e-9 * m.period_s) {
    for (int k = 1; k <= omega; ++k)
      if (!(std::abs(c.phi_hat[omega + k]) > 1e-9 * pmax)) {
        c.phi_hat.assign(m.phi_hat.begin() + (omega - (k - 1)), m.phi_hat.begin() + (omega + k));
        break;
      }
  }
  return c;
}

int used_harmonics(const std::vector<std::complex<double>>& phi_hat, double ratio) {
  const int omega = static_cast<int>(phi_hat.size() / 2);
  double pmax1 = 0;
  for (int k = 1; k <= omega; ++k) pmax1 = std::max(pmax1, std::abs(phi_hat[omega + k]));
  int used = 0;
  while (used < omega && std::abs(phi_hat[omega + used + 1]) >= ratio * pmax1) ++used;
  return used;
}

Solved solve_phasor(const Measurement& m, const solvers::SolverSettings& s) {
  solvers::PhasorMeasurement pm{m.phasors.data(), m.H, m.W, m.S, m.frequencies_hz};
  Solved out;
  out.result = solvers::solve(pm, s);
  if (!out.result.error.empty()) throw settings_error(out.result.error, m);
  return out;
}

Solved solve_coded(const Measurement& m, const solvers::SolverSettings& s) {
  const solvers::CorrelationCode code = correlation_code(m);
  Solved out;
  out.result = solvers::solve_correlation(m.samples.data(), m.H, m.W, m.S, code, s);
  if (!out.result.error.empty()) throw settings_error(out.result.error, m);
  out.parameters = {{"period_s", code.period_s},
                    {"sample_period_s", code.sample_period_s},
                    {"omega", code.phi_hat.size() / 2},
                    {"omega_measurement", m.phi_hat.size() / 2},
                    {"harmonics_used", used_harmonics(code.phi_hat, code.min_phi_ratio)},
                    {"min_phi_ratio", code.min_phi_ratio},
                    {"real_amplitudes", code.real_amplitudes},
                    {"offset", code.offset}};
  return out;
}

Solved solve_fli(const Measurement& m, const SolveJob& job) {
  solvers::FliSettings fs;
  fs.with_rho = job.fli_rho;
  fs.tau_min = job.fli_tau_min;
  fs.tau_max = job.fli_tau_max;
  fs.range_min = std::max(0.0, job.settings.range_min);
  fs.range_max = job.settings.range_max;
  fs.max_iterations = std::min(job.settings.max_iterations, 1000);
  const std::size_t P = static_cast<std::size_t>(m.H) * m.W;

  // The spectrum h(f) per pixel: the phasors themselves, or for correlation samples the
  // coefficients b_m = (D_{1/phi} V^+ y)_m at f = m / T, m = 1..M' (thesis eq. 4.12; M' as
  // SloSolver uses, so 1 / phi-hat_m does not amplify the noise more than 1 / min_phi_ratio).
  std::vector<double> freqs;
  std::optional<solvers::SloSolver> slo;
  int used = 0, omega_used = 0;
  if (m.kind == MeasurementKind::Phasor) {
    freqs = m.frequencies_hz;
  } else if (m.kind == MeasurementKind::Correlation) {
    solvers::SolverSettings ss;
    ss.method = solvers::Method::MPencil;
    const solvers::CorrelationCode code = correlation_code(m);
    slo.emplace(code, m.S, ss);
    if (!slo->error().empty()) throw settings_error(slo->error(), m);
    used = used_harmonics(code.phi_hat, code.min_phi_ratio);
    omega_used = static_cast<int>(code.phi_hat.size() / 2);
    for (int k = 1; k <= used; ++k) freqs.push_back(k / m.period_s);
  } else {
    throw std::invalid_argument("--method fli: needs a phasor or correlation measurement, " + m.source + " is " +
                                kind_name(m.kind));
  }
  if (const std::string e = solvers::validate(fs, freqs); !e.empty()) throw settings_error(e, m);
  const std::size_t F = freqs.size();
  // The spectra as one (H, W, F) complex64 frame for the batched fit (fli.h fit_fli_batch).
  std::vector<std::complex<float>> spectra;
  std::vector<std::uint8_t> bad(P, 0);
  if (slo) {
    spectra.assign(P * F, {0.0f, 0.0f});
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, P, 16), [&](const tbb::blocked_range<std::size_t>& br) {
      std::vector<double> y(static_cast<std::size_t>(m.S));
      for (std::size_t p = br.begin(); p != br.end(); ++p) {
        for (int i = 0; i < m.S; ++i) y[i] = m.samples[p * m.S + i];
        if (!std::all_of(y.begin(), y.end(), [](double v) { return std::isfinite(v); })) {
          bad[p] = 1;
          continue;
        }
        const Eigen::VectorXcd b = slo->coefficients(y);
        for (int k = 1; k <= used; ++k) spectra[p * F + k - 1] = std::complex<float>(b(omega_used + k));
      }
    });
  }
  const solvers::PhasorMeasurement pm{slo ? spectra.data() : m.phasors.data(), m.H, m.W, static_cast<int>(F), freqs};
  const std::vector<solvers::FliResult> fits = solvers::fit_fli_batch(pm, fs);
  if (fits.size() != P) throw std::runtime_error(m.source + ": fli: the batched fit refused the frame");
  Solved out;
  out.result = empty_result(m.H, m.W, 1);
  std::vector<float> lifetime(P, 0.0f), rho(P, 0.0f);
  solvers::Result& r = out.result;
  for (std::size_t p = 0; p < P; ++p) {
    const solvers::FliResult& fr = fits[p];
    r.status[p] = bad[p] ? solvers::Status::InvalidInput : fr.status;
    const bool found = !bad[p] && (fr.status == solvers::Status::Ok || fr.status == solvers::Status::IllConditioned ||
                                   fr.status == solvers::Status::KUncertain);
    if (!found) continue;
    r.k[p] = 1;
    r.ranges[p] = fr.range;
    r.amplitudes[p] = fr.mu;
    r.residual[p] = fr.residual;
    lifetime[p] = stored(fr.lifetime);
    rho[p] = stored(fr.rho);
  }
  for (std::size_t p = 0; p < P; ++p)
    if (!std::isfinite(r.ranges[p]) || !std::isfinite(std::abs(r.amplitudes[p])) || !std::isfinite(r.residual[p])) {
      r.ranges[p] = 0;
      r.amplitudes[p] = 0;
      r.residual[p] = 0;
      r.k[p] = 0;
      r.status[p] = solvers::Status::InvalidInput;
    }
  const std::size_t H = m.H, W = m.W;
  out.extras.push_back({"lifetime.npy", {H, W}, std::move(lifetime), "(H,W) float32 fluorescence lifetime tau, s"});
  out.extras.push_back({"rho.npy", {H, W}, std::move(rho), "(H,W) float32 relative direct reflection rho"});
  out.parameters = {{"with_rho", fs.with_rho},
                    {"tau_min_s", fs.tau_min},
                    {"tau_max_s", fs.tau_max},
                    {"range_min_m", fs.range_min},
                    {"range_max_m", fs.range_max},
                    {"spectrum", slo ? "b_m of the correlation samples, m = 1..M'" : "the measured phasors"},
                    {"frequencies_hz", freqs}};
  return out;
}

Solved solve_transient(const Measurement& m, const SolveJob& job) {
  if (m.kind != MeasurementKind::TimeSeries)
    throw std::invalid_argument("--method transient: needs a time-series measurement (impulse rig), " + m.source +
                                " is " + kind_name(m.kind));
  if (job.settings.auto_K) throw std::invalid_argument("--K: transient takes a fixed K (returns, direct included)");
  const int K = job.settings.K;
  solvers::TransientSettings ts;
  ts.K = K - 1;
  ts.allow_subsurface = job.transient_subsurface;
  ts.noise_sigma = job.settings.noise_sigma;
  ts.max_iterations = job.settings.max_iterations;
  const std::vector<solvers::TransientFit> fits =
      solvers::fit_transient_batch(m.samples.data(), m.H, m.W, m.S, m.t0_s, m.dt_s, m.psf_sigma_s, ts);
  Solved out;
  out.result = empty_result(m.H, m.W, K);
  solvers::Result& r = out.result;
  const std::size_t P = static_cast<std::size_t>(m.H) * m.W;
  std::vector<float> sub(P * 4, 0.0f);
  for (std::size_t p = 0; p < P; ++p) {
    const auto& f = fits[p];
    r.status[p] = f.status;
    if (f.status == solvers::Status::InvalidInput || f.status == solvers::Status::BelowNoiseFloor) continue;
    std::vector<std::pair<double, double>> ret{{f.direct_range, f.direct_amplitude}};
    for (std::size_t k = 0; k < f.ranges.size() && ret.size() < static_cast<std::size_t>(K); ++k)
      ret.push_back({f.ranges[k], f.amplitudes[k]});
    std::sort(ret.begin(), ret.end());
    bool ok = std::isfinite(f.residual);
    for (const auto& [rg, a] : ret) ok = ok && std::isfinite(rg) && std::isfinite(a);
    if (!ok) {
      r.status[p] = solvers::Status::IllConditioned;
      continue;
    }
    r.k[p] = static_cast<std::uint8_t>(ret.size());
    for (std::size_t k = 0; k < ret.size(); ++k) {
      r.ranges[p * K + k] = ret[k].first;
      r.amplitudes[p * K + k] = ret[k].second;
    }
    r.residual[p] = f.residual;
    if (f.subsurface) {
      sub[p * 4 + 0] = 1;
      sub[p * 4 + 1] = stored(f.subsurface_range);
      sub[p * 4 + 2] = stored(f.subsurface_amplitude);
      sub[p * 4 + 3] = stored(f.subsurface_decay);
    }
  }
  out.extras.push_back({"subsurface.npy", {static_cast<std::size_t>(m.H), static_cast<std::size_t>(m.W), 4},
                        std::move(sub),
                        "(H,W,4) float32 [selected (0/1), onset range m, amplitude, decay 1/s] of the "
                        "exponential subsurface tail"});
  out.parameters = {{"t0_s", m.t0_s},
                    {"dt_s", m.dt_s},
                    {"psf_sigma_s", m.psf_sigma_s},
                    {"further_returns", ts.K},
                    {"allow_subsurface", ts.allow_subsurface},
                    {"tie_onset", ts.tie_onset}};
  return out;
}

Solved solve_unwrap(const Measurement& m, const SolveJob& job) {
  if (m.kind != MeasurementKind::Phasor || m.S < 2)
    throw std::invalid_argument("--method unwrap: needs a phasor measurement with >= 2 frequencies (lock-in rig), " +
                                m.source + " is " + kind_name(m.kind) + " with " + std::to_string(m.S) + " values");
  solvers::UnwrapSettings us;
  const auto method = solvers::parse_unwrap_method(job.unwrap);
  if (!method) throw std::invalid_argument("--unwrap: expected lattice or freenect2, got '" + job.unwrap + "'");
  us.method = *method;
  if (job.settings.range_max > 0) us.max_range_m = job.settings.range_max;
  us.threads = job.threads;
  const std::size_t P = static_cast<std::size_t>(m.H) * m.W, F = m.S;
  std::vector<float> phase(F * P), amp(F * P);
  for (std::size_t p = 0; p < P; ++p)
    for (std::size_t f = 0; f < F; ++f) {
      const std::complex<double> v(m.phasors[p * F + f]);
      const bool ok = std::isfinite(v.real()) && std::isfinite(v.imag());
      phase[f * P + p] = ok ? static_cast<float>(solvers::phasor_phase(v)) : std::numeric_limits<float>::quiet_NaN();
      amp[f * P + p] = ok ? static_cast<float>(std::abs(v)) : std::numeric_limits<float>::quiet_NaN();
    }
  solvers::UnwrapFrame fr;
  try {
    us.validate();
    fr = solvers::unwrap_frame(m.frequencies_hz, phase, amp, P, us);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(m.source + ": unwrap: " + e.what());
  }
  Solved out;
  out.result = empty_result(m.H, m.W, 1);
  solvers::Result& r = out.result;
  std::vector<float> conf(P, 0.0f);
  for (std::size_t p = 0; p < P; ++p) {
    r.status[p] = fr.status[p];
    const bool found = (fr.status[p] == solvers::Status::Ok || fr.status[p] == solvers::Status::KUncertain) &&
                       std::isfinite(fr.range_m[p]);
    if (!found) continue;
    r.k[p] = 1;
    r.ranges[p] = fr.range_m[p];
    // Amplitude: the phasor at the first frequency, counter-rotated by the unwrapped range.
    r.amplitudes[p] = std::complex<double>(m.phasors[p * F]) *
                      std::polar(1.0, 4 * kPi * m.frequencies_hz[0] * fr.range_m[p] / kSpeedOfLight);
    conf[p] = std::isfinite(fr.confidence[p]) ? fr.confidence[p] : 0.0f;
  }
  out.extras.push_back({"confidence.npy", {static_cast<std::size_t>(m.H), static_cast<std::size_t>(m.W)},
                        std::move(conf), "(H,W) float32 unwrapping confidence in [0, 1] (solvers/unwrap.h)"});
  out.parameters = {{"unwrap", std::string(solvers::unwrap_method_name(us.method))},
                    {"max_range_m", us.max_range_m},
                    {"unambiguous_range_m", fr.unambiguous_range_m}};
  return out;
}

}  // namespace tof::app
