// render_to_noise_target (noise_target.h): passes of two independent halves until the frame
// noise meets the target.
#include "sim/render/noise_target.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "sim/render/embree_scene.h"
#include "sim/render/render_detail.h"
#include "sim/render/rng.h"

namespace tof::render {

namespace {

// Growth of the sample count from one pass to the next: the N^-1/2 prediction times
// kPredictMargin, clamped to [kMinGrowth, kMaxGrowth] times the count so far.
constexpr double kPredictMargin = 1.1;
constexpr double kMinGrowth = 1.5;
constexpr double kMaxGrowth = 4.0;

// acc := (n_acc acc + n_add add) / (n_acc + n_add) for every accumulated array; stats summed
// (the out-of-range weight, a per-sample mean, weighted like the arrays).
void accumulate(RenderResult& acc, double n_acc, RenderResult&& add, double n_add) {
  if (n_acc == 0) {
    acc = std::move(add);
    return;
  }
  const double wa = n_acc / (n_acc + n_add), wb = n_add / (n_acc + n_add);
  for (std::size_t i = 0; i < acc.phasors.size(); ++i) {
    const std::complex<double> v =
        wa * std::complex<double>(acc.phasors[i]) + wb * std::complex<double>(add.phasors[i]);
    acc.phasors[i] = std::complex<float>(v);
  }
  for (std::size_t i = 0; i < acc.steady.size(); ++i)
    acc.steady[i] = static_cast<float>(wa * acc.steady[i] + wb * add.steady[i]);
  acc.transient = SparseTransient::weighted_sum(acc.transient, wa, add.transient, wb);
  RenderStats& s = acc.stats;
  const RenderStats& t = add.stats;
  s.camera_rays += t.camera_rays;
  s.shadow_rays += t.shadow_rays;
  s.extension_rays += t.extension_rays;
  s.samples += t.samples;
  s.specular_events += t.specular_events;
  s.sheet_shadow_hits += t.sheet_shadow_hits;
  s.medium_events += t.medium_events;
  s.fluorescence_events += t.fluorescence_events;
  s.transient_out_of_range += t.transient_out_of_range;
  s.transient_out_of_range_weight = wa * s.transient_out_of_range_weight + wb * t.transient_out_of_range_weight;
  s.seconds += t.seconds;
}

int pick_channel(const RenderSettings& s, const std::string& name, std::string& chosen) {
  const std::vector<std::string> names = channel_names(s);
  chosen = name.empty() ? "inter_reflection" : name;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == chosen) return static_cast<int>(i);
  if (name.empty()) {
    chosen = names[0];
    return 0;
  }
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("noise target channel \"" + name + "\" is not in the render's layout (" + list + ")");
}

}  // namespace

void NoiseTargetSettings::validate() const {
  if (!(relative_noise > 0 && relative_noise < 10))
    throw std::invalid_argument("noise target: relative_noise must be in (0, 10), got " + str(relative_noise));
  if (window_bins < 1) throw std::invalid_argument("noise target: window_bins must be >= 1, got " + str(window_bins));
  if (!(percentile > 0 && percentile <= 100))
    throw std::invalid_argument("noise target: percentile must be in (0, 100], got " + str(percentile));
  if (max_spp < 2 || max_spp > kMaxSpp)
    throw std::invalid_argument("noise target: max_spp must be in [2, " + str(kMaxSpp) + "], got " + str(max_spp));
  if (!(energy_fraction > 0 && energy_fraction <= 1))
    throw std::invalid_argument("noise target: energy_fraction must be in (0, 1], got " + str(energy_fraction));
  if (!(max_seconds >= 0))
    throw std::invalid_argument("noise target: max_seconds must be >= 0, got " + str(max_seconds));
}

SparseTransient window_sums(const SparseTransient& t, int channel, int window_bins) {
  SparseTransient w;
  w.channels = 1;
  w.pixels = t.pixels;
  w.bins = (t.bins + window_bins - 1) / window_bins;
  if (t.empty()) return w;
  const std::size_t C = static_cast<std::size_t>(t.channels);
  const auto K = static_cast<std::uint32_t>(window_bins);
  w.offsets.assign(t.pixels + 1, 0);
  for (std::size_t p = 0; p < t.pixels; ++p) {
    double sum = 0;
    bool open = false;
    std::uint32_t win = 0;
    for (std::uint64_t i = t.begin(p); i < t.end(p); ++i) {
      if (open && t.bin[i] / K != win) {
        w.bin.push_back(win);
        w.values.push_back(static_cast<float>(sum));
        sum = 0;
      }
      win = t.bin[i] / K;
      open = true;
      sum += t.values[i * C + static_cast<std::size_t>(channel)];
    }
    if (open) {
      w.bin.push_back(win);
      w.values.push_back(static_cast<float>(sum));
    }
    w.offsets[p + 1] = w.bin.size();
  }
  return w;
}

int min_lit_pixels(std::size_t pixels) {
  return std::max(16, static_cast<int>(std::ceil(0.01 * static_cast<double>(pixels))));
}

std::uint64_t half_b_seed(std::uint64_t seed) { return mix64(seed ^ 0x68616c662d62ull); }  // "half-b"

FrameNoise frame_noise(const SparseTransient& a, const SparseTransient& b, int channel, int window_bins,
                       double percentile, double energy_fraction) {
  if (a.channels != b.channels || a.pixels != b.pixels || a.bins != b.bins)
    throw std::invalid_argument("frame_noise: the halves' histograms differ in layout");
  if (channel < 0 || channel >= a.channels) throw std::invalid_argument("frame_noise: no channel " + str(channel));
  if (window_bins < 1) throw std::invalid_argument("frame_noise: window_bins must be >= 1");
  FrameNoise out;
  const std::size_t nw = (static_cast<std::size_t>(a.bins) + window_bins - 1) / window_bins;
  std::vector<double> sum_v(nw, 0.0), sum_e2(nw, 0.0);
  out.lit.assign(nw, 0);
  const std::size_t C = static_cast<std::size_t>(a.channels);
  const auto wb = static_cast<std::uint32_t>(window_bins);
  for (std::size_t p = 0; p < a.pixels && !a.empty() && !b.empty(); ++p) {
    std::size_t w = 0;
    double sa = 0, sb = 0;
    bool open = false;
    auto flush = [&] {
      const double v = 0.5 * (sa + sb), e = 0.5 * (sa - sb);
      if (v > 0) {
        ++out.lit[w];
        sum_v[w] += v;
        sum_e2[w] += e * e;
      }
      sa = sb = 0;
    };
    const auto c = static_cast<std::size_t>(channel);
    SparseTransient::for_union(a, b, p, [&](std::uint64_t i, std::uint64_t k, bool take_a, bool take_b) {
      const std::size_t win = (take_a ? a.bin[i] : b.bin[k]) / wb;
      if (open && win != w) flush();
      w = win;
      open = true;
      if (take_a) sa += a.values[i * C + c];
      if (take_b) sb += b.values[k * C + c];
    });
    if (open) flush();
  }
  const int need = min_lit_pixels(a.pixels);
  out.per_window.assign(nw, std::numeric_limits<double>::quiet_NaN());
  out.energy = sum_v;
  // The windows up to where the channel's cumulative energy reaches energy_fraction.
  double total = 0;
  for (double e : sum_v) total += e;
  out.last_window = -1;
  for (double cum = 0; out.last_window + 1 < static_cast<int>(nw) && (total == 0 || cum < energy_fraction * total);)
    cum += sum_v[static_cast<std::size_t>(++out.last_window)];
  // (r_j, energy_j) of the counted windows; the noise is the energy-weighted percentile.
  std::vector<std::pair<double, double>> counted;
  double counted_energy = 0;
  for (std::size_t j = 0; static_cast<int>(j) <= out.last_window; ++j)
    if (out.lit[j] >= need && sum_v[j] > 0) {
      out.per_window[j] = std::sqrt(out.lit[j] * sum_e2[j]) / sum_v[j];
      counted.emplace_back(out.per_window[j], sum_v[j]);
      counted_energy += sum_v[j];
    }
  out.counted = static_cast<int>(counted.size());
  out.noise = std::numeric_limits<double>::quiet_NaN();
  std::sort(counted.begin(), counted.end());
  double cum = 0;
  for (const auto& [r, e] : counted) {
    cum += e;
    out.noise = r;
    if (cum >= percentile / 100.0 * counted_energy) break;
  }
  return out;
}

std::string noise_target_summary(const NoiseTargetSettings& t, const NoiseTargetReport& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "noise target %.3g of %s (%d-bin windows, %g th percentile) %s: %.3g at %d spp%s%s%s",
                t.relative_noise, r.channel.c_str(), t.window_bins, t.percentile, r.reached ? "reached" : "not reached",
                r.noise, r.spp, r.reached ? "" : " (stopped by ", r.reached ? "" : r.stop.c_str(),
                r.reached ? "" : ")");
  return buf;
}

RenderResult render_to_noise_target(const scene::Scene& scene, const scene::Camera& camera,
                                    const scene::Emitter& emitter, const RenderSettings& settings,
                                    const NoiseTargetSettings& target, NoiseTargetReport& report,
                                    const ProgressFn& progress, const NoisePassFn& on_pass) {
  target.validate();
  RenderSettings s = settings;
  s.transient.enabled = true;
  s.first_sample = 0;
  validate(s);
  if (s.spp > target.max_spp)
    throw std::invalid_argument("noise target: max_spp (" + str(target.max_spp) + ") is below the first pass's spp (" +
                                str(s.spp) + ")");
  report = NoiseTargetReport{};
  const int channel = pick_channel(s, target.channel, report.channel);
  const EmbreeScene embree(scene);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  // The mean of all samples of both halves, and per half only the window sums of the noise
  // channel: the halves' full histograms are never held.
  RenderResult M;
  SparseTransient WA, WB;
  int half = 0;                            // samples per pixel of each half so far
  int add = std::max(1, (s.spp + 1) / 2);  // samples per half of the next pass
  for (;;) {
    const double pass_start = elapsed();
    RenderSettings sa = s;
    sa.spp = add;
    sa.first_sample = half;
    RenderResult ra = render_with(scene, embree, camera, emitter, sa, progress);
    if (half == 0) {
      // Every later pass and half bins onto the first pass's axis.
      s.transient.start_m = ra.axis.start_m;
      s.transient.bin_width_m = ra.axis.bin_width_m;
      s.transient.bins = ra.axis.bins;
      sa.transient = s.transient;
    }
    // Window sums of a half: the mean over its samples so far, like the arrays.
    const double w_old = static_cast<double>(half) / (half + add);
    auto merge = [&](SparseTransient& acc, const SparseTransient& t) {
      SparseTransient w = window_sums(t, channel, target.window_bins);
      acc = half == 0 ? std::move(w) : SparseTransient::weighted_sum(acc, w_old, w, 1 - w_old);
    };
    merge(WA, ra.transient);
    accumulate(M, 2.0 * half, std::move(ra), add);  // before half B renders: one pass result held at a time
    RenderSettings sb = sa;
    sb.seed = half_b_seed(s.seed);
    RenderResult rb = render_with(scene, embree, camera, emitter, sb, progress);
    merge(WB, rb.transient);
    accumulate(M, 2.0 * half + add, std::move(rb), add);
    half += add;

    const FrameNoise fn = frame_noise(WA, WB, 0, 1, target.percentile, target.energy_fraction);
    NoisePass pass;
    pass.spp = 2 * half;
    pass.noise = fn.noise;
    pass.counted = fn.counted;
    pass.seconds = elapsed() - pass_start;
    report.passes.push_back(pass);
    if (on_pass) on_pass(pass, target);
    report.noise = fn.noise;
    report.spp = 2 * half;
    if (fn.counted == 0) {
      report.stop = "no light";
      break;
    }
    if (fn.noise <= target.relative_noise) {
      report.reached = true;
      report.stop = "target";
      break;
    }
    const double total = 2.0 * half;
    const double predicted = total * (fn.noise / target.relative_noise) * (fn.noise / target.relative_noise);
    double next = std::clamp(std::ceil(predicted * kPredictMargin), std::ceil(kMinGrowth * total), kMaxGrowth * total);
    next = std::min(next, static_cast<double>(target.max_spp));
    const int next_half = static_cast<int>(next) / 2;
    if (next_half <= half) {
      report.stop = "max_spp";
      break;
    }
    // The next pass's time from this one's per-sample time.
    if (target.max_seconds > 0 && elapsed() + pass.seconds * (next_half - half) / add > target.max_seconds) {
      report.stop = "max_seconds";
      break;
    }
    add = next_half - half;
  }
  M.stats.seconds = elapsed();
  return M;
}

}  // namespace tof::render
