// Module-internal: per-pixel accumulation of contributions into the path-class channels
// (render.h, Channel; docs/rendering.md) and their storage into RenderResult. Not public API.
#pragma once

#include <complex>
#include <cstdint>
#include <functional>
#include <vector>

#include "sim/render/fluorescence.h"
#include "sim/render/render.h"
#include "sim/render/render_detail.h"
#include "sim/render/sampler.h"

namespace tof::render {

// Receives one contribution: weight w, optical path length L (m, without fluorescence delays),
// its path class ch (Direct, Indirect, Specular, Subsurface or Fluorescence) and its number n of
// non-delta scattering events; fl = nullptr when no fluorescent event.
struct ContributionSink {
  virtual void add(Channel ch, int n, double w, double L, const FluorTrace* fl) = 0;
  virtual ~ContributionSink() = default;
};

// Pilot of the default histogram axis (pilot_transient_axis): records every contribution's
// histogram path length (L plus the sampled fluorescence delays, as PixelAccum bins it) and
// weight, in call order.
struct PathLengthSink final : ContributionSink {
  std::vector<PathSample> samples;
  void add(Channel, int, double w, double L, const FluorTrace* fl) override {
    if (w > 0) samples.push_back({fl ? L + fl->delay_m : L, w});
  }
};

// The pilot run of the default histogram axis (docs/rendering.md): traces a regular subgrid of
// at most ~4096 pixels, max(1, spp / 4) samples each, from sample streams disjoint from the
// render's (seed mixed with a pilot tag), into PathLengthSinks, and returns
// pilot_transient_axis(geometric, samples). `trace(x, y, sampler, sink)` traces one camera sample
// through film point (x, y). Runs on s.threads threads; the result does not depend on them.
using PilotTraceFn = std::function<void(double x, double y, const Sampler& sampler, ContributionSink& sink)>;
TransientAxis pilot_default_axis(const TransientAxis& geometric, const RenderSettings& s, const PilotTraceFn& trace);

// The histogram entries of one tile's pixels, in the tile's pixel order: count[i] entries for
// its i-th pixel, each a bin and the C channel values (SparseTransient's layout).
struct TileTransient {
  std::vector<std::uint32_t> count;
  std::vector<std::uint32_t> bin;
  std::vector<float> values;
};

// Accumulator slots: path-class channel c >= 1 is slot c - 1: 0 direct, 1 inter_reflection,
// 2 specular, 3 .. 3 + nb - 1 the bounce classes, 3 + nb subsurface, 4 + nb fluorescence.
// The histogram is a dense scratch row per bin ([T][slots], one per tile, not per pixel) with a
// list of the bins a pixel touched: adding is O(1), and storing and clearing a pixel cost
// O(touched bins), not O(T).
struct PixelAccum final : ContributionSink {
  int nf = 0, nt = 0, nb = 3, nslots = 8;
  std::vector<int> bounce;                 // RenderSettings::bounce_classes
  const std::vector<double>* k = nullptr;  // 2 pi f / c per frequency
  TransientAxis axis;
  std::vector<double> acc;
  std::vector<std::complex<double>> ph;    // [kSlots][F]
  std::vector<double> hist;                // [T][kSlots], zero outside the touched bins
  std::vector<std::uint8_t> touched_mark;  // [T]
  std::vector<std::uint32_t> touched;      // bins with a contribution, in first-touch order
  std::uint64_t out_of_range = 0;
  double out_of_range_w = 0;

  void init(int F, int T, const std::vector<double>* kf, const TransientAxis& ax,
            const std::vector<int>& bounce_classes);
  void reset();
  void add(Channel ch, int n, double w, double L, const FluorTrace* fl) override;
  // Writes pixel `pix` of res.steady / phasors (whichever are allocated) and appends its
  // histogram bins (ascending, those where a channel is non-zero) to `tt` when the histogram is
  // on, divided by spp: total = (((direct + inter_reflection) + specular) + subsurface) +
  // fluorescence in double; legacy layout: direct = direct + specular, inter_reflection =
  // inter_reflection + subsurface + fluorescence.
  void store(RenderResult& res, std::size_t pix, std::size_t npix, double inv_spp, bool classes, TileTransient* tt);
};

}  // namespace tof::render
