#include "camera/measurement.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "tof/json_fields.h"
#include "tof/solvers/types.h"

namespace tof::camera {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

double median(std::vector<float> v) {
  if (v.empty()) return -1;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// (S, P) -> (P, S): the camera's sample-major frames to the solvers' pixel-major layout.
std::vector<float> to_pixel_major(const std::vector<float>& s_p, std::size_t S, std::size_t P) {
  std::vector<float> out(S * P);
  for (std::size_t s = 0; s < S; ++s)
    for (std::size_t p = 0; p < P; ++p) out[p * S + s] = s_p[s * P + p];
  return out;
}

// Per-pixel std of one real sample from the measured electrons: Poisson variance equals the
// mean, estimated by the pixel's mean sample, plus the read noise variance (docs/sensor.md).
std::vector<float> sample_sigma(const std::vector<float>& pm, std::size_t S, std::size_t P, double read_e) {
  std::vector<float> s(P);
  for (std::size_t p = 0; p < P; ++p) {
    double mean = 0;
    for (std::size_t i = 0; i < S; ++i) mean += std::max(0.0f, pm[p * S + i]);
    s[p] = static_cast<float>(std::sqrt(mean / std::max<std::size_t>(1, S) + read_e * read_e));
  }
  return s;
}

}  // namespace

// The admissible modulation frequencies of the solvers (types.h, docs/solvers.md).
void check_frequencies(const std::vector<double>& f, const std::string& file, const std::string& ptr) {
  if (f.empty()) throw json::JsonError(file, ptr, "expected at least one frequency");
  for (std::size_t i = 0; i < f.size(); ++i)
    if (!(f[i] >= solvers::kMinFrequencyHz && f[i] <= solvers::kMaxFrequencyHz))
      throw json::JsonError(file, ptr + "/" + std::to_string(i),
                            "expected a frequency in [1 Hz, 1e15 Hz], got " + num(f[i]));
}

// Time scales of the sample kinds: periods whose harmonics 1 / T are admissible frequencies,
// sample spacings and PSF widths from an attosecond to a second.
constexpr double kMinTimeS = 1.0 / solvers::kMaxFrequencyHz, kMaxTimeS = 1.0;
void check_time(json::Fields& f, const char* key, double v, const char* what) {
  if (!(v >= kMinTimeS * 1e-3 && v <= kMaxTimeS))
    f.fail(key, std::string("expected ") + what + " in [1e-18 s, 1 s], got " + num(v));
}

std::vector<std::complex<double>> phi_hat_from_json(const nlohmann::json& j, const std::string& file,
                                                    const std::string& pointer) {
  json::Fields f(j, file, pointer);
  int m_min = 0;
  std::vector<double> re, im;
  f.require("m_min", m_min);
  f.require("re", re);
  f.require("im", im);
  f.finish();
  if (re.size() != im.size()) f.fail("im", "expected as many values as /re");
  if (re.size() % 2 != 1 || m_min != -static_cast<int>(re.size() / 2))
    f.fail("m_min", "expected -Omega with 2 Omega + 1 coefficients (m = -Omega..Omega)");
  std::vector<std::complex<double>> out(re.size());
  for (std::size_t i = 0; i < re.size(); ++i) out[i] = {re[i], im[i]};
  return out;
}

namespace {

// Minimal noise-free lock-in: the exact phasors of channel 0 (total) at every frequency.
void from_phasors(json::Fields& top, const std::string& meta_path, const RenderArrays& a, std::size_t P,
                  Measurement& m) {
  top.require("frequencies_hz", m.frequencies_hz);
  check_frequencies(m.frequencies_hz, meta_path, "/frequencies_hz");
  const std::size_t F = m.frequencies_hz.size();
  if (!a.phasors || a.phasors->size() < F * P)
    throw std::runtime_error(meta_path + ": phasors.npy missing or smaller than (C, F, H, W) of meta.json");
  m.kind = MeasurementKind::Phasor;
  m.S = static_cast<int>(F);
  m.phasors.resize(P * F);
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t i = 0; i < P; ++i) m.phasors[i * F + f] = (*a.phasors)[f * P + i];
  m.noise_sigma = 0;  // the minimal sensor adds no noise
  m.units = "radiance units (W m^-2 sr^-1 per W/sr), noise-free";
}

// Lock-in sensor: the N-bucket phasor per rig frequency and its noise (docs/sensor.md).
void from_lockin(json::Fields& top, const std::string& meta_path, const RenderArrays& a, std::size_t P, std::size_t S,
                 double read_e, Measurement& m) {
  auto check_size = [&](const std::vector<float>* v, std::size_t n, const char* name) {
    if (!v || v->size() != n)
      throw std::runtime_error(meta_path + ": " + name + " missing or not of the " + std::to_string(n) +
                               " elements meta.json implies");
  };
  top.require("rig_frequencies_hz", m.frequencies_hz);
  check_frequencies(m.frequencies_hz, meta_path, "/rig_frequencies_hz");
  std::vector<std::vector<double>> offsets;
  top.require("phase_offsets_rad", offsets);
  const std::size_t F = m.frequencies_hz.size();
  if (offsets.size() != F) top.fail("phase_offsets_rad", "expected one offset list per rig frequency");
  std::size_t total = 0;
  for (std::size_t f = 0; f < F; ++f) {
    if (offsets[f].empty()) top.fail("phase_offsets_rad", f, "expected at least one phase step");
    total += offsets[f].size();
  }
  if (total != S)
    top.fail("phase_offsets_rad", "expected as many phase steps in all as /sensor/sample_delays_s has entries");
  check_size(a.amplitude_est, F * P, "amplitude_est.npy");
  check_size(a.phase_est, F * P, "phase_est.npy");
  m.kind = MeasurementKind::Phasor;
  m.S = static_cast<int>(F);
  m.phasors.resize(P * F);
  m.noise_sigma_map.assign(P, 0.0f);
  std::vector<double> var(P, 0.0);  // of the complex phasor, summed over frequencies
  std::size_t base = 0;
  for (std::size_t f = 0; f < F; ++f) {
    const std::size_t Q = offsets[f].size();
    for (std::size_t i = 0; i < P; ++i) {
      // M = A exp(-j phi) (four_bucket.h); for equally spaced steps the LS estimate is
      // M = (2/Q) sum_q c_q exp(-j theta_q), so E|e|^2 = (4/Q^2) sum_q var(c_q).
      m.phasors[i * F + f] = std::polar((*a.amplitude_est)[f * P + i], -(*a.phase_est)[f * P + i]);
      double v = 0;
      for (std::size_t q = 0; q < Q; ++q) v += std::max(0.0f, (*a.electrons)[(base + q) * P + i]) + read_e * read_e;
      var[i] += 4.0 * v / (static_cast<double>(Q) * Q);
    }
    base += Q;
  }
  for (std::size_t i = 0; i < P; ++i) m.noise_sigma_map[i] = static_cast<float>(std::sqrt(var[i] / F));
}

// Coded sensor: the correlation kind, samples at n Ts from 0 with the code's phi-hat.
void from_coded(json::Fields& s, const std::string& meta_path, const std::vector<double>& delays, Measurement& m) {
  const std::size_t S = delays.size();
  m.kind = MeasurementKind::Correlation;
  s.require("period_s", m.period_s);
  if (S < 2) s.fail("sample_delays_s", "expected >= 2 delays");
  if (!(m.period_s >= 1.0 / solvers::kMaxFrequencyHz && m.period_s <= 1.0 / solvers::kMinFrequencyHz))
    s.fail("period_s", "expected a period in [1e-15 s, 1 s], got " + num(m.period_s));
  m.sample_period_s = delays[1] - delays[0];
  if (!(m.sample_period_s > 0 && m.sample_period_s <= m.period_s))
    s.fail("sample_delays_s", 1, "expected a sample period in (0, period_s], got " + num(m.sample_period_s));
  for (std::size_t n = 0; n < S; ++n)
    if (std::abs(delays[n] - n * m.sample_period_s) > 1e-6 * m.sample_period_s)
      s.fail("sample_delays_s", n, "expected uniform delays n Ts from 0 (the correlation kind's sampling)");
  const nlohmann::json* ph = s.raw("phi_hat");
  if (!ph) s.fail("phi_hat", "required field is missing");
  m.phi_hat = phi_hat_from_json(*ph, meta_path, "/sensor/phi_hat");
  m.offset = true;  // ambient and dark electrons: an unknown constant
}

// Impulse sensor: the time-series kind on the bin centres with the effective Gaussian PSF.
void from_impulse(json::Fields& s, const std::vector<double>& delays, Measurement& m) {
  m.kind = MeasurementKind::TimeSeries;
  double total_sigma = 0;
  s.require("total_sigma_s", total_sigma);
  if (delays.size() < 2) s.fail("sample_delays_s", "expected >= 2 time bins");
  m.dt_s = delays[1] - delays[0];
  check_time(s, "sample_delays_s", m.dt_s, "a bin width");
  if (!(std::abs(delays[0]) <= 1.0)) s.fail("sample_delays_s", 0, "expected |t0| <= 1 s, got " + num(delays[0]));
  if (!(total_sigma >= 0 && total_sigma <= 1.0))
    s.fail("total_sigma_s", "expected a PSF std in [0, 1 s], got " + num(total_sigma));
  // Bin j integrates the Gaussian over [t_j, t_j + dt): a point sample at the bin centre of
  // the Gaussian convolved with a dt box, whose variance is sigma^2 + dt^2 / 12 (matched
  // second moment; the transient model needs a Gaussian PSF). Amplitudes come out as
  // w dt / (sqrt(2 pi) sigma_eff) in electrons.
  m.t0_s = delays[0] + 0.5 * m.dt_s;
  m.psf_sigma_s = std::sqrt(total_sigma * total_sigma + m.dt_s * m.dt_s / 12.0);
  if (!(m.psf_sigma_s > 0)) s.fail("total_sigma_s", "expected a PSF std > 0");
}

}  // namespace

Measurement measurement_from_render(const nlohmann::json& meta, const std::string& meta_path, const RenderArrays& a) {
  json::Fields top(meta, meta_path);
  Measurement m;
  m.source = meta_path;
  top.require("width", m.W);
  top.require("height", m.H);
  if (m.W < 1) top.fail("width", "expected >= 1 pixels");
  if (m.H < 1) top.fail("height", "expected >= 1 pixels");
  const std::size_t P = static_cast<std::size_t>(m.H) * m.W;
  if (a.range_gt && a.range_gt->size() == P) m.range_gt = *a.range_gt;
  const nlohmann::json* sensor_j = top.raw("sensor");
  const bool has_sensor = sensor_j && sensor_j->is_object() && sensor_j->contains("mode");
  if (!has_sensor) {
    from_phasors(top, meta_path, a, P, m);
    return m;
  }
  json::Fields s(*sensor_j, meta_path, "/sensor");
  std::string mode;
  s.require("mode", mode);
  double read_e = 0;
  bool noise = true;
  s.get("noise", noise);
  if (auto px = s.object("pixel")) px->get("read_noise_e", read_e);
  std::vector<double> delays;
  s.require("sample_delays_s", delays);
  const std::size_t S = delays.size();
  if (!a.electrons || a.electrons->size() != S * P)
    throw std::runtime_error(meta_path + ": frames_electrons.npy missing or not of the " + std::to_string(S * P) +
                             " elements meta.json implies");
  m.units = "electrons";
  if (mode == "lockin")
    from_lockin(top, meta_path, a, P, S, read_e, m);
  else if (mode == "coded")
    from_coded(s, meta_path, delays, m);
  else if (mode == "impulse")
    from_impulse(s, delays, m);
  else
    s.fail("mode", "expected lockin, coded or impulse, got \"" + mode + "\"");
  if (m.kind != MeasurementKind::Phasor) {
    m.S = static_cast<int>(S);
    m.samples = to_pixel_major(*a.electrons, S, P);
    m.noise_sigma_map = sample_sigma(m.samples, S, P, read_e);
  }
  if (!noise) m.noise_sigma_map.assign(P, 0.0f);
  m.noise_sigma = median(m.noise_sigma_map);
  if (a.saturation_mask && a.saturation_mask->size() == P) {
    m.invalid.assign(P, 0);
    for (std::size_t i = 0; i < P; ++i) m.invalid[i] = ((*a.saturation_mask)[i] & 1) ? 1 : 0;  // bit 1: saturated
  }
  return m;
}

}  // namespace tof::camera
