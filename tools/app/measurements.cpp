#include "tools/app/measurements.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "tof/json_fields.h"
#include "tof/regular_file.h"
#include "tof/solvers/types.h"
#include "tools/io/atomic_file.h"
#include "tools/io/npy.h"

namespace tof::app {
namespace fs = std::filesystem;

nlohmann::json phi_hat_json(const std::vector<std::complex<double>>& phi_hat) {
  std::vector<double> re, im;
  for (const auto& v : phi_hat) {
    re.push_back(v.real());
    im.push_back(v.imag());
  }
  return {{"m_min", -static_cast<int>(phi_hat.size() / 2)}, {"re", re}, {"im", im}};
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

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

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

// Only regular files are read: a FIFO would block, a device never ends (tof/regular_file.h).
void require_regular_file(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) throw std::runtime_error(p.string() + ": missing");
  const std::string why = files::refusal(p.string(), st, std::numeric_limits<std::uint64_t>::max());
  if (!why.empty()) throw std::runtime_error(why);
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

void read_correlation_code(json::Fields& f, Measurement& m) {
  f.require("period_s", m.period_s);
  f.require("sample_period_s", m.sample_period_s);
  if (!(m.period_s >= 1.0 / solvers::kMaxFrequencyHz && m.period_s <= 1.0 / solvers::kMinFrequencyHz))
    f.fail("period_s", "expected a period in [1e-15 s, 1 s] (harmonics 1 / T in [1 Hz, 1e15 Hz]), got " + num(m.period_s));
  if (!(m.sample_period_s > 0 && m.sample_period_s <= m.period_s))
    f.fail("sample_period_s", "expected a sample period in (0, period_s], got " + num(m.sample_period_s));
  // Optional: a calibration capture has no phi-hat yet (tof calibrate estimates it).
  const nlohmann::json* ph = f.raw("phi_hat");
  if (ph && !ph->is_null()) m.phi_hat = phi_hat_from_json(*ph, f.file(), f.pointer("phi_hat"));
}

Measurement from_pair(const fs::path& json_path, const fs::path& npy_path) {
  const std::string jp = json_path.string();
  require_regular_file(json_path);
  const nlohmann::json j = json::read_file(jp);
  json::Fields f(j, jp);
  std::string kind;
  f.require("kind", kind);
  Measurement m;
  m.source = npy_path.string();
  std::size_t expect_last = 0;
  if (kind == "phasor") {
    m.kind = MeasurementKind::Phasor;
    f.require("frequencies_hz", m.frequencies_hz);
    check_frequencies(m.frequencies_hz, jp, "/frequencies_hz");
    std::string convention;
    if (f.get("convention", convention) && convention != "exp(-j 2 pi f 2 r / c)")
      f.fail("convention", "expected \"exp(-j 2 pi f 2 r / c)\" (conjugate your data otherwise)");
    expect_last = m.frequencies_hz.size();
  } else if (kind == "correlation") {
    m.kind = MeasurementKind::Correlation;
    read_correlation_code(f, m);
    f.get("offset", m.offset);
  } else if (kind == "time-series") {
    m.kind = MeasurementKind::TimeSeries;
    f.require("t0_s", m.t0_s);
    f.require("dt_s", m.dt_s);
    f.require("psf_sigma_s", m.psf_sigma_s);
    check_time(f, "dt_s", m.dt_s, "a sample spacing");
    check_time(f, "psf_sigma_s", m.psf_sigma_s, "a PSF std");
    if (!(std::abs(m.t0_s) <= 1.0)) f.fail("t0_s", "expected |t0| <= 1 s, got " + num(m.t0_s));
  } else {
    f.fail("kind", "expected \"phasor\", \"correlation\" or \"time-series\", got \"" + kind + "\"");
  }
  f.get("units", m.units);
  f.get("noise_sigma", m.noise_sigma);
  std::string sigma_file, invalid_file;
  f.get("noise_sigma_npy", sigma_file);
  f.get("invalid_npy", invalid_file);
  std::string format;
  f.get("format", format);  // "tof-measurements" when written by tof render; recorded only
  nlohmann::json extra;
  f.get("source", extra);    // free, recorded only
  f.finish();
  if (!(m.noise_sigma < 1e30)) f.fail("noise_sigma", "expected a noise std < 1e30 (< 0: unknown), got " + num(m.noise_sigma));
  const io::NpyArray a = io::read_npy(npy_path.string());
  const bool complex_data = m.kind == MeasurementKind::Phasor;
  if (a.shape.size() != 3 || (complex_data && a.shape[2] != expect_last))
    throw std::runtime_error(npy_path.string() + ": expected a " + (complex_data ? "complex64" : "float32") +
                             " array (H, W, " + (complex_data ? "F) with F = " + std::to_string(expect_last) +
                                                                     " (the length of frequencies_hz)"
                                                               : std::string("S)")));
  for (std::size_t i = 0; i < 3; ++i)
    if (a.shape[i] < 1 || a.shape[i] > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::runtime_error(npy_path.string() + ": npy header field 'shape' dimension " + std::to_string(i) + " is " +
                               std::to_string(a.shape[i]) + ", expected 1.." +
                               std::to_string(std::numeric_limits<int>::max()));
  m.H = static_cast<int>(a.shape[0]);
  m.W = static_cast<int>(a.shape[1]);
  m.S = static_cast<int>(a.shape[2]);
  if (static_cast<std::size_t>(m.H) * static_cast<std::size_t>(m.W) > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error(npy_path.string() + ": npy header field 'shape': H x W above 2^31 - 1 pixels");
  if (complex_data) m.phasors = a.as<std::complex<float>>();
  else m.samples = a.as<float>();
  if (!sigma_file.empty()) {
    const fs::path sp = json_path.parent_path() / sigma_file;
    auto s = io::read_npy(sp.string()).as<float>();
    if (s.size() != static_cast<std::size_t>(m.H) * m.W)
      throw std::runtime_error(sp.string() + ": expected (H, W) = (" + std::to_string(m.H) + ", " +
                               std::to_string(m.W) + ") noise stds (named by " + jp + " /noise_sigma_npy)");
    for (std::size_t i = 0; i < s.size(); ++i)
      if (!(s[i] >= 0 && s[i] < 1e30f))
        throw std::runtime_error(sp.string() + ": element " + std::to_string(i) +
                                 " is not a noise std in [0, 1e30) (named by " + jp + " /noise_sigma_npy)");
    m.noise_sigma_map = std::move(s);
  }
  if (!invalid_file.empty()) {
    const fs::path ip = json_path.parent_path() / invalid_file;
    auto v = io::read_npy(ip.string()).as<std::uint8_t>();
    if (v.size() != static_cast<std::size_t>(m.H) * m.W)
      throw std::runtime_error(ip.string() + ": expected a (H, W) uint8 mask (named by " + jp + " /invalid_npy)");
    m.invalid = std::move(v);
  }
  const fs::path gt = json_path.parent_path() / "range_gt.npy";
  if (fs::is_regular_file(gt) && fs::exists(json_path.parent_path() / "meta.json")) {
    auto g = io::read_npy(gt.string()).as<float>();
    if (g.size() == static_cast<std::size_t>(m.H) * m.W) m.range_gt = std::move(g);
  }
  return m;
}

Measurement from_render_folder(const fs::path& dir) {
  const std::string meta_path = (dir / "meta.json").string();
  const nlohmann::json meta = json::read_file(meta_path);
  auto load = [&](const char* name) -> std::optional<io::NpyArray> {
    const fs::path p = dir / name;
    if (!fs::exists(p)) return std::nullopt;
    return io::read_npy(p.string());
  };
  std::vector<std::complex<float>> phasors;
  std::vector<float> electrons, amp, phase, gt;
  RenderArrays a;
  const bool sensor = meta.contains("sensor") && meta["sensor"].is_object() && meta["sensor"].contains("mode");
  if (!sensor) {
    auto p = load("phasors.npy");
    if (!p) throw std::runtime_error((dir / "phasors.npy").string() + ": missing");
    phasors = p->as<std::complex<float>>();
    a.phasors = &phasors;
  } else {
    auto e = load("frames_electrons.npy");
    if (!e) throw std::runtime_error((dir / "frames_electrons.npy").string() + ": missing (a sensor rig writes it)");
    electrons = e->as<float>();
    a.electrons = &electrons;
    if (auto x = load("amplitude_est.npy")) amp = x->as<float>(), a.amplitude_est = &amp;
    if (auto x = load("phase_est.npy")) phase = x->as<float>(), a.phase_est = &phase;
  }
  if (auto g = load("range_gt.npy")) gt = g->as<float>(), a.range_gt = &gt;
  std::vector<std::uint8_t> sat;
  if (auto x = load("saturation_mask.npy")) sat = x->as<std::uint8_t>(), a.saturation_mask = &sat;
  Measurement m = measurement_from_render(meta, meta_path, a);
  m.source = dir.string() + " (tof render, " + kind_name(m.kind) + ")";
  return m;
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
  auto check_size = [&](const std::vector<float>* v, std::size_t n, const char* name) {
    if (!v || v->size() != n)
      throw std::runtime_error(meta_path + ": " + name + " missing or not of the " + std::to_string(n) +
                               " elements meta.json implies");
  };
  if (a.range_gt && a.range_gt->size() == P) m.range_gt = *a.range_gt;
  const nlohmann::json* sensor_j = top.raw("sensor");
  const bool has_sensor = sensor_j && sensor_j->is_object() && sensor_j->contains("mode");
  if (!has_sensor) {
    // Minimal noise-free lock-in: the exact phasors of channel 0 (total) at every frequency.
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
  check_size(a.electrons, S * P, "frames_electrons.npy");
  m.units = "electrons";
  if (mode == "lockin") {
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
    if (total != S) top.fail("phase_offsets_rad", "expected as many phase steps in all as /sensor/sample_delays_s has entries");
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
  } else if (mode == "coded") {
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
  } else if (mode == "impulse") {
    m.kind = MeasurementKind::TimeSeries;
    double total_sigma = 0;
    s.require("total_sigma_s", total_sigma);
    if (S < 2) s.fail("sample_delays_s", "expected >= 2 time bins");
    m.dt_s = delays[1] - delays[0];
    check_time(s, "sample_delays_s", m.dt_s, "a bin width");
    if (!(std::abs(delays[0]) <= 1.0)) s.fail("sample_delays_s", 0, "expected |t0| <= 1 s, got " + num(delays[0]));
    if (!(total_sigma >= 0 && total_sigma <= 1.0)) s.fail("total_sigma_s", "expected a PSF std in [0, 1 s], got " + num(total_sigma));
    // Bin j integrates the Gaussian over [t_j, t_j + dt): a point sample at the bin centre of
    // the Gaussian convolved with a dt box, whose variance is sigma^2 + dt^2 / 12 (matched
    // second moment; the transient model needs a Gaussian PSF). Amplitudes come out as
    // w dt / (sqrt(2 pi) sigma_eff) in electrons.
    m.t0_s = delays[0] + 0.5 * m.dt_s;
    m.psf_sigma_s = std::sqrt(total_sigma * total_sigma + m.dt_s * m.dt_s / 12.0);
    if (!(m.psf_sigma_s > 0)) s.fail("total_sigma_s", "expected a PSF std > 0");
  } else {
    s.fail("mode", "expected lockin, coded or impulse, got \"" + mode + "\"");
  }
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

Measurement read_measurements(const std::string& path) {
  const fs::path p(path);
  if (fs::is_directory(p)) {
    if (fs::exists(p / "meta.json")) return from_render_folder(p);
    if (fs::exists(p / "measurements.json")) return from_pair(p / "measurements.json", p / "measurements.npy");
    throw std::runtime_error(path + ": neither a tof render folder (meta.json) nor measurements.json + measurements.npy");
  }
  if (p.extension() == ".json") return from_pair(p, fs::path(p).replace_extension(".npy"));
  if (p.extension() == ".npy") return from_pair(fs::path(p).replace_extension(".json"), p);
  throw std::runtime_error(path + ": expected a folder, a measurements .json or a .npy file");
}

std::vector<float> signal_to_noise(const Measurement& m) {
  const std::size_t P = static_cast<std::size_t>(m.H) * m.W, S = m.S;
  if (m.noise_sigma_map.size() != P) return {};
  std::vector<float> snr(P, 0.0f);
  for (std::size_t p = 0; p < P; ++p) {
    const double sigma = m.noise_sigma_map[p];
    if (!(sigma > 0)) return {};
    double v = 0;
    if (m.kind == MeasurementKind::Phasor) {
      v = std::numeric_limits<double>::max();
      for (std::size_t f = 0; f < S; ++f) v = std::min<double>(v, std::abs(m.phasors[p * S + f]));
      v /= sigma;
    } else {
      double mean = 0, ss = 0;
      for (std::size_t i = 0; i < S; ++i) mean += m.samples[p * S + i];
      mean /= std::max<std::size_t>(1, S);
      for (std::size_t i = 0; i < S; ++i) ss += (m.samples[p * S + i] - mean) * (m.samples[p * S + i] - mean);
      v = std::sqrt(std::max(0.0, ss - (static_cast<double>(S) - 1) * sigma * sigma)) / sigma;
    }
    snr[p] = std::isfinite(v) ? static_cast<float>(std::min(v, 3.0e38)) : 0.0f;
  }
  return snr;
}

nlohmann::json kind_fields_json(const Measurement& m) {
  nlohmann::json j{{"kind", kind_name(m.kind)}};
  switch (m.kind) {
    case MeasurementKind::Phasor: j["frequencies_hz"] = m.frequencies_hz; break;
    case MeasurementKind::Correlation:
      j["period_s"] = m.period_s;
      j["sample_period_s"] = m.sample_period_s;
      j["phi_hat"] = phi_hat_json(m.phi_hat);
      j["offset"] = m.offset;
      break;
    case MeasurementKind::TimeSeries:
      j["t0_s"] = m.t0_s;
      j["dt_s"] = m.dt_s;
      j["psf_sigma_s"] = m.psf_sigma_s;
      break;
  }
  return j;
}

void write_measurements(const std::string& dir, const Measurement& m) {
  io::ensure_directory(dir);
  const std::vector<std::size_t> shape{static_cast<std::size_t>(m.H), static_cast<std::size_t>(m.W),
                                       static_cast<std::size_t>(m.S)};
  nlohmann::json j = kind_fields_json(m);
  j["format"] = "tof-measurements";
  if (m.kind == MeasurementKind::Phasor) {
    io::write_npy((fs::path(dir) / "measurements.npy").string(), shape, m.phasors);
    j["convention"] = "exp(-j 2 pi f 2 r / c)";
  } else {
    io::write_npy((fs::path(dir) / "measurements.npy").string(), shape, m.samples);
  }
  j["units"] = m.units;
  if (m.noise_sigma >= 0) j["noise_sigma"] = m.noise_sigma;
  if (!m.noise_sigma_map.empty()) {
    io::write_npy((fs::path(dir) / "noise_sigma.npy").string(),
                  {static_cast<std::size_t>(m.H), static_cast<std::size_t>(m.W)}, m.noise_sigma_map);
    j["noise_sigma_npy"] = "noise_sigma.npy";
  }
  if (!m.invalid.empty()) {
    io::write_npy((fs::path(dir) / "invalid.npy").string(),
                  {static_cast<std::size_t>(m.H), static_cast<std::size_t>(m.W)}, m.invalid);
    j["invalid_npy"] = "invalid.npy";
  }
  io::write_file_atomic((fs::path(dir) / "measurements.json").string(), j.dump(2) + "\n");
}

void apply_code_file(Measurement& m, const std::string& code_path) {
  const nlohmann::json j = json::read_file(code_path);
  json::Fields f(j, code_path);
  Measurement code;
  read_correlation_code(f, code);
  if (code.phi_hat.empty()) f.fail("phi_hat", "required field is missing");
  // Everything else a calibration file holds is informative only.
  for (const char* k : {"format", "format_version", "phi", "gain", "residual", "range_m", "source", "samples",
                        "harmonics", "commit", "notes"})
    f.raw(k);
  f.finish();
  if (m.kind != MeasurementKind::Correlation)
    throw std::runtime_error(code_path + ": a correlation code applies to correlation measurements only, " +
                             m.source + " is of kind " + kind_name(m.kind));
  m.period_s = code.period_s;
  m.sample_period_s = code.sample_period_s;
  m.phi_hat = code.phi_hat;
}

}  // namespace tof::app
