// The sensor part of a rig (the "sensor" object of scenes/rigs/*.json, docs/sensor.md) and the
// chain that turns one render channel into camera frames: clean correlation samples (renderer
// units) -> electrons -> noise -> DN. The rig's top-level frequencies_hz / phase_steps /
// phase_offsets_rad (the camera's rig, camera/rig.h) are passed in as plain values.
#pragma once

#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/sensor/codes.h"
#include "sim/sensor/impulse.h"
#include "sim/sensor/noise.h"

namespace tof::sensor {

enum class SensorMode {
  LockIn,   // per rig frequency f, phase steps theta_q (delays theta_q / (2 pi f)); code period 1/f
  Coded,    // one periodic code, `samples` delays n T / N of its period
  Impulse,  // pulsed source + time-resolved sensor (needs the histogram)
};
enum class MeasureRoute { Phasors, Histogram };

// How the code is given. Sinusoid / square take their period from the rig frequency (LockIn) or
// frequency_hz (Coded); chips (a "0101" string or an LFSR) take it from chip_rate_hz.
struct CodeSpec {
  CodeKind kind = CodeKind::Sinusoid;
  double duty = 0.5;
  std::string chips;                  // "0101..." (kind Chips, when lfsr_degree == 0)
  int lfsr_degree = 0;                // > 0: chips from an LFSR of this degree
  std::uint64_t lfsr_polynomial = 0;  // 0 = primitive_polynomial(degree)
  std::uint32_t lfsr_initial_state = 1;
  LfsrForm lfsr_form = LfsrForm::Fibonacci;
  double chip_rate_hz = 0;  // chips per second (Chips)
  double frequency_hz = 0;  // Coded mode with sinusoid / square
  double low = 0.0, high = 1.0;
};

struct SensorRig {
  SensorMode mode = SensorMode::LockIn;
  CodeSpec code;               // illumination
  bool has_reference = false;  // false: reference = illumination code
  CodeSpec reference;
  Response illumination_response, demodulation_response;
  // LockIn: harmonics kept per frequency (1 = sinusoid model, exact for sinusoids; > 1 for square
  // codes, needs frequencies m f rendered). Coded: harmonics M of the code (phasor route).
  int harmonics = 1;
  int samples = 0;  // Coded: N delays per period
  MeasureRoute route = MeasureRoute::Phasors;
  ImpulseSettings impulse;
  SensorSettings pixel;
  bool noise = true;
};

void validate(const SensorRig& r);

// The code of the rig at a given fundamental (LockIn) or its own period (frequency 0).
Code make_code(const CodeSpec& c, double frequency_hz = 0);
CorrelationSpec correlation_spec(const SensorRig& r, double frequency_hz = 0);

// Frequencies the renderer must produce (besides the steady image): LockIn: m f for every rig
// frequency f and m = 1..harmonics (duplicates removed, order kept); Coded + Phasors: m / T,
// m = 1..harmonics; otherwise none. needs_transient: Impulse, or Coded + Histogram.
std::vector<double> required_frequencies(const SensorRig& r, const std::vector<double>& rig_frequencies_hz);
bool needs_transient(const SensorRig& r);

// Reference delays of every sample in output order: LockIn (f, q) -> theta_q / (2 pi f); Coded n T/N;
// Impulse: bin left edges (auto axis resolved from the histogram axis start_m, bin_width_m, bins).
std::vector<double> sample_delays(const SensorRig& r, const std::vector<double>& rig_frequencies_hz,
                                  const std::vector<std::vector<double>>& offsets, double start_m = 0,
                                  double bin_width_m = 0, int hist_bins = 0);

// One render channel (renderer's layout: phasors (F, P) at rendered_hz, steady (P), channel
// `histogram_channel` of the sparse histogram (P, bins) or null) -> clean samples (S, P) in
// renderer units (radiance x phi). offsets: one list per rig frequency (LockIn only).
std::vector<float> clean_samples(const SensorRig& r, const std::vector<double>& rig_frequencies_hz,
                                 const std::vector<std::vector<double>>& offsets,
                                 const std::vector<double>& rendered_hz, const std::complex<float>* phasors,
                                 const float* steady, std::size_t pixels, const SparseTransient* histogram,
                                 int histogram_channel, double start_m, double bin_width_m);

// Renderer units -> electrons per sample: x electrons_per_radiance x radiance_scale x cos^4 per
// pixel (width x height image), then apply_noise with ambient x mean of the gate (reference
// phi-hat_0; 1 for Impulse) and the seed. With r.noise false, noisy = clean (no draws).
NoisyFrames sense(const SensorRig& r, const std::vector<float>& clean, std::size_t samples, int width, int height,
                  double rendered_intensity_w_sr, double gate_mean, std::uint64_t seed);
// The quantile of auto exposure: 0.999, the 99.9th percentile (meta.json exposure.percentile).
inline constexpr double kAutoExposureQuantile = 0.999;
// Auto exposure (SensorSettings::auto_exposure): the exposure t <= r.pixel.exposure_s at which the
// kAutoExposureQuantile (99.9th) percentile over pixels (nearest rank) of each pixel's brightest clean sample reaches
// auto_exposure_fill x full_well_e. Every electron term (signal, ambient, dark) is proportional to
// the exposure, so t = t0 min(1, fill FW / e_q(t0)), e_q(t0) the percentile at t0 = exposure_s;
// t0 when e_q is 0. Same arguments as sense(); r.pixel.exposure_s when auto_exposure is off.
double auto_exposure_s(const SensorRig& r, const std::vector<float>& clean, std::size_t samples, int width, int height,
                       double rendered_intensity_w_sr, double gate_mean);
// The gate's mean (the reference's DC level after the contrast; phi-hat_0 of the correlation).
double gate_mean(const SensorRig& r, const std::vector<double>& rig_frequencies_hz);

}  // namespace tof::sensor
