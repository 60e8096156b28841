// The conventions shared by the simulator and the solvers, and nothing else.
// See docs/conventions.md. Both sides include this header; neither includes the other.
#pragma once

#include <numbers>

namespace tof {

// Speed of light in vacuum, m/s (exact, SI). Never 3e8: that biases depth by +0.069 %.
inline constexpr double kSpeedOfLight = 299792458.0;
inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

// A return with optical path length L (metres) has time of flight tau = L / c and
// range L / 2. Its phasor at modulation frequency f is exp(-j 2 pi f tau): the
// measurement phasor M(f) = kappa H(f) has phase -2 pi f tau (docs/conventions.md).
inline constexpr double path_length_to_delay(double L) { return L / kSpeedOfLight; }
inline constexpr double delay_to_path_length(double tau) { return tau * kSpeedOfLight; }
inline constexpr double range_to_delay(double r) { return 2.0 * r / kSpeedOfLight; }
inline constexpr double delay_to_range(double tau) { return 0.5 * tau * kSpeedOfLight; }

// Unambiguous range c / (2 f) of a single modulation frequency f (Hz), metres.
inline constexpr double unambiguous_range(double f) { return kSpeedOfLight / (2.0 * f); }

}  // namespace tof
