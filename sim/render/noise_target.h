// Rendering a transient to a noise target (docs/rendering.md, "Noise target"): sample passes are
// added until the binned signal's relative noise, estimated from two independent halves of the
// render, meets the target or a cap stops the run.
//
// The estimator. The render is two halves A and B of n samples per pixel each, with their own
// scrambles (seeds `seed` and half_b_seed(seed)), so they are independent estimates of the same
// histogram; the result is their mean. For a frame window (window_bins consecutive bins) and a
// pixel, with a and b the halves' sums over the window, the mean is v = (a + b) / 2 and
// e = (a - b) / 2 has E[e^2] = Var(v). The frame noise of window j over its lit pixels
// (v > 0, n_j of them) is r_j = sqrt(sum e^2 / n_j) / (sum v / n_j): the RMS error of the
// frame over its mean, what a viewer of that frame sees as speckle. Windows with fewer than
// min_lit_pixels(H W) lit pixels are not counted (they are all but black), nor are the windows
// after the one where the channel's cumulative energy reaches energy_fraction (the dim tail a
// video's time range leaves out, docs/videos.md). The render's noise is the energy-weighted
// `percentile` of r_j over the counted windows: the smallest r such that the windows with
// r_j <= r hold `percentile` % of the counted windows' energy (sum of v), so that the noise is
// measured where the light is.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/render/render.h"

namespace tof::render {

struct NoiseTargetSettings {
  double relative_noise = 0.1;     // the target P (> 0)
  std::string channel;             // empty: inter_reflection when the layout has it, else total
  int window_bins = 1;             // bins per frame window (a video's --bins-per-frame)
  double percentile = 90;          // energy-weighted, of the frame noise over the counted windows, in (0, 100]
  double energy_fraction = 0.999;  // windows counted up to where the channel's energy reaches this share
  int max_spp = 16384;             // cap on the samples per pixel of both halves together
  double max_seconds = 0;          // cap on the render time (0: none); stops before a pass that would pass it
  void validate() const;           // throws std::invalid_argument naming the field
};

// Lit pixels a window needs to be counted: max(16, 1 % of the pixels).
int min_lit_pixels(std::size_t pixels);

// The seed of half B (half A uses the render's seed).
std::uint64_t half_b_seed(std::uint64_t seed);

struct FrameNoise {
  std::vector<double> per_window;  // r_j of every window (NaN where not counted)
  std::vector<int> lit;            // n_j
  std::vector<double> energy;      // sum of v over the window's pixels
  int last_window = -1;            // the last window inside the energy fraction
  int counted = 0;                 // windows with n_j >= min_lit_pixels
  double noise = 0;                // the energy-weighted percentile of r_j over the counted windows; NaN when none
};

// Channel `channel` of `t` summed over windows of `window_bins` bins: a one-channel histogram
// whose bin j is window j (bins [j K, (j + 1) K)), entries only where the channel's bins have one.
SparseTransient window_sums(const SparseTransient& t, int channel, int window_bins);

// The frame noise of channel `channel` from the halves' histograms (same layout). Pure.
FrameNoise frame_noise(const SparseTransient& a, const SparseTransient& b, int channel, int window_bins,
                       double percentile, double energy_fraction = 1.0);

struct NoisePass {
  int spp = 0;         // samples per pixel of both halves after this pass
  double noise = 0;    // the estimate after it (NaN: no window counted)
  int counted = 0;     // windows counted
  double seconds = 0;  // wall time of the pass
};

struct NoiseTargetReport {
  bool reached = false;
  double noise = 0;  // the final estimate
  int spp = 0;       // the final samples per pixel (both halves)
  std::string channel;
  std::string stop;  // "target", "max_spp", "max_seconds" or "no light" (no window counted)
  std::vector<NoisePass> passes;
};

// One line for the terminal and meta.json's warnings: "noise target 0.1 of inter_reflection
// (1-bin windows) reached: 0.093 at 1024 spp", or "... not reached: 0.21 at 16384 spp (max_spp)".
std::string noise_target_summary(const NoiseTargetSettings& target, const NoiseTargetReport& report);

// Called after each pass (progress lines); may be empty.
using NoisePassFn = std::function<void(const NoisePass&, const NoiseTargetSettings&)>;

// Renders with settings.transient enabled in passes: the first renders settings.spp samples per
// pixel (split over the halves, rounded up to even), each next one continues both halves'
// sequences (settings.first_sample) up to the total the N^-1/2 law predicts for the target
// (times 1.1, at least +50 %, at most 4x), until the noise meets the target or a cap. The
// histogram axis is the first pass's (as a render at settings.spp would choose it). Phasors,
// steady image and histogram are the sample-weighted means of all passes of both halves (only
// the noise channel's window sums are kept per half); ground truth and
// warnings are the first pass's; stats are summed. Deterministic for a seed whatever the thread
// count, unless max_seconds stops it (the report says so). Throws as render() does, and
// std::invalid_argument for bad target settings or a channel the layout lacks.
RenderResult render_to_noise_target(const scene::Scene& scene, const scene::Camera& camera,
                                    const scene::Emitter& emitter, const RenderSettings& settings,
                                    const NoiseTargetSettings& target, NoiseTargetReport& report,
                                    const ProgressFn& progress = {}, const NoisePassFn& on_pass = {});

}  // namespace tof::render
