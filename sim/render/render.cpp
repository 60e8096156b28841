// render(): the tile loop of the transient path tracer over the integrator (integrator.h),
// the per-pixel ground truth (ground_truth.h) and the result's layout (render.h).
#include "sim/render/render.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "sim/render/embree_scene.h"
#include "sim/render/fluorescence.h"
#include "sim/render/ground_truth.h"
#include "sim/render/integrator.h"
#include "sim/render/path_classes.h"
#include "sim/render/render_detail.h"
#include "sim/render/sampler.h"
#include "tof/conventions.h"

namespace tof::render {

RenderResult render(const scene::Scene& scene, const scene::Camera& camera, const scene::Emitter& emitter,
                    const RenderSettings& s, const ProgressFn& progress) {
  validate(s);
  const EmbreeScene embree(scene);
  return render_with(scene, embree, camera, emitter, s, progress);
}

Intrinsics intrinsics_for(const scene::Camera& camera, int width, int height) {
  Intrinsics k;
  k.fy = 0.5 * height / std::tan(0.5 * camera.yfov);
  k.fx = k.fy;
  k.cx = 0.5 * width;
  k.cy = 0.5 * height;
  return k;
}

namespace {

// The render's entry checks of what the scene's loader does not see: a camera or emitter from
// the command line, a rig or a dataset pose (ranges of scene.h). Throws std::invalid_argument
// naming the camera's or emitter's origin.
void check_viewpoint(const scene::Camera& camera, const scene::Emitter& emitter) {
  auto where = [](const scene::SourceLoc& loc, const char* what) {
    return std::string(what) + (loc.str().empty() ? std::string() : " (" + loc.str() + ")");
  };
  auto in_range = [](const glm::dvec3& p) {
    return std::abs(p.x) <= scene::kMaxCoordinate && std::abs(p.y) <= scene::kMaxCoordinate &&
           std::abs(p.z) <= scene::kMaxCoordinate;
  };
  auto vec = [](const glm::dvec3& p) { return "(" + str(p.x) + ", " + str(p.y) + ", " + str(p.z) + ")"; };
  const std::string range = " is outside the supported range |x|, |y|, |z| <= 1e+07 m (docs/scenes.md)";
  const glm::dvec3 cam(camera.camera_to_world[3]);
  if (!in_range(cam)) throw std::invalid_argument(where(camera.loc, "camera") + ": position " + vec(cam) + range);
  if (!(camera.yfov >= scene::kMinYfov && camera.yfov <= scene::kMaxYfov))
    throw std::invalid_argument(where(camera.loc, "camera") + ": yfov must be in [1e-05, pi - 1e-05] rad, got " +
                                str(camera.yfov));
  if (!in_range(emitter.position))
    throw std::invalid_argument(where(emitter.loc, "emitter") + ": position " + vec(emitter.position) + range);
  if (!(emitter.intensity >= 0 && emitter.intensity <= scene::kMaxIntensity))
    throw std::invalid_argument(where(emitter.loc, "emitter") + ": intensity must be in [0, 1e+12] W/sr, got " +
                                str(emitter.intensity));
  for (int c = 0; c < 3; ++c)
    if (!(emitter.color[c] >= 0 && emitter.color[c] <= 1))
      throw std::invalid_argument(where(emitter.loc, "emitter") + ": colour must be in [0, 1], got " +
                                  str(emitter.color[c]));
}

}  // namespace

namespace {

// The checks of render_with beyond validate(settings): viewpoint, fluorescence lifetimes, a
// spot emitter's direction, finite camera and emitter.
void check_render_inputs(const scene::Scene& scene, const scene::Camera& camera, const scene::Emitter& emitter) {
  check_viewpoint(camera, emitter);
  check_fluorescence(scene);
  if (emitter.type == scene::Emitter::Type::Spot && !(glm::length(emitter.direction) > 0))
    bad("spot emitter direction must be non-zero");
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(emitter.position[i]) || !std::isfinite(emitter.direction[i]))
      bad("emitter position and direction must be finite");
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (!std::isfinite(camera.camera_to_world[i][j])) bad("camera_to_world must be finite");
}

// Relative difference of the camera's aspectRatio from the output's above which the render
// warns that the file's aspect was overridden (below: rounding of a matching ratio).
constexpr double kAspectWarnTolerance = 1e-3;

// The result's header (size, channels, intrinsics, camera, emitter, the aspect warning).
void init_result(RenderResult& res, const scene::Camera& camera, const scene::Emitter& emitter,
                 const RenderSettings& s) {
  const int W = s.width, H = s.height;
  res.width = W;
  res.height = H;
  res.channels = channel_names(s);
  res.frequencies_hz = s.frequencies_hz;
  res.camera = camera;
  res.emitter = emitter;
  res.intrinsics = intrinsics_for(camera, W, H);
  const double out_aspect = static_cast<double>(W) / H;
  if (camera.aspect_ratio > 0 && std::abs(camera.aspect_ratio / out_aspect - 1.0) > kAspectWarnTolerance) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  ": camera aspectRatio %.6g differs from the output's %dx%d (%.6g); rendered with "
                  "square pixels at %.6g, yfov kept (docs/conventions.md)",
                  camera.aspect_ratio, W, H, out_aspect, out_aspect);
    res.warnings.push_back((camera.loc.str().empty() ? std::string("camera") : camera.loc.str()) + buf);
  }
}

// The histogram axis of settings.transient (render.h, transient_axis), with all defaults
// tightened to where a pilot finds the light.
TransientAxis render_axis(const scene::Scene& scene, const Integrator& integ, const scene::Emitter& emitter,
                          const RenderSettings& s) {
  // Bounds recomputed from the meshes, so that a hand-built scene needs no compute_bounds.
  scene::Bounds bounds{glm::dvec3(std::numeric_limits<double>::infinity()),
                       glm::dvec3(-std::numeric_limits<double>::infinity())};
  for (const scene::Mesh& m : scene.meshes)
    for (const glm::vec3& p : m.positions) {
      bounds.lo = glm::min(bounds.lo, glm::dvec3(p));
      bounds.hi = glm::max(bounds.hi, glm::dvec3(p));
    }
  if (bounds.lo.x > bounds.hi.x) bounds = scene::Bounds{};
  const double tau_max = max_fluorescence_lifetime(scene);
  TransientAxis axis = transient_axis(bounds, integ.camera_position(), emitter.position, s,
                                      kFluorescenceTailLifetimes * kSpeedOfLight * tau_max);
  if (s.transient.start_m < 0 && !(s.transient.bin_width_m > 0) && s.transient.bins <= 0) {
    axis = pilot_default_axis(axis, s, [&](double x, double y, const Sampler& sampler, ContributionSink& sink) {
      RayCounts rays;
      integ.trace(x, y, sampler, sink, rays);
    });
  }
  return axis;
}

// Statistics of one tile, reduced in tile order.
struct TileStats {
  RayCounts rays;
  std::uint64_t oor = 0;
  double oor_w = 0;
};

// The pixels of one tile: s.spp camera samples each into the accumulator, stored into res,
// then the pixel's ground truth.
void render_tile(const Integrator& integ, const RenderSettings& s, const std::vector<double>& kf, int x0, int y0,
                 int x1, int y1, RenderResult& res, TileStats& st, TileTransient* tt) {
  const int W = s.width, F = static_cast<int>(kf.size());
  const std::size_t npix = static_cast<std::size_t>(W) * s.height;
  const double inv_spp = 1.0 / s.spp;
  PixelAccum acc;
  acc.init(F, res.axis.bins, &kf, res.axis, s.bounce_classes);
  Sampler sampler(s.seed, s.sampler);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const std::size_t pix = static_cast<std::size_t>(y) * W + x;
      acc.reset();
      for (int n = 0; n < s.spp; ++n) {
        sampler.start_pixel_sample(pix, static_cast<std::uint64_t>(s.first_sample) + n);
        const glm::dvec2 u = sampler.get_pixel_2d();
        integ.trace(x + u.x, y + u.y, sampler, acc, st.rays);
      }
      acc.store(res, pix, npix, inv_spp, s.path_classes, tt);
      st.oor += acc.out_of_range;
      st.oor_w += acc.out_of_range_w * inv_spp;
      acc.out_of_range = 0;
      acc.out_of_range_w = 0;
      pixel_ground_truth(integ, x, y, pix, s.return_depth, res.gt, st.rays);
    }
}

// The tiles' histogram entries gathered into res.transient's rows (pixel order); each tile's
// buffers are released once copied, so the entries are held about twice at most.
void gather_transient(std::vector<TileTransient>& tiles, int ts, int ntx, RenderResult& res) {
  SparseTransient& t = res.transient;
  const int W = res.width, H = res.height;
  t.channels = static_cast<int>(res.channels.size());
  t.pixels = static_cast<std::size_t>(W) * H;
  t.bins = res.axis.bins;
  std::vector<std::uint64_t> count(t.pixels, 0);
  auto for_tile_pixels = [&](std::size_t tile, const auto& f) {
    const int x0 = static_cast<int>(tile % ntx) * ts, y0 = static_cast<int>(tile / ntx) * ts;
    std::size_t i = 0;
    for (int y = y0; y < std::min(y0 + ts, H); ++y)
      for (int x = x0; x < std::min(x0 + ts, W); ++x) f(static_cast<std::size_t>(y) * W + x, i++);
  };
  for (std::size_t tile = 0; tile < tiles.size(); ++tile)
    for_tile_pixels(tile, [&](std::size_t pix, std::size_t i) { count[pix] = tiles[tile].count[i]; });
  t.offsets.assign(t.pixels + 1, 0);
  for (std::size_t p = 0; p < t.pixels; ++p) t.offsets[p + 1] = t.offsets[p] + count[p];
  const std::size_t nnz = t.offsets[t.pixels], C = static_cast<std::size_t>(t.channels);
  t.bin.resize(nnz);
  t.values.resize(nnz * C);
  for (std::size_t tile = 0; tile < tiles.size(); ++tile) {
    const TileTransient& tt = tiles[tile];
    std::size_t src = 0;
    for_tile_pixels(tile, [&](std::size_t pix, std::size_t i) {
      const std::size_t n = tt.count[i], dst = t.offsets[pix];
      std::copy_n(tt.bin.begin() + src, n, t.bin.begin() + dst);
      std::copy_n(tt.values.begin() + src * C, n * C, t.values.begin() + dst * C);
      src += n;
    });
    tiles[tile] = TileTransient{};
  }
}

void reduce_stats(const std::vector<TileStats>& tile_stats, RenderStats& stats) {
  for (const TileStats& st : tile_stats) {
    stats.camera_rays += st.rays.camera;
    stats.shadow_rays += st.rays.shadow;
    stats.extension_rays += st.rays.extension;
    stats.specular_events += st.rays.delta;
    stats.sheet_shadow_hits += st.rays.sheet_shadow;
    stats.medium_events += st.rays.medium;
    stats.fluorescence_events += st.rays.fluor;
    stats.transient_out_of_range += st.oor;
    stats.transient_out_of_range_weight += st.oor_w;
  }
}

}  // namespace

RenderResult render_with(const scene::Scene& scene, const EmbreeScene& embree, const scene::Camera& camera,
                         const scene::Emitter& emitter, const RenderSettings& s, const ProgressFn& progress) {
  validate(s);
  check_render_inputs(scene, camera, emitter);
  const auto t0 = std::chrono::steady_clock::now();

  const Integrator integ(scene, embree, camera, emitter, s);
  const int W = s.width, H = s.height, F = static_cast<int>(s.frequencies_hz.size());
  const std::size_t npix = static_cast<std::size_t>(W) * H;

  RenderResult res;
  init_result(res, camera, emitter, s);
  const int C = static_cast<int>(res.channels.size());
  if (F > 0) res.phasors.assign(C * F * npix, {0.0f, 0.0f});
  if (s.steady) res.steady.assign(C * npix, 0.0f);
  if (s.transient.enabled) {
    res.axis = render_axis(scene, integ, emitter, s);
  }
  init_ground_truth(res.gt, npix, std::max(0, s.max_returns));

  std::vector<double> kf(F);
  for (int f = 0; f < F; ++f) kf[f] = kTwoPi * s.frequencies_hz[f] / kSpeedOfLight;

  const int ts = s.tile_size;
  const int ntx = (W + ts - 1) / ts, nty = (H + ts - 1) / ts;
  const int ntiles = ntx * nty;
  std::vector<TileStats> tile_stats(ntiles);
  std::vector<TileTransient> tile_transient(s.transient.enabled ? ntiles : 0);
  std::atomic<std::int64_t> done{0};
  auto run_tile = [&](int tile) {
    const int x0 = (tile % ntx) * ts, y0 = (tile / ntx) * ts;
    const int x1 = std::min(x0 + ts, W), y1 = std::min(y0 + ts, H);
    render_tile(integ, s, kf, x0, y0, x1, y1, res, tile_stats[tile],
                s.transient.enabled ? &tile_transient[tile] : nullptr);
    const std::int64_t now = done.fetch_add((x1 - x0) * (y1 - y0)) + (x1 - x0) * (y1 - y0);
    if (progress) progress(now, static_cast<std::int64_t>(npix));
  };
  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, ntiles, 1), [&](const tbb::blocked_range<int>& r) {
      for (int t = r.begin(); t != r.end(); ++t) run_tile(t);
    });
  });

  if (s.transient.enabled) gather_transient(tile_transient, ts, ntx, res);
  reduce_stats(tile_stats, res.stats);  // in tile order (deterministic)
  res.stats.samples = static_cast<std::uint64_t>(npix) * s.spp;
  res.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace tof::render
