#include "sim/sensor/noise.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "tof/conventions.h"
#include "tof/rng.h"

namespace tof::sensor {
namespace {

// splitmix64 step: advance by the golden gamma, then the shared finaliser (tof/rng.h).
std::uint64_t splitmix_step(std::uint64_t z) { return tof::mix64(z + kGolden64); }

void need(bool ok, const char* field, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string("sensor: ") + field + ": expected " + what);
}

}  // namespace

CounterRng::CounterRng(std::uint64_t seed, std::uint64_t a, std::uint64_t b)
    : key(splitmix_step(splitmix_step(splitmix_step(seed) ^ a) ^ (b * 0xD1B54A32D192ED03ull))) {}

double CounterRng::uniform() {
  const std::uint64_t u = splitmix_step(key ^ splitmix_step(counter++));
  return (static_cast<double>(u >> 11) + 0.5) * 0x1.0p-53;
}

double CounterRng::normal() {
  const double u1 = uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

long long CounterRng::poisson(double lam) {
  if (!(lam > 0)) return 0;
  if (lam < 10) {
    // Knuth: count uniforms until their product drops below exp(-lambda).
    const double L = std::exp(-lam);
    long long k = 0;
    double p = uniform();
    while (p > L) {
      ++k;
      p *= uniform();
    }
    return k;
  }
  // PTRS, transformed rejection with squeeze (Hormann 1993, as in numpy's random_poisson_ptrs).
  const double slam = std::sqrt(lam), loglam = std::log(lam);
  const double b = 0.931 + 2.53 * slam, a = -0.059 + 0.02483 * b;
  const double invalpha = 1.1239 + 1.1328 / (b - 3.4), vr = 0.9277 - 3.6224 / (b - 2);
  for (;;) {
    const double U = uniform() - 0.5, V = uniform();
    const double us = 0.5 - std::abs(U);
    const double k = std::floor((2 * a / us + b) * U + lam + 0.43);
    if (us >= 0.07 && V <= vr) return static_cast<long long>(k);
    if (k < 0 || (us < 0.013 && V > us)) continue;
    if (std::log(V) + std::log(invalpha) - std::log(a / (us * us) + b) <= -lam + k * loglam - std::lgamma(k + 1))
      return static_cast<long long>(k);
  }
}

void validate(const SensorSettings& s) {
  need(s.wavelength_m > 0 && s.wavelength_m < 1e-4, "wavelength_m", "a wavelength in (0, 1e-4) m");
  need(s.pixel_pitch_m > 0 && s.pixel_pitch_m < 1e-2, "pixel_pitch_m", "a pitch in (0, 1e-2) m");
  need(s.fill_factor > 0 && s.fill_factor <= 1, "fill_factor", "a value in (0, 1]");
  need(s.quantum_efficiency > 0 && s.quantum_efficiency <= 1, "quantum_efficiency", "a value in (0, 1]");
  need(s.full_well_e > 0 && s.full_well_e <= kMaxElectrons, "full_well_e", "a number in (0, 1e12] electrons");
  need(s.modulation_contrast >= 0 && s.modulation_contrast <= 1, "modulation_contrast", "a value in [0, 1]");
  need(s.exposure_s > 0 && std::isfinite(s.exposure_s), "exposure_s", "a positive number");
  need(s.auto_exposure_fill > 0 && s.auto_exposure_fill <= 1, "auto_exposure_fill", "a value in (0, 1]");
  need(s.read_noise_e >= 0 && s.read_noise_e <= kMaxElectrons, "read_noise_e", "a number in [0, 1e12] electrons");
  need(s.dark_current_e_per_s >= 0 && std::isfinite(s.dark_current_e_per_s), "dark_current_e_per_s", "a number >= 0");
  need(s.f_number > 0 && std::isfinite(s.f_number), "f_number", "a positive number");
  need(s.focal_length_m >= 0 && std::isfinite(s.focal_length_m), "focal_length_m", "a number >= 0");
  need(s.emitter_power_w >= 0 && std::isfinite(s.emitter_power_w), "emitter_power_w", "a number >= 0");
  need(s.beam_solid_angle_sr > 0 && s.beam_solid_angle_sr <= 4 * kPi, "beam_solid_angle_sr",
       "a solid angle in (0, 4 pi]");
  need(s.ambient_photons_per_s_per_pixel >= 0 && std::isfinite(s.ambient_photons_per_s_per_pixel),
       "ambient_photons_per_s_per_pixel", "a number >= 0");
  need(s.ambient_irradiance_w_m2 >= 0 && std::isfinite(s.ambient_irradiance_w_m2), "ambient_irradiance_w_m2",
       "a number >= 0");
  need(s.ambient_albedo >= 0 && s.ambient_albedo <= 1, "ambient_albedo", "a value in [0, 1]");
  need(s.adc_bits >= 1 && s.adc_bits <= 24, "adc_bits", "an integer in 1..24");
  need(s.adc_gain_e_per_dn >= 0 && std::isfinite(s.adc_gain_e_per_dn), "adc_gain_e_per_dn", "a number >= 0 (0 = auto)");
  need(s.saturation_code >= -1 && s.saturation_code < (1ll << 31), "saturation_code", "-1 (auto) or a code >= 0");
}

double electrons_per_radiance(const SensorSettings& s) {
  const double area = s.pixel_pitch_m * s.pixel_pitch_m * s.fill_factor;
  const double photons_per_joule = s.wavelength_m / (kPlanck * kSpeedOfLight);
  return kPi / (4.0 * s.f_number * s.f_number) * area * s.exposure_s * s.quantum_efficiency * photons_per_joule;
}

double radiance_scale(const SensorSettings& s, double rendered) {
  if (s.emitter_power_w <= 0) return 1.0;
  if (!(rendered > 0)) throw std::invalid_argument("radiance_scale: rendered emitter intensity must be > 0");
  return (s.emitter_power_w / s.beam_solid_angle_sr) / rendered;
}

double pixel_falloff(const SensorSettings& s, int x, int y, int width, int height) {
  if (s.focal_length_m <= 0) return 1.0;
  const double dx = (x + 0.5 - 0.5 * width) * s.pixel_pitch_m, dy = (y + 0.5 - 0.5 * height) * s.pixel_pitch_m;
  const double c2 = s.focal_length_m * s.focal_length_m / (s.focal_length_m * s.focal_length_m + dx * dx + dy * dy);
  return c2 * c2;
}

double ambient_electrons(const SensorSettings& s) {
  double photons_per_s = 0;
  switch (s.ambient) {
    case AmbientPreset::None: return 0.0;
    case AmbientPreset::Indoor: photons_per_s = 1e6; break;
    case AmbientPreset::Sunlight:
    case AmbientPreset::Custom: {
      const double E = s.ambient == AmbientPreset::Sunlight ? 10.0 : s.ambient_irradiance_w_m2;
      const double albedo = s.ambient == AmbientPreset::Sunlight ? 0.5 : s.ambient_albedo;
      // Lambertian surface: L = albedo E / pi; camera equation as above.
      const double L = albedo * E / kPi;
      const double watts =
          L * kPi / (4.0 * s.f_number * s.f_number) * s.pixel_pitch_m * s.pixel_pitch_m * s.fill_factor;
      photons_per_s = watts * s.wavelength_m / (kPlanck * kSpeedOfLight);
      if (s.ambient == AmbientPreset::Custom) photons_per_s += s.ambient_photons_per_s_per_pixel;
      break;
    }
  }
  return photons_per_s * s.exposure_s * s.quantum_efficiency;
}

double dark_electrons(const SensorSettings& s) { return s.dark_current_e_per_s * s.exposure_s; }

double adc_gain(const SensorSettings& s) {
  return s.adc_gain_e_per_dn > 0 ? s.adc_gain_e_per_dn : s.full_well_e / static_cast<double>((1ll << s.adc_bits) - 1);
}

long long saturation_code(const SensorSettings& s) {
  return s.saturation_code >= 0 ? s.saturation_code : (1ll << s.adc_bits) - 1;
}

NoisyFrames apply_noise(const float* signal, std::size_t S, std::size_t P, double ambient_e, const float* amb_px,
                        const SensorSettings& s, std::uint64_t seed) {
  validate(s);
  if (!(ambient_e >= 0) || !std::isfinite(ambient_e))
    throw std::invalid_argument("apply_noise: ambient_e must be >= 0");
  NoisyFrames out;
  out.samples = S;
  out.pixels = P;
  out.clean_e.resize(S * P);
  out.noisy_e.resize(S * P);
  out.dn.resize(S * P);
  out.flags.assign(S * P, 0);
  const double dark = dark_electrons(s), gain = adc_gain(s), max_dn = static_cast<double>((1ll << s.adc_bits) - 1);
  const double sat_code = static_cast<double>(saturation_code(s));
  for (std::size_t n = 0; n < S; ++n)
    for (std::size_t p = 0; p < P; ++p) {
      const std::size_t i = n * P + p;
      const double clean = signal[i] + ambient_e + (amb_px ? amb_px[p] : 0.0f) + dark;
      if (!(clean >= 0) || !std::isfinite(clean))
        throw std::invalid_argument("apply_noise: clean electrons must be finite and >= 0 (sample " +
                                    std::to_string(n) + ", pixel " + std::to_string(p) + ")");
      CounterRng rng(seed, n, p);
      double e = static_cast<double>(rng.poisson(clean));
      if (s.read_noise_e > 0) e += s.read_noise_e * rng.normal();
      std::uint8_t flag = clean > s.full_well_e ? kFlagSaturated : 0;
      if (e > s.full_well_e) {
        e = s.full_well_e;
        flag |= kFlagClipped;
      }
      double dn = std::round(e / gain);
      if (dn < 0 || dn > max_dn) {
        dn = std::clamp(dn, 0.0, max_dn);
        flag |= kFlagClipped;
      }
      if (flag & kFlagSaturated) dn = sat_code;
      out.clean_e[i] = static_cast<float>(clean);
      out.noisy_e[i] = static_cast<float>(e);
      out.dn[i] = static_cast<float>(dn);
      out.flags[i] = flag;
    }
  return out;
}

}  // namespace tof::sensor
