// Settings validation, the default histogram axis and the camera-mounted emitter
// (render.h; rules in docs/rendering.md).
#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "sim/render/path_classes.h"
#include "sim/render/render.h"
#include "sim/render/render_detail.h"
#include "tof/conventions.h"

namespace tof::render {

namespace {

// Base bin width of the default axis in time: 10 ps of path length (~3 mm), finer than any
// modulation period the sensor model resolves.
constexpr double kBaseBinSeconds = 10e-12;
// Floor of the bin width of an explicit bin count over a (near) empty span.
constexpr double kMinExplicitBinWidthM = 1e-9;
// Pilot of the default axis (docs/rendering.md, "Time histogram"): about this many pixels,
// spp / kPilotSppDivisor samples each; the axis ends kPilotSpanMargin of the span and
// kPilotMarginBins base bins beyond the pilot's energy quantile.
constexpr double kPilotPixels = 4096.0;
constexpr int kPilotSppDivisor = 4;
constexpr double kPilotSpanMargin = 0.05;
constexpr double kPilotMarginBins = 2.0;

double point_box_distance(const glm::dvec3& p, const scene::Bounds& b) {
  const glm::dvec3 d = glm::max(glm::max(b.lo - p, p - b.hi), glm::dvec3(0.0));
  return glm::length(d);
}

double point_box_farthest(const glm::dvec3& p, const scene::Bounds& b) {
  const glm::dvec3 d = glm::max(glm::abs(p - b.lo), glm::abs(p - b.hi));
  return glm::length(d);
}

}  // namespace

void validate(const RenderSettings& s) {
  if (s.width <= 0) bad("width must be > 0, got " + str(s.width));
  if (s.height <= 0) bad("height must be > 0, got " + str(s.height));
  if (s.spp <= 0 || s.spp > kMaxSpp) bad("spp must be in [1, " + str(kMaxSpp) + "], got " + str(s.spp));
  if (s.first_sample < 0 || s.first_sample > kMaxSpp - s.spp)
    bad("first_sample must be in [0, " + str(kMaxSpp) + " - spp], got " + str(s.first_sample));
  if (s.threads < 0) bad("threads must be >= 0 (0 = all), got " + str(s.threads));
  if (s.max_bounces < 1) bad("max_bounces must be >= 1, got " + str(s.max_bounces));
  if (s.rr_start < 1) bad("rr_start must be >= 1, got " + str(s.rr_start));
  if (s.tile_size <= 0 || s.tile_size > kMaxTileSize)
    bad("tile_size must be in [1, " + str(kMaxTileSize) + "], got " + str(s.tile_size));
  if (s.max_returns > 255) bad("max_returns must be <= 255, got " + str(s.max_returns));
  if (s.bounce_classes.empty() || s.bounce_classes.size() > 16)
    bad("bounce_classes must have 1 to 16 entries, got " + str(s.bounce_classes.size()));
  if (s.bounce_classes[0] != 2)
    bad("bounce_classes[0] must be 2 (the classes split all inter-reflections), got " + str(s.bounce_classes[0]));
  for (std::size_t i = 1; i < s.bounce_classes.size(); ++i)
    if (s.bounce_classes[i] <= s.bounce_classes[i - 1])
      bad("bounce_classes must be strictly ascending, got bounce_classes[" + str(i) +
          "] = " + str(s.bounce_classes[i]) + " after " + str(s.bounce_classes[i - 1]));
  if (s.return_depth < 0 || s.return_depth > 16) bad("return_depth must be in [0, 16], got " + str(s.return_depth));
  for (std::size_t i = 0; i < s.frequencies_hz.size(); ++i) {
    const double f = s.frequencies_hz[i];
    if (!(f > 0) || !(f <= kMaxFrequencyHz))
      bad("frequencies_hz[" + str(i) + "] must be in (0, " + str(kMaxFrequencyHz) + "] Hz, got " + str(f));
  }
  const TransientSettings& t = s.transient;
  if (std::isnan(t.start_m) || std::isinf(t.start_m))
    bad("transient.start_m must be finite (or < 0 for the default), got " + str(t.start_m));
  if (std::isnan(t.bin_width_m) || std::isinf(t.bin_width_m))
    bad("transient.bin_width_m must be finite (or <= 0 for the default), got " + str(t.bin_width_m));
  if (t.bin_width_m > 0 && t.bin_width_m < kMinBinWidthM)
    bad("transient.bin_width_m must be >= " + str(kMinBinWidthM) + " m (or <= 0 for the default), got " +
        str(t.bin_width_m));
  if (t.bins > kMaxBins) bad("transient.bins must be <= " + str(kMaxBins) + ", got " + str(t.bins));
}

TransientAxis transient_axis(const scene::Bounds& b, const glm::dvec3& cam, const glm::dvec3& em,
                             const RenderSettings& s, double delay_tail_m) {
  const TransientSettings& t = s.transient;
  const double lmin = point_box_distance(cam, b) + point_box_distance(em, b);
  const glm::dvec3 diag = b.hi - b.lo;
  const double lmax = point_box_farthest(cam, b) + point_box_farthest(em, b) + (s.max_bounces - 1) * glm::length(diag) +
                      std::max(delay_tail_m, 0.0);
  TransientAxis a;
  a.start_m = t.start_m >= 0 ? t.start_m : lmin;
  const double span = std::max(lmax - a.start_m, 0.0);
  if (t.bin_width_m > 0) {
    a.bin_width_m = t.bin_width_m;
  } else {
    const double base = kSpeedOfLight * kBaseBinSeconds;  // 10 ps of path length, ~3 mm
    const int nb = t.bins > 0 ? t.bins : kMaxDefaultBins;
    a.bin_width_m = std::max(base, span / nb);
    if (t.bins > 0) a.bin_width_m = std::max(span / nb, kMinExplicitBinWidthM);
  }
  if (t.bins > 0) {
    a.bins = t.bins;
  } else {
    // In double first: span / width can exceed int (a tiny --bin-width over a large scene).
    const double need = std::ceil(span / a.bin_width_m) + 1;
    if (!(need <= kMaxBins))
      bad("transient axis: a bin width of " + str(a.bin_width_m) + " m over the scene's " + str(span) +
          " m of path lengths needs " + str(need) + " bins, more than " + str(kMaxBins) +
          "; give a wider bin width or an explicit bin count");
    a.bins = std::max(1, static_cast<int>(need - 1));
    // Guard against a float rounding pushing the farthest path into bin `bins`.
    if (a.start_m + a.bins * a.bin_width_m <= lmax) ++a.bins;
  }
  return a;
}

TransientAxis pilot_transient_axis(const TransientAxis& geometric, std::vector<PathSample> samples, double fraction) {
  double total = 0;
  for (const PathSample& p : samples) total += p.w;
  if (samples.empty() || !(total > 0) || !std::isfinite(total)) return geometric;
  std::sort(samples.begin(), samples.end());
  double acc = 0, lq = samples.back().L;
  for (const PathSample& p : samples) {
    acc += p.w;
    if (acc >= fraction * total) {
      lq = p.L;
      break;
    }
  }
  const double base = kSpeedOfLight * kBaseBinSeconds;  // as transient_axis
  const double geo_end = geometric.start_m + geometric.bins * geometric.bin_width_m;
  const double start = geometric.start_m;
  const double end =
      std::min(geo_end, std::max(lq, start) + kPilotSpanMargin * std::max(lq - start, 0.0) + kPilotMarginBins * base);
  TransientAxis a;
  a.start_m = start;
  a.bin_width_m = std::max(base, (end - start) / kMaxDefaultBins);
  a.bins = std::max(1, static_cast<int>(std::ceil((end - start) / a.bin_width_m)));
  return a;
}

TransientAxis pilot_default_axis(const TransientAxis& geometric, const RenderSettings& s, const PilotTraceFn& trace) {
  const int W = s.width, H = s.height;
  const int step = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(W) * H / kPilotPixels))));
  const int nx = (W + step - 1) / step, ny = (H + step - 1) / step;
  const int spp = std::max(1, s.spp / kPilotSppDivisor);
  const std::uint64_t seed = mix64(s.seed ^ 0x70696c6f74ull);  // "pilot": streams disjoint from the render's
  std::vector<std::vector<PathSample>> per(static_cast<std::size_t>(nx) * ny);
  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(0, nx * ny, [&](int i) {
      const int x = (i % nx) * step, y = (i / nx) * step;
      const std::uint64_t pix = static_cast<std::uint64_t>(y) * W + x;
      PathLengthSink sink;
      Sampler sampler(seed);
      for (int n = 0; n < spp; ++n) {
        sampler.start_pixel_sample(pix, static_cast<std::uint64_t>(n));
        const glm::dvec2 u = sampler.get_pixel_2d();
        trace(x + u.x, y + u.y, sampler, sink);
      }
      per[static_cast<std::size_t>(i)] = std::move(sink.samples);
    });
  });
  std::vector<PathSample> all;
  for (auto& v : per) all.insert(all.end(), v.begin(), v.end());
  return pilot_transient_axis(geometric, std::move(all));
}

scene::Emitter make_camera_emitter(const scene::Camera& camera, const CameraEmitterSettings& s) {
  scene::Emitter e;
  e.type = scene::Emitter::Type::Spot;
  e.position = glm::dvec3(camera.camera_to_world * glm::dvec4(s.baseline_m, 1.0));
  e.direction = glm::normalize(glm::dmat3(camera.camera_to_world) * glm::dvec3(0, 0, -1));
  e.intensity = s.intensity_w_sr;
  e.profile = s.profile;
  e.inner_cone = 0.0;
  e.outer_cone = s.cone_half_angle;
  e.exponent = s.exponent;
  e.loc = {"camera emitter", ""};
  return e;
}

}  // namespace tof::render
