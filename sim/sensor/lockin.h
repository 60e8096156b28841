// Minimal lock-in pixel: sinusoidal modulation at a list of frequencies, Q phase
// steps per frequency, correlation samples made from the renderer's exact phasors.
//
// Model (docs/conventions.md, thesis sec. 2.2.1): for a pixel with transient h(t), steady image
// D = H(0) = integral h dt and phasor H(f) = integral h(t) exp(-j 2 pi f t) dt, the sample at
// phase step theta_q is
//     c_q = kappa * (D + Re(H(f) exp(j theta_q))) = kappa * (D + A cos(theta_q - phi)),
// with A = |H(f)| and phi = -arg H(f) (= 2 pi f tau for a single return). The gain kappa is 1
// (samples in the renderer's radiance units); modulation contrast, radiometry in electrons
// and noise belong to the full sensor model. No noise is added here.
#pragma once

#include <complex>
#include <vector>

namespace tof::sensor {

// Upper bound on phase steps per frequency (docs/sensor.md): real sensors use 3 to 8; more is
// a typo that would make an EXR of hundreds of thousands of channels.
inline constexpr int kMaxPhaseSteps = 1024;

struct LockInSettings {
  int phase_steps = 4;  // Q in [3, kMaxPhaseSteps]
  // Per-frequency phase offsets theta_q in radians. Empty: theta_q = 2 pi q / Q for every
  // frequency. Otherwise one list of Q offsets per frequency.
  std::vector<std::vector<double>> phase_offsets;
};

// Throws std::invalid_argument naming the bad field.
void validate(const LockInSettings& s, std::size_t num_frequencies);

// The offsets actually used, one list of Q per frequency.
std::vector<std::vector<double>> resolved_offsets(const LockInSettings& s, std::size_t num_frequencies);

struct Frames {
  int frequencies = 0, steps = 0, height = 0, width = 0;
  std::vector<std::vector<double>> offsets;  // [f][q], radians
  std::vector<float> samples;                // (F,Q,H,W)
};

// Correlation samples from one channel's phasors (F,H,W) and steady image (H,W).
Frames correlate(const std::complex<float>* phasors, const float* steady, int num_frequencies, int height, int width,
                 const LockInSettings& s);

}  // namespace tof::sensor
