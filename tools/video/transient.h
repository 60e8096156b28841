// The transient of a `tof render --transient` folder, its exact integration over path-length
// windows, and the choice of the time range a video or streak shows (docs/videos.md).
// Time is optical path length L over c (docs/conventions.md).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace tof::video {

// transient.npy (C, H, W, T) and its time axis from meta.json. Bin t holds the radiance
// (W m^-2 sr^-1, docs/formats.md) of the paths with start + t w <= L < start + (t + 1) w.
struct TransientVolume {
  std::string dir;
  std::vector<std::string> channels;
  std::size_t H = 0, W = 0, T = 0;
  double start_m = 0, bin_width_m = 0;
  std::vector<float> data;         // (C, H, W, T)
  std::vector<float> distance_gt;  // (H, W) camera centre to visible surface, m; 0 = miss
  const float* pixel(std::size_t c, std::size_t y, std::size_t x) const { return &data[((c * H + y) * W + x) * T]; }
  int channel_index(const std::string& name) const;  // -1 when absent
};

// Reads DIR/meta.json, DIR/transient.npy (or the sparse rows of --transient-format sparse,
// expanded) and DIR/distance_gt.npy. Throws std::runtime_error (or json::JsonError) naming the
// file and what was expected, e.g. a render without --transient.
TransientVolume read_transient(const std::string& dir);

// The channel indices of `names`; empty `names`: total, then direct, inter_reflection,
// subsurface, fluorescence, whichever the render has and holds any light (the ones left out for
// holding none are appended to `dark`, when given). Throws std::invalid_argument naming a
// missing channel and the render's channels.
std::vector<int> resolve_channels(const TransientVolume& vol, std::vector<std::string>& names,
                                  std::vector<std::string>* dark = nullptr);

// Integral over [a, b) of the piecewise-constant path-length density whose bin t holds h[t]
// (the weight of start + t w <= L < start + (t + 1) w): exact fractional bin overlap.
double integrate(const float* h, std::size_t T, double start, double w, double a, double b);

// The weight of channel c at pixel (y, x) over path lengths [L0, L1), or with `unwarp` over
// unwarped path lengths L - d (d = distance_gt of the pixel; 0 for pixels without a surface).
double window_value(const TransientVolume& vol, int c, std::size_t y, std::size_t x, double L0, double L1, bool unwarp);

// The stored bins a video or streak shows (docs/videos.md, "Time range").
struct TimeRange {
  std::size_t first_bin = 0, end_bin = 0;  // bins [first_bin, end_bin)
  double energy_kept = 1;                  // share of the first channel's energy in those bins
  bool any_light = false;                  // false: no light at all, the whole axis is shown
  double d_min = 0, d_max = 0;             // with unwarp: the range of the pixels' distances, m
  // The range's (unwarped) path lengths [start, start + span), m. Without unwarp: the bins
  // [first_bin, end_bin). With unwarp the range is chosen the same way on the unwarped path
  // lengths L - d of each pixel (first_bin, end_bin stay the camera axis' bins holding the light).
  double start = 0, span = 0;
  double start_m(const TransientVolume& vol) const;
  double span_m(const TransientVolume& vol) const;
};

// Chooses the range over rows [row0, row1) of the image and the given channels: without `crop`
// the whole axis; otherwise from the first bin holding light in any of the channels to the
// first bin at which the cumulative energy (sum over the rows' pixels) of channels[0] reaches
// `energy_fraction` of its total; energy_fraction = 1 keeps every bin holding light in any
// channel. With `unwarp` the same rule runs on the unwarped path lengths L - d of the rows'
// pixels with a surface (d_min / d_max their distances), so the range starts with the first
// light to reach a surface, not d_max - d_min earlier.
TimeRange choose_time_range(const TransientVolume& vol, const std::vector<int>& channels, std::size_t row0,
                            std::size_t row1, bool crop, double energy_fraction, bool unwarp);

// "t = 4.217 ns   L = 1.264 m" for path length L (m), with as many decimals as resolve steps
// of `step_m`; " (unwarped)" appended when `unwarped`.
std::string time_stamp(double L_m, double step_m, bool unwarped);

// Decimals that resolve `step` (>= 3): max(3, ceil(-log10(step)) + 1), at most 6.
int decimals_for(double step);

// "33.4 ps" (three significant digits; ns from 1000 ps on).
std::string duration_label(double seconds);

}  // namespace tof::video
