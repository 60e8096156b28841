#include "tools/io/measurement_io.h"

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>

#include "camera/measurement.h"
#include "tof/json_fields.h"
#include "tof/regular_file.h"
#include "tof/solvers/types.h"
#include "tools/io/atomic_file.h"
#include "tools/io/npy.h"

namespace tof::io {
namespace fs = std::filesystem;
using camera::check_frequencies;
using camera::check_time;
using camera::phi_hat_from_json;

nlohmann::json phi_hat_json(const std::vector<std::complex<double>>& phi_hat) {
  std::vector<double> re, im;
  for (const auto& v : phi_hat) {
    re.push_back(v.real());
    im.push_back(v.imag());
  }
  return {{"m_min", -static_cast<int>(phi_hat.size() / 2)}, {"re", re}, {"im", im}};
}

namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// Only regular files are read: a FIFO would block, a device never ends (tof/regular_file.h).
void require_regular_file(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) throw std::runtime_error(p.string() + ": missing");
  const std::string why = files::refusal(p.string(), st, std::numeric_limits<std::uint64_t>::max());
  if (!why.empty()) throw std::runtime_error(why);
}

void read_correlation_code(json::Fields& f, Measurement& m) {
  f.require("period_s", m.period_s);
  f.require("sample_period_s", m.sample_period_s);
  if (!(m.period_s >= 1.0 / solvers::kMaxFrequencyHz && m.period_s <= 1.0 / solvers::kMinFrequencyHz))
    f.fail("period_s",
           "expected a period in [1e-15 s, 1 s] (harmonics 1 / T in [1 Hz, 1e15 Hz]), got " + num(m.period_s));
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
  f.get("source", extra);  // free, recorded only
  f.finish();
  if (!(m.noise_sigma < 1e30))
    f.fail("noise_sigma", "expected a noise std < 1e30 (< 0: unknown), got " + num(m.noise_sigma));
  const NpyArray a = read_npy(npy_path.string());
  const bool complex_data = m.kind == MeasurementKind::Phasor;
  if (a.shape.size() != 3 || (complex_data && a.shape[2] != expect_last))
    throw std::runtime_error(
        npy_path.string() + ": expected a " + (complex_data ? "complex64" : "float32") + " array (H, W, " +
        (complex_data ? "F) with F = " + std::to_string(expect_last) + " (the length of frequencies_hz)"
                      : std::string("S)")));
  for (std::size_t i = 0; i < 3; ++i)
    if (a.shape[i] < 1 || a.shape[i] > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::runtime_error(npy_path.string() + ": npy header field 'shape' dimension " + std::to_string(i) +
                               " is " + std::to_string(a.shape[i]) + ", expected 1.." +
                               std::to_string(std::numeric_limits<int>::max()));
  m.H = static_cast<int>(a.shape[0]);
  m.W = static_cast<int>(a.shape[1]);
  m.S = static_cast<int>(a.shape[2]);
  if (static_cast<std::size_t>(m.H) * static_cast<std::size_t>(m.W) >
      static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error(npy_path.string() + ": npy header field 'shape': H x W above 2^31 - 1 pixels");
  if (complex_data)
    m.phasors = a.as<std::complex<float>>();
  else
    m.samples = a.as<float>();
  if (!sigma_file.empty()) {
    const fs::path sp = json_path.parent_path() / sigma_file;
    auto s = read_npy(sp.string()).as<float>();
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
    auto v = read_npy(ip.string()).as<std::uint8_t>();
    if (v.size() != static_cast<std::size_t>(m.H) * m.W)
      throw std::runtime_error(ip.string() + ": expected a (H, W) uint8 mask (named by " + jp + " /invalid_npy)");
    m.invalid = std::move(v);
  }
  const fs::path gt = json_path.parent_path() / "range_gt.npy";
  if (fs::is_regular_file(gt) && fs::exists(json_path.parent_path() / "meta.json")) {
    auto g = read_npy(gt.string()).as<float>();
    if (g.size() == static_cast<std::size_t>(m.H) * m.W) m.range_gt = std::move(g);
  }
  return m;
}

Measurement from_render_folder(const fs::path& dir) {
  const std::string meta_path = (dir / "meta.json").string();
  const nlohmann::json meta = json::read_file(meta_path);
  auto load = [&](const char* name) -> std::optional<NpyArray> {
    const fs::path p = dir / name;
    if (!fs::exists(p)) return std::nullopt;
    return read_npy(p.string());
  };
  std::vector<std::complex<float>> phasors;
  std::vector<float> electrons, amp, phase, gt;
  camera::RenderArrays a;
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
  Measurement m = camera::measurement_from_render(meta, meta_path, a);
  m.source = dir.string() + " (tof render, " + kind_name(m.kind) + ")";
  return m;
}

}  // namespace

Measurement read_measurements(const std::string& path) {
  const fs::path p(path);
  if (fs::is_directory(p)) {
    if (fs::exists(p / "meta.json")) return from_render_folder(p);
    if (fs::exists(p / "measurements.json")) return from_pair(p / "measurements.json", p / "measurements.npy");
    throw std::runtime_error(path +
                             ": neither a tof render folder (meta.json) nor measurements.json + measurements.npy");
  }
  if (p.extension() == ".json") return from_pair(p, fs::path(p).replace_extension(".npy"));
  if (p.extension() == ".npy") return from_pair(fs::path(p).replace_extension(".json"), p);
  throw std::runtime_error(path + ": expected a folder, a measurements .json or a .npy file");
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
  ensure_directory(dir);
  const std::vector<std::size_t> shape{static_cast<std::size_t>(m.H), static_cast<std::size_t>(m.W),
                                       static_cast<std::size_t>(m.S)};
  nlohmann::json j = kind_fields_json(m);
  j["format"] = "tof-measurements";
  if (m.kind == MeasurementKind::Phasor) {
    write_npy((fs::path(dir) / "measurements.npy").string(), shape, m.phasors);
    j["convention"] = "exp(-j 2 pi f 2 r / c)";
  } else {
    write_npy((fs::path(dir) / "measurements.npy").string(), shape, m.samples);
  }
  j["units"] = m.units;
  if (m.noise_sigma >= 0) j["noise_sigma"] = m.noise_sigma;
  if (!m.noise_sigma_map.empty()) {
    write_npy((fs::path(dir) / "noise_sigma.npy").string(),
              {static_cast<std::size_t>(m.H), static_cast<std::size_t>(m.W)}, m.noise_sigma_map);
    j["noise_sigma_npy"] = "noise_sigma.npy";
  }
  if (!m.invalid.empty()) {
    write_npy((fs::path(dir) / "invalid.npy").string(), {static_cast<std::size_t>(m.H), static_cast<std::size_t>(m.W)},
              m.invalid);
    j["invalid_npy"] = "invalid.npy";
  }
  write_file_atomic((fs::path(dir) / "measurements.json").string(), j.dump(2) + "\n");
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
    throw std::runtime_error(code_path + ": a correlation code applies to correlation measurements only, " + m.source +
                             " is of kind " + kind_name(m.kind));
  m.period_s = code.period_s;
  m.sample_period_s = code.sample_period_s;
  m.phi_hat = code.phi_hat;
}

}  // namespace tof::io
