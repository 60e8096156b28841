// Radiometry in electrons and the noise chain of a ToF pixel (docs/sensor.md).
//
// Radiometry (camera equation, e.g. Ohta & others / Jahne "Digital Image Processing" ch. 4; CamSim):
// a pixel seeing scene radiance L (W m^-2 sr^-1) through a lens of f-number N collects
//     Phi_pix = L * pi / (4 N^2) * cos^4(theta) * A_pix * fill            (W)
// and, over an exposure t, E = Phi_pix * t * QE * lambda / (h c) electrons. The renderer's
// radiance is per W/sr of the rendered emitter's intensity, so E scales with
// radiance_scale() = (emitter optical power / beam solid angle) / rendered intensity.
//
// Noise (per sample, i.e. per phase image or code delay): clean electrons
//     e = signal + ambient + dark;  noisy = Poisson(e) + Normal(0, read_noise^2),
// clipped at the full well; DN = round(noisy / gain) clamped to [0, 2^bits - 1]; a sample whose
// clean e exceeds the full well is flagged saturated and reads saturation_code.
// Random numbers are counter-based: sample (n, p) uses a stream keyed by (seed, n, p) only, so the
// result is the same for any thread count or processing order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tof::sensor {

enum class AmbientPreset {
  None,
  Indoor,    // ToFSim: 1e6 photons/s/pixel at the pixel
  Sunlight,  // 10 W/m^2 in band (AM1.5 ~1 W m^-2 nm^-1 near 880 nm x 10 nm filter) on albedo 0.5
  Custom,    // ambient_photons_per_s_per_pixel, or ambient_irradiance_w_m2 on ambient_albedo
};

// Upper bound on every electron count a rig gives (full well, read noise; docs/sensor.md):
// far above any real pixel, low enough that squares and sums of counts stay finite.
inline constexpr double kMaxElectrons = 1e12;

struct SensorSettings {
  // CamSim / WurblPT defaults (docs/sensor.md).
  double wavelength_m = 880e-9;
  double pixel_pitch_m = 12e-6;
  double fill_factor = 1.0;
  double quantum_efficiency = 0.8;
  double full_well_e = 100000.0;
  double modulation_contrast = 0.75;
  double exposure_s = 1000e-6;  // per phase image / code sample (with auto_exposure: the longest)
  // Auto exposure (sensor_rig.h auto_exposure_s): shorten the exposure so that the 99.9th
  // percentile over pixels of each pixel's brightest clean sample (signal + ambient + dark) is
  // auto_exposure_fill x full_well_e; never longer than exposure_s. Off: exposure_s as given.
  bool auto_exposure = false;
  double auto_exposure_fill = 0.8;
  // ToFSim read noise.
  double read_noise_e = 20.0;
  double dark_current_e_per_s = 0.0;
  // Lens. focal_length_m > 0 applies cos^4 off-axis falloff in pixel_falloff(); 0 = on-axis only.
  double f_number = 1.2;
  double focal_length_m = 0.0;
  // Emitter: optical power 0 = use the rendered emitter's intensity as is.
  double emitter_power_w = 0.0;
  double beam_solid_angle_sr = 1.0;  // power / solid angle = radiant intensity (uniform beam)
  // Ambient.
  AmbientPreset ambient = AmbientPreset::None;
  double ambient_photons_per_s_per_pixel = 0.0;
  double ambient_irradiance_w_m2 = 0.0;
  double ambient_albedo = 0.5;
  // ADC. adc_gain_e_per_dn 0 = full_well / (2^bits - 1); saturation_code -1 = 2^bits - 1.
  int adc_bits = 12;
  double adc_gain_e_per_dn = 0.0;
  long long saturation_code = -1;
};

void validate(const SensorSettings& s);  // throws std::invalid_argument naming the field

inline constexpr double kPlanck = 6.62607015e-34;  // J s (exact, SI 2019)

// Electrons per exposure per unit radiance (W m^-2 sr^-1) on the optical axis:
// pi / (4 N^2) * pitch^2 * fill * exposure * QE * lambda / (h c).
double electrons_per_radiance(const SensorSettings& s);
// Multiplier from the rendered emitter intensity (W/sr) to the sensor's emitter.
double radiance_scale(const SensorSettings& s, double rendered_intensity_w_sr);
// cos^4(theta) of pixel (x, y) in a W x H image (1 when focal_length_m = 0).
double pixel_falloff(const SensorSettings& s, int x, int y, int width, int height);
// Ambient electrons per exposure of an always-open pixel (multiply by the gate's mean, phi-hat_0 of
// the reference, for a gated tap).
double ambient_electrons(const SensorSettings& s);
double dark_electrons(const SensorSettings& s);
double adc_gain(const SensorSettings& s);
long long saturation_code(const SensorSettings& s);

enum : std::uint8_t { kFlagSaturated = 1, kFlagClipped = 2 };

struct NoisyFrames {
  std::size_t samples = 0, pixels = 0;
  std::vector<float> clean_e;       // (S, P) signal + ambient + dark, electrons, no noise
  std::vector<float> noisy_e;       // (S, P) after shot + read noise, clipped at the full well
  std::vector<float> dn;            // (S, P) ADC output (saturation_code where saturated)
  std::vector<std::uint8_t> flags;  // (S, P) kFlagSaturated: clean > full well; kFlagClipped: noisy or DN clipped
};

// signal_e (S, P) clean signal electrons; ambient_e per sample: constant `ambient_e` plus the
// optional per-pixel array ambient_per_pixel (P, may be null). Throws on negative or non-finite
// clean electrons.
NoisyFrames apply_noise(const float* signal_e, std::size_t samples, std::size_t pixels, double ambient_e,
                        const float* ambient_per_pixel, const SensorSettings& s, std::uint64_t seed);

// Counter-based draws (exposed for tests and reuse): stream keyed by (seed, a, b).
struct CounterRng {
  std::uint64_t key = 0, counter = 0;
  CounterRng(std::uint64_t seed, std::uint64_t a, std::uint64_t b);
  double uniform();                // (0, 1)
  double normal();                 // N(0, 1), Box-Muller
  long long poisson(double mean);  // exact: multiplication (mean < 10) or PTRS (Hormann 1993)
};

}  // namespace tof::sensor
