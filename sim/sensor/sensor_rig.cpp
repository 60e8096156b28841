#include "sim/sensor/sensor_rig.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/sensor/measure.h"
#include "tof/conventions.h"

namespace tof::sensor {
namespace {

bool is_chips(const CodeSpec& c) { return c.kind == CodeKind::Chips; }

}  // namespace

Code make_code(const CodeSpec& c, double f) {
  Code out;
  if (is_chips(c)) {
    std::vector<std::uint8_t> chips;
    if (c.lfsr_degree > kMaxLfsrDegree)
      throw std::invalid_argument("sensor: code: lfsr degree must be in 2.." + std::to_string(kMaxLfsrDegree) +
                                  ", got " + std::to_string(c.lfsr_degree));
    if (c.lfsr_degree > 0) {
      const std::uint64_t poly = c.lfsr_polynomial ? c.lfsr_polynomial : primitive_polynomial(c.lfsr_degree);
      chips = lfsr_sequence(poly, c.lfsr_initial_state, c.lfsr_form);
    } else {
      chips = chips_from_string(c.chips);
    }
    if (!(c.chip_rate_hz > 0)) throw std::invalid_argument("sensor: code: chip_rate_hz must be > 0 for chips");
    out = chip_code(chips, c.chip_rate_hz);
  } else {
    const double freq = f > 0 ? f : c.frequency_hz;
    if (!(freq > 0)) throw std::invalid_argument("sensor: code: frequency_hz must be > 0");
    out = c.kind == CodeKind::Square ? square_code(freq, c.duty) : sinusoid_code(freq);
  }
  out.low = c.low;
  out.high = c.high;
  validate(out);
  return out;
}

CorrelationSpec correlation_spec(const SensorRig& r, double f) {
  CorrelationSpec s;
  s.illumination = make_code(r.code, f);
  s.reference = r.has_reference ? make_code(r.reference, f) : s.illumination;
  s.illumination_response = r.illumination_response;
  s.demodulation_response = r.demodulation_response;
  s.modulation_contrast = r.pixel.modulation_contrast;
  validate(s);
  return s;
}

void validate(const SensorRig& r) {
  validate(r.pixel);
  if (r.harmonics < 1 || r.harmonics > 4096) throw std::invalid_argument("sensor: harmonics must be in 1..4096");
  if (r.mode == SensorMode::LockIn && is_chips(r.code))
    throw std::invalid_argument("sensor: mode lockin needs a sinusoid or square code (use mode coded for chips)");
  if (r.mode == SensorMode::Coded) {
    if (r.samples < 1 || r.samples > kMaxChips)
      throw std::invalid_argument("sensor: samples must be in 1.." + std::to_string(kMaxChips) + " in mode coded");
    correlation_spec(r);
  }
  if (r.mode == SensorMode::Impulse) {
    ImpulseSettings s = r.impulse;  // auto fields (start_s < 0, bins 0) are resolved at run time
    if (s.start_s < 0) s.start_s = 0;
    if (s.bins == 0) s.bins = 1;
    validate(s);
  }
}

std::vector<double> required_frequencies(const SensorRig& r, const std::vector<double>& rig_f) {
  std::vector<double> out;
  auto add = [&](double f) {
    for (double g : out)
      if (std::abs(g - f) <= 1e-9 * f) return;
    out.push_back(f);
  };
  if (r.mode == SensorMode::LockIn) {
    for (double f : rig_f) add(f);  // fundamentals first: they keep the rig's order
    for (int m = 2; m <= r.harmonics; ++m)
      for (double f : rig_f) add(m * f);
  } else if (r.mode == SensorMode::Coded && r.route == MeasureRoute::Phasors) {
    for (double f : harmonic_frequencies(period_s(correlation_spec(r)), r.harmonics)) add(f);
  }
  return out;
}

bool needs_transient(const SensorRig& r) {
  return r.mode == SensorMode::Impulse || (r.mode == SensorMode::Coded && r.route == MeasureRoute::Histogram);
}

std::vector<double> sample_delays(const SensorRig& r, const std::vector<double>& rig_f,
                                  const std::vector<std::vector<double>>& offsets, double start_m, double bw,
                                  int hist_bins) {
  std::vector<double> t;
  if (r.mode == SensorMode::LockIn) {
    if (offsets.size() != rig_f.size()) throw std::invalid_argument("sensor: one offset list per frequency");
    for (std::size_t i = 0; i < rig_f.size(); ++i)
      for (double d : offsets_to_delays(offsets[i], rig_f[i])) t.push_back(d);
  } else if (r.mode == SensorMode::Coded) {
    t = uniform_delays(period_s(correlation_spec(r)), r.samples);
  } else {
    const ImpulseSettings s = resolve_axis(r.impulse, start_m, bw, hist_bins);
    for (int j = 0; j < s.bins; ++j) t.push_back(s.start_s + j * s.bin_width_s);
  }
  return t;
}

std::vector<float> clean_samples(const SensorRig& r, const std::vector<double>& rig_f,
                                 const std::vector<std::vector<double>>& offsets, const std::vector<double>& rendered,
                                 const std::complex<float>* phasors, const float* steady, std::size_t P,
                                 const SparseTransient* hist, int hist_channel, double start_m, double bw) {
  validate(r);
  if (r.mode == SensorMode::Impulse) {
    if (!hist) throw std::invalid_argument("sensor: mode impulse needs the transient histogram");
    if (hist->pixels != P) throw std::invalid_argument("sensor: the histogram's pixel count differs from the image's");
    const auto pb = impulse_from_histogram(*hist, hist_channel, start_m, bw, r.impulse);  // (P, B)
    std::vector<float> out(pb.size());
    const std::size_t B = resolve_axis(r.impulse, start_m, bw, hist->bins).bins;
    for (std::size_t p = 0; p < P; ++p)
      for (std::size_t j = 0; j < B; ++j) out[j * P + p] = pb[p * B + j];  // -> (S, P)
    return out;
  }
  if (r.mode == SensorMode::Coded) {
    const auto spec = correlation_spec(r);
    const double T = period_s(spec);
    const auto delays = uniform_delays(T, r.samples);
    if (r.route == MeasureRoute::Histogram) {
      if (!hist) throw std::invalid_argument("sensor: route histogram needs the transient histogram");
      if (hist->pixels != P)
        throw std::invalid_argument("sensor: the histogram's pixel count differs from the image's");
      return coded_from_histogram(*hist, hist_channel, start_m, bw, tabulate_phi(spec, 64 * 1024), delays);
    }
    const auto idx = find_frequencies(rendered, harmonic_frequencies(T, r.harmonics));
    return coded_from_phasors(phasors, steady, P, idx, phi_hat(spec, r.harmonics), T, delays);
  }
  // LockIn: per frequency, harmonics m f (route (a) when harmonics == 1, (b) otherwise).
  if (offsets.size() != rig_f.size()) throw std::invalid_argument("sensor: one offset list per frequency");
  std::vector<float> out;
  for (std::size_t i = 0; i < rig_f.size(); ++i) {
    const auto spec = correlation_spec(r, rig_f[i]);
    const double T = 1.0 / rig_f[i];
    const auto idx = find_frequencies(rendered, harmonic_frequencies(T, r.harmonics));
    const auto part = coded_from_phasors(phasors, steady, P, idx, phi_hat(spec, r.harmonics), T,
                                         offsets_to_delays(offsets[i], rig_f[i]));
    out.insert(out.end(), part.begin(), part.end());
  }
  return out;
}

double gate_mean(const SensorRig& r, const std::vector<double>& rig_f) {
  if (r.mode == SensorMode::Impulse) return 1.0;
  const double f = r.mode == SensorMode::LockIn ? (rig_f.empty() ? 1.0 : rig_f[0]) : 0.0;
  return phi_hat(correlation_spec(r, f), 0)[0].real();
}

double auto_exposure_s(const SensorRig& r, const std::vector<float>& clean, std::size_t S, int width, int height,
                       double rendered_intensity, double gate) {
  validate(r.pixel);
  const SensorSettings& px = r.pixel;
  if (!px.auto_exposure) return px.exposure_s;
  const std::size_t P = static_cast<std::size_t>(width) * height;
  if (P == 0 || clean.size() != S * P)
    throw std::invalid_argument("auto_exposure_s: clean samples must be (S, width * height)");
  const double k = electrons_per_radiance(px) * radiance_scale(px, rendered_intensity);
  const double offset = ambient_electrons(px) * gate + dark_electrons(px);
  std::vector<double> peak(P);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * width + x;
      const double kp = k * pixel_falloff(px, x, y, width, height);
      double m = 0;
      for (std::size_t n = 0; n < S; ++n) m = std::max(m, kp * static_cast<double>(clean[n * P + p]));
      peak[p] = m + offset;
    }
  // Nearest-rank percentile: deterministic, independent of any ordering but the values'.
  const std::size_t rank =
      std::min(P - 1, static_cast<std::size_t>(std::ceil(kAutoExposureQuantile * static_cast<double>(P))) - 1);
  std::nth_element(peak.begin(), peak.begin() + static_cast<std::ptrdiff_t>(rank), peak.end());
  const double eq = peak[rank];
  if (!(eq > 0) || !std::isfinite(eq)) return px.exposure_s;
  return px.exposure_s * std::min(1.0, px.auto_exposure_fill * px.full_well_e / eq);
}

NoisyFrames sense(const SensorRig& r, const std::vector<float>& clean, std::size_t S, int width, int height,
                  double rendered_intensity, double gate, std::uint64_t seed) {
  validate(r.pixel);
  const std::size_t P = static_cast<std::size_t>(width) * height;
  if (clean.size() != S * P) throw std::invalid_argument("sense: clean samples must be (S, width * height)");
  const double k = electrons_per_radiance(r.pixel) * radiance_scale(r.pixel, rendered_intensity);
  std::vector<float> e(clean.size());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double kp = k * pixel_falloff(r.pixel, x, y, width, height);
      const std::size_t p = static_cast<std::size_t>(y) * width + x;
      for (std::size_t n = 0; n < S; ++n) e[n * P + p] = static_cast<float>(kp * clean[n * P + p]);
    }
  SensorSettings px = r.pixel;
  if (!r.noise) px.read_noise_e = 0;
  auto out = apply_noise(e.data(), S, P, ambient_electrons(r.pixel) * gate, nullptr, px, seed);
  if (!r.noise) {
    // Noise off: the "noisy" frames are the clean ones, clipped and quantised the same way.
    const double g = adc_gain(px), max_dn = static_cast<double>((1ll << px.adc_bits) - 1);
    for (std::size_t i = 0; i < out.clean_e.size(); ++i) {
      const double c = std::min<double>(out.clean_e[i], px.full_well_e);
      out.noisy_e[i] = static_cast<float>(c);
      out.flags[i] &= kFlagSaturated;
      if (out.clean_e[i] > px.full_well_e) out.flags[i] |= kFlagClipped;
      out.dn[i] = (out.flags[i] & kFlagSaturated) ? static_cast<float>(saturation_code(px))
                                                  : static_cast<float>(std::clamp(std::round(c / g), 0.0, max_dn));
    }
  }
  return out;
}

}  // namespace tof::sensor
