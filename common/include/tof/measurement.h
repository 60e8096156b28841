// The one measurement type the camera model produces and the solvers consume: the arrays of an
// H x W frame and the forward model they follow (docs/formats.md, "Measurements";
// docs/conventions.md). Three kinds:
//   phasor       complex64 (H,W,F): M(f) = sum_k a_k exp(-j 2 pi f 2 r_k / c);
//   correlation  float32 (H,W,N): y_n = sum_k beta_k phi(n Ts - tau_k) + D (docs/solvers.md,
//                "Coded ToF"), with the code's period T, sample period Ts and phi-hat_m;
//   time-series  float32 (H,W,T): m_i = (h * psi)(t0 + i dt), psi a Gaussian of std sigma.
// Plain data: no files (tools/io reads and writes it), no Embree, no glTF.
#pragma once

#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tof {

enum class MeasurementKind { Phasor, Correlation, TimeSeries };

inline const char* kind_name(MeasurementKind k) {
  switch (k) {
    case MeasurementKind::Phasor: return "phasor";
    case MeasurementKind::Correlation: return "correlation";
    case MeasurementKind::TimeSeries: return "time-series";
  }
  return "?";
}

struct Measurement {
  MeasurementKind kind = MeasurementKind::Phasor;
  std::string source;                        // what was read, for messages and solve.json
  int H = 0, W = 0, S = 0;                   // S = F (phasor), N (correlation), T (time-series)
  std::vector<std::complex<float>> phasors;  // (H,W,F), phasor kind
  std::vector<float> samples;                // (H,W,S), correlation and time-series kinds
  // phasor
  std::vector<double> frequencies_hz;
  // correlation: phi(t) = sum_{|m| <= Omega} phi_hat_m exp(+j 2 pi m t / T), m = -Omega..Omega
  double period_s = 0, sample_period_s = 0;
  std::vector<std::complex<double>> phi_hat;
  bool offset = true;
  // time-series: sample i at t0 + i dt (s); Gaussian PSF std sigma (s)
  double t0_s = 0, dt_s = 0, psf_sigma_s = 0;
  // Noise std of one measurement value (phasor: E|e|^2 = sigma^2; samples: real std), < 0 unknown;
  // per pixel when known (render folders with a sensor), and a scalar summary (the median).
  double noise_sigma = -1;
  std::vector<float> noise_sigma_map;  // (H,W) or empty
  std::string units;
  // (H,W) 1 = unusable pixel (a saturated sample, or the pair's `invalid_npy`); solvers report
  // such pixels as invalid input with zeros. Empty: none.
  std::vector<std::uint8_t> invalid;
  // Ground truth, render folders only.
  std::optional<std::vector<float>> range_gt;  // (H,W)
};

}  // namespace tof
