// Multi-frequency phase unwrapping for one-return pixels (docs/solvers.md,
// "Phase unwrapping").
//
// Input per pixel and frequency f_i: the phase phi_i in [0, 2 pi) of M(f_i) in the docs/conventions.md
// convention (M = A exp(-j phi), so range r = c phi / (4 pi f) mod c / (2 f)) and its amplitude
// a_i. With f_i = k_i f0 (k_i integers, f0 the greatest common divisor of the list to 1e-9
// relative), u = r / R0, R0 = c / (2 f0) the combined unambiguous range, and p_i = phi_i / 2 pi:
//   k_i u = p_i + n_i + e_i,   n_i integer wrap counts, e_i phase noise (cycles),
// var(e_i) ~ 1 / a_i^2 (shot/read noise on the phasor: sigma_phi = sigma / a).
//
// Lattice (default): maximum-likelihood Chinese-remainder search over the wrap counts,
//   min_{n, u in [0, u_max]} sum_i w_i (k_i u - p_i - n_i)^2,   w_i = a_i^2,
// exactly, by sweeping u over the sum_i k_i u_max segments on which the nearest-integer wrap
// counts n_i = round(k_i u - p_i) are constant (the wrapped-phase cost is the minimum of these
// quadratics, so its global minimum is the best segment minimum); per segment the fused range is
// the inverse-variance estimate u = sum w_i k_i (p_i + n_i) / sum w_i k_i^2. Confidence =
// (d2 - d1) / (d2 + d1), d1 <= d2 the weighted residual norms of the best and second-best wrap
// vectors (1: noise-free; 0: a tie, so the wrap decision is a guess); KUncertain below 1/3
// (i.e. d1 > d2 / 2). Any frequency list (F >= 1).
//
// Freenect2: libfreenect2's Kinect v2 scheme (cpu_depth_packet_processor, processPixelStage2),
// reimplemented for frequencies in the ratio 2 : 10 : 15 (16 / 80 / 120 MHz, any order): t
// values 3 p80, 15 p16, 2 p120 are unwrapped in two stages (80 MHz against 16 MHz modulo 3,
// then a parity test against 120 MHz adding 15), the three unwrapped phases are averaged
// unweighted (u = (15 u120 + 10 u80 + 2 u16) / 27 in their cycles), and the pixel is accepted
// when the distance of the unwrapped phase vector from the line (10, 2, 15) t is below
// libfreenect2's amplitude-dependent threshold clamp(a_max^-0.5330578 2^(0.7694894 log2(10)),
// 0.3490659, 0.6108653) rad (amplitudes in libfreenect2's IR units); otherwise KUncertain.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "tof/solvers/types.h"

namespace tof::solvers {

enum class UnwrapMethod : std::uint8_t { Lattice, Freenect2 };
std::string_view unwrap_method_name(UnwrapMethod m);  // "lattice", "freenect2"
std::optional<UnwrapMethod> parse_unwrap_method(std::string_view name);

struct UnwrapSettings {
  UnwrapMethod method = UnwrapMethod::Lattice;
  double max_range_m = 0;    // 0 = the frequencies' combined unambiguous range
  double min_amplitude = 0;  // below (on every frequency): Status::BelowNoiseFloor
  int threads = 0;           // 0 = TBB default; result bit-identical for any count
  void validate() const;     // throws std::invalid_argument naming the field
};

struct UnwrapFrame {
  std::vector<float> range_m;      // P pixels, 0 where status != Ok/KUncertain
  std::vector<float> confidence;   // P, in [0, 1]
  std::vector<Status> status;      // P
  double unambiguous_range_m = 0;  // the range the frequency set reaches
};

// phase: F x P frequency-major (phase of M(f) in [0, 2pi), docs/conventions.md convention, i.e.
// range = c phi / (4 pi f) mod c/(2f)); amplitude: F x P.
// Per pixel: a non-finite phase or amplitude, or a negative amplitude -> InvalidInput; every
// amplitude zero or below min_amplitude -> BelowNoiseFloor (frequencies below it on their own
// get weight 0 in the lattice method; libfreenect2 rejects the pixel: KUncertain). Phases
// outside [0, 2 pi) are wrapped.
// Throws std::invalid_argument (naming the argument) for invalid settings, an empty, non-finite
// or non-positive frequency list, frequencies without a common divisor giving at most 200000
// lattice segments up to max_range_m, max_range_m above the unambiguous range, array sizes
// other than F x pixels, or (freenect2) frequencies not in the ratio 2 : 10 : 15.
UnwrapFrame unwrap_frame(std::span<const double> frequencies_hz, std::span<const float> phase,
                         std::span<const float> amplitude, std::size_t pixels, const UnwrapSettings& s);

}  // namespace tof::solvers
