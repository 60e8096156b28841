#include "tools/app/calibrate_job.h"

#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "tof/solvers/calibrate.h"
#include "tools/app/version.h"
#include "tools/io/atomic_file.h"
#include "tools/io/measurement_io.h"

namespace tof::app {

CalibrateSummary run_calibrate_job(const CalibrateJob& job) {
  if (!(job.range_m > 0) || !std::isfinite(job.range_m))
    throw std::invalid_argument("--range-m: expected the target's range in metres (> 0)");
  const Measurement m = io::read_measurements(job.input);
  if (m.kind != MeasurementKind::Correlation)
    throw std::invalid_argument(m.source + ": calibration needs a correlation measurement (coded rig), got kind " +
                                kind_name(m.kind));
  const int N = m.S;
  const int omega = job.harmonics >= 0   ? job.harmonics
                    : !m.phi_hat.empty() ? static_cast<int>(m.phi_hat.size() / 2)
                                         : (N - 1) / 2;
  if (omega < 1 || 2 * omega + 1 > N)
    throw std::invalid_argument("--harmonics: expected 1 <= Omega <= (N - 1) / 2 = " + std::to_string((N - 1) / 2) +
                                ", got " + std::to_string(omega));
  // Every pixel with finite samples sees the flat target (the caller frames the capture).
  std::vector<double> samples;
  int P = 0;
  const std::size_t npix = static_cast<std::size_t>(m.H) * m.W;
  for (std::size_t p = 0; p < npix; ++p) {
    bool ok = true;
    for (int n = 0; n < N; ++n) ok = ok && std::isfinite(m.samples[p * N + n]);
    if (!ok) continue;
    for (int n = 0; n < N; ++n) samples.push_back(m.samples[p * N + n]);
    ++P;
  }
  if (P == 0) throw std::runtime_error(m.source + ": no pixel with finite samples");
  const std::vector<double> ranges{job.range_m};
  const solvers::CorrelationCalibration cal =
      solvers::estimate_correlation(samples, P, N, m.period_s, m.sample_period_s, omega, ranges);
  if (!cal.error.empty()) throw std::runtime_error(m.source + ": " + cal.error);

  nlohmann::json j;
  j["format"] = "tof-correlation-code";
  j["format_version"] = 1;
  j["commit"] = version_string();
  j["source"] = m.source;
  j["notes"] =
      "estimated by tof calibrate (thesis sec. 4.4.1): phi_hat normalised to max_{m>=1} |phi_hat_m| = 1; "
      "phi_hat_0 holds the normalised mean level (gain and offset are not separable)";
  j["range_m"] = job.range_m;
  j["period_s"] = m.period_s;
  j["sample_period_s"] = m.sample_period_s;
  j["samples"] = N;
  j["harmonics"] = omega;
  j["phi_hat"] = io::phi_hat_json(cal.phi_hat);
  j["phi"] = cal.phi;
  j["gain"] = cal.gain;
  j["residual"] = cal.residual;
  io::write_file_atomic(job.out, j.dump(2) + "\n");
  return {P, N, omega, cal.gain, cal.residual};
}

}  // namespace tof::app
