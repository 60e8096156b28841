#include "sim/sensor/lockin.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace tof::sensor {

void validate(const LockInSettings& s, std::size_t num_frequencies) {
  if (s.phase_steps < 3 || s.phase_steps > kMaxPhaseSteps)
    throw std::invalid_argument("phase_steps: expected an integer in [3, " + std::to_string(kMaxPhaseSteps) +
                                "], got " + std::to_string(s.phase_steps));
  if (s.phase_offsets.empty()) return;
  if (s.phase_offsets.size() != num_frequencies)
    throw std::invalid_argument("phase_offsets: expected one list per frequency (" + std::to_string(num_frequencies) +
                                "), got " + std::to_string(s.phase_offsets.size()));
  for (std::size_t f = 0; f < s.phase_offsets.size(); ++f) {
    const auto& o = s.phase_offsets[f];
    if (o.size() != static_cast<std::size_t>(s.phase_steps))
      throw std::invalid_argument("phase_offsets/" + std::to_string(f) + ": expected " + std::to_string(s.phase_steps) +
                                  " offsets, got " + std::to_string(o.size()));
    for (double v : o)
      if (!std::isfinite(v)) throw std::invalid_argument("phase_offsets/" + std::to_string(f) + ": non-finite offset");
  }
}

std::vector<std::vector<double>> resolved_offsets(const LockInSettings& s, std::size_t num_frequencies) {
  validate(s, num_frequencies);
  if (!s.phase_offsets.empty()) return s.phase_offsets;
  std::vector<double> even(s.phase_steps);
  for (int q = 0; q < s.phase_steps; ++q) even[q] = 2.0 * 3.14159265358979323846 * q / s.phase_steps;
  return std::vector<std::vector<double>>(num_frequencies, even);
}

Frames correlate(const std::complex<float>* phasors, const float* steady, int num_frequencies, int height, int width,
                 const LockInSettings& s) {
  Frames out;
  out.frequencies = num_frequencies;
  out.steps = s.phase_steps;
  out.height = height;
  out.width = width;
  out.offsets = resolved_offsets(s, num_frequencies);
  const std::size_t npix = static_cast<std::size_t>(height) * width;
  out.samples.resize(static_cast<std::size_t>(num_frequencies) * s.phase_steps * npix);
  for (int f = 0; f < num_frequencies; ++f) {
    for (int q = 0; q < s.phase_steps; ++q) {
      const std::complex<double> rot = std::polar(1.0, out.offsets[f][q]);
      float* dst = out.samples.data() + (static_cast<std::size_t>(f) * s.phase_steps + q) * npix;
      const std::complex<float>* m = phasors + static_cast<std::size_t>(f) * npix;
      for (std::size_t i = 0; i < npix; ++i) {
        // c_q = D + Re(H(f) exp(j theta_q)) = D + A cos(theta_q - phi), phi = -arg H.
        const std::complex<double> h(m[i].real(), m[i].imag());
        dst[i] = static_cast<float>(static_cast<double>(steady[i]) + (h * rot).real());
      }
    }
  }
  return out;
}

}  // namespace tof::sensor
