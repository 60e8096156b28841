#include "tof/solvers/snr.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tof::solvers {

std::vector<float> signal_to_noise(const tof::Measurement& m) {
  const std::size_t P = static_cast<std::size_t>(m.H) * m.W, S = m.S;
  if (m.noise_sigma_map.size() != P) return {};
  std::vector<float> snr(P, 0.0f);
  for (std::size_t p = 0; p < P; ++p) {
    const double sigma = m.noise_sigma_map[p];
    if (!(sigma > 0)) return {};
    double v = 0;
    if (m.kind == tof::MeasurementKind::Phasor) {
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

}  // namespace tof::solvers
