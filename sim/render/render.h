// Public API of the transient path tracer. Embree stays inside embree_scene.{h,cpp};
// this header only sees the plain scene description.
//
// Units: path lengths in metres (optical, emitter -> ... -> camera), times in seconds,
// radiance in W m^-2 sr^-1 for an emitter of intensity in W/sr. Every accumulated
// quantity is per pixel, averaged over the pixel footprint (box filter).
#pragma once

#include <complex>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sim/scene/scene.h"
#include "tof/sparse_transient.h"

namespace tof::render {

// Path classes kept apart so that ground truth is always known (thesis ch. 1, Example IV). The channel layout of the
// output arrays is a runtime property (RenderResult::channels), chosen by RenderSettings::path_classes:
//   false (default, the legacy layout, kNumChannels = 3): total, direct, inter_reflection, where
//         direct = Direct + Specular below and inter_reflection = Indirect + Subsurface +
//         Fluorescence below;
//   true  (kNumPathClassChannels = 9 with the default bounce_classes): the Channel enum order
//         below. With other RenderSettings::bounce_classes the bounce channels (one per class)
//         sit between specular and subsurface, so subsurface / fluorescence move; find channels
//         by name (RenderResult::channels) or channel_index().

// Total is always first.
// Partition: total = direct + inter_reflection + specular + subsurface + fluorescence.
// Refinement of inter_reflection by the number of non-delta scattering events n:
// inter_reflection = bounce_2 + bounce_3 + bounce_4plus (each within float rounding). A "delta"
// event is a smooth (specular) reflection or transmission: a thin smooth sheet, a perfect mirror
// or the smooth interface of a solid (docs/rendering.md). Each contribution is in exactly one of
// the five classes, tested in this order:
//   fluorescence: the path has a fluorescent re-emission (TOF_materials_fluorescence)
//   subsurface:   the path has a scattering event in a medium (TOF_materials_subsurface)
//   inter_reflection: n >= 2 (with or without delta events); bounce_k: n = k, bounce_4plus: n >= 4
//   specular:     n = 1 and at least one delta event (camera path or shadow ray through a sheet
//                 or solid)
//   direct:       n = 1, no delta event
enum class Channel : int {
  Total = 0,
  Direct = 1,
  Indirect = 2,
  Specular = 3,
  Bounce2 = 4,
  Bounce3 = 5,
  Bounce4Plus = 6,
  Subsurface = 7,
  Fluorescence = 8,
};
inline constexpr int kNumChannels = 3;           // legacy layout (path_classes = false)
inline constexpr int kNumPathClassChannels = 9;  // path_classes = true
// "total", "direct", "inter_reflection", "specular", "bounce_2", "bounce_3", "bounce_4plus",
// "subsurface", "fluorescence"
const char* channel_name(Channel c);

// Where the time histogram puts its bins. Unset fields (start_m < 0, bin_width_m <= 0,
// bins <= 0) take defaults from the range of path lengths the scene's bounds allow for the
// traced depth (transient_axis below, docs/rendering.md). To give the axis in seconds,
// multiply by kSpeedOfLight (tof/conventions.h).
struct TransientSettings {
  bool enabled = false;
  double start_m = -1;      // path length of the first bin's left edge, metres (>= 0 when set)
  double bin_width_m = -1;  // metres of optical path length per bin
  int bins = 0;
};

// Default histogram rule: bins of c * 10 ps (~3 mm) of path length, widened so that at most
// kMaxDefaultBins cover the path lengths the scene bounds allow.
inline constexpr int kMaxDefaultBins = 1024;
inline constexpr int kMaxBins = 1 << 20;  // validation limit on an explicit bin count
// Bounds on the other render settings (docs/formats.md, "Limits"): beyond them a value is a typo, not
// a render, and would overflow or run for days.
inline constexpr int kMaxSpp = 1 << 20;                  // samples per pixel
inline constexpr int kMaxTileSize = 4096;                // pixels per tile side
inline constexpr double kMaxFrequencyHz = 1e13;          // modulation frequency (keeps 2 pi f L / c finite)
inline constexpr double kMinBinWidthM = 1e-6;            // histogram bin width (~3.3 fs of path length)
inline constexpr double kMaxBaselineM = 1e3;             // |each component| of the camera emitter's offset
inline constexpr double kMaxEmitterIntensityWsr = 1e12;  // camera emitter intensity

// Reflection model applied to every material.
enum class BrdfModel {
  Gltf,        // glTF 2.0 metallic-roughness (diffuse + GGX), the default
  Lambertian,  // base_color / pi only (validation against radiosity closed forms)
};

// How the ToF emitter is made when the scene has no tof_emitter light: a source at the
// camera centre offset by `baseline_m` (camera frame, metres), shining along the view axis.
struct CameraEmitterSettings {
  glm::dvec3 baseline_m{0.0};
  double intensity_w_sr = 1.0;
  double cone_half_angle = 1.5707963267948966;  // radians
  scene::Emitter::Profile profile = scene::Emitter::Profile::Uniform;
  double exponent = 1.0;
};

// The sampler of the render (sampler.h): Owen-scrambled Sobol points, or independent uniforms
// (the renderer's only sampler up to version 0.10; for tests that need independent samples).
enum class RenderSampler { Sobol, Independent };

struct RenderSettings {
  int width = 160;
  int height = 120;
  int spp = 64;
  // The samples of each pixel's sequence this render traces: [first_sample, first_sample + spp).
  // Renders of disjoint ranges with one seed are parts of one longer render: their spp-weighted
  // mean is that render's estimate (render_to_noise_target, noise_target.h, adds passes so).
  int first_sample = 0;
  std::uint64_t seed = 1;
  int threads = 0;                     // 0 = all hardware threads; results do not depend on it
  int max_bounces = 6;                 // scattering events per path (1 = direct only)
  int rr_start = 3;                    // Russian roulette from this many bounces on
  std::vector<double> frequencies_hz;  // exact phasors at these frequencies (may be empty)
  bool steady = true;
  TransientSettings transient;
  int tile_size = 16;
  BrdfModel brdf = BrdfModel::Gltf;
  // Discrete-return ground truth (GroundTruth::returns): at most max_returns returns per pixel,
  // from the specular/transmission tree of the pixel-centre ray followed to return_depth delta
  // events (0 = only the first surface's own return). max_returns <= 0 disables it.
  int max_returns = 4;
  int return_depth = 4;
  // Channel layout of phasors / steady / transient (see Channel): false = 3 legacy channels,
  // true = the path-class channels (9 with the default bounce_classes).
  bool path_classes = false;
  // Inter-reflection split by the number n of non-delta scattering events (path_classes only):
  // ascending, first element 2, at most 16 entries; class i holds b_i <= n < b_(i+1), the last
  // n >= b_last. Names "bounce_<b>" for a single count, "bounce_<a>to<b>" for a range,
  // "bounce_<b>plus" for the last. Default {2, 3, 4}: bounce_2, bounce_3, bounce_4plus.
  std::vector<int> bounce_classes{2, 3, 4};
  // Rough dielectric (docs/materials.md): with brdf = gltf, a transmission material whose
  // roughness (after textures) is > 0 gets the microfacet transmission model of
  // rough_dielectric.h instead of the smooth delta sheet / interface. Off by default because the
  // shipped seed scenes give their smooth sheets the glTF default roughness 1.
  bool rough_transmission = false;
  // Where the render's random numbers come from (docs/rendering.md, "Sampler"): owen-scrambled
  // Sobol points (the default: the pixel footprint and the first bounces converge faster than
  // N^-1/2) or independent uniforms.
  RenderSampler sampler = RenderSampler::Sobol;
};

// Index of channel `c` in the layout `settings` selects (-1 when absent: the legacy layout has
// only total, direct, inter_reflection; Bounce2 / Bounce3 / Bounce4Plus name the first three
// bounce classes).
int channel_index(const RenderSettings& settings, Channel c);

// The channel names of the layout `settings` selects (RenderResult::channels).
std::vector<std::string> channel_names(const RenderSettings& settings);

// Throws std::invalid_argument naming the first bad field ("spp must be > 0, got 0").
void validate(const RenderSettings& settings);

// The histogram axis actually used.
struct TransientAxis {
  double start_m = 0;
  double bin_width_m = 0;
  int bins = 0;
};

// Per-pixel ground truth of the camera ray through the pixel centre. A pixel whose ray
// misses all geometry holds 0 in every float field and -1 in the ids (docs/formats.md).
struct GroundTruth {
  std::vector<float> distance;            // (H,W) camera centre to first hit along the ray, m
  std::vector<float> depth;               // (H,W) z-depth in camera space, m
  std::vector<float> range;               // (H,W) L/2 of the one-bounce path via the visible surface, m
  std::vector<float> normal;              // (H,W,3) world-space shading normal facing the camera
  std::vector<float> base_color;          // (H,W,3) linear rgb at the hit
  std::vector<std::int32_t> object_id;    // (H,W) node index, -1 = miss
  std::vector<std::int32_t> material_id;  // (H,W) material index, -1 = miss or default
  // Discrete returns a K-sparse solver should find: per pixel, up to Kmax =
  // settings.max_returns (range L/2 in m, amplitude in W m^-2 sr^-1) pairs, sorted by range,
  // unused slots 0. A return is one NEE connection of a vertex of the deterministic delta tree
  // of the pixel-centre ray (the non-delta part of the BSDF times the delta weights before it,
  // times the shadow-ray transmittance), i.e. the value the renderer's direct + specular
  // channels converge to for that ray. When the tree has more returns than Kmax, the Kmax
  // largest amplitudes are kept.
  int max_returns = 0;                      // Kmax
  std::vector<float> returns;               // (H,W,Kmax,2)
  std::vector<std::uint8_t> returns_count;  // (H,W)
};

struct RenderStats {
  std::uint64_t camera_rays = 0;  // jittered samples + one ground-truth ray per pixel
  std::uint64_t shadow_rays = 0;
  std::uint64_t extension_rays = 0;
  std::uint64_t samples = 0;                 // camera samples traced (W * H * spp)
  std::uint64_t specular_events = 0;         // delta reflections/transmissions sampled on camera paths
  std::uint64_t sheet_shadow_hits = 0;       // thin sheets / solid interfaces crossed by shadow rays
  std::uint64_t medium_events = 0;           // scattering events sampled in media (subsurface)
  std::uint64_t fluorescence_events = 0;     // fluorescent re-emissions (NEE and sampled)
  std::uint64_t transient_out_of_range = 0;  // contributions outside the histogram axis
  double transient_out_of_range_weight = 0;  // their summed weight / spp (all pixels)
  double seconds = 0;
};

// Pinhole intrinsics the image was rendered with, in pixels: pixel (col, row) has its centre at
// (col + 0.5, row + 0.5); a camera-space point (X, Y, Z) (looking along -Z, +Y up) lands at
// u = cx + fx X / -Z, v = cy - fy Y / -Z (docs/conventions.md).
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

struct RenderResult {
  int width = 0, height = 0;
  Intrinsics intrinsics;
  // Remarks of the render (e.g. the camera's aspectRatio overridden by the output size), one
  // line each; the caller shows them with the scene's warnings.
  std::vector<std::string> warnings;
  std::vector<std::string> channels;  // C names, channel_names(settings); "total" first
  std::vector<double> frequencies_hz;
  std::vector<std::complex<float>> phasors;  // (C,F,H,W): sum of w exp(-j 2 pi f L / c)
  std::vector<float> steady;                 // (C,H,W)
  TransientAxis axis;
  // Time histogram over `axis` (empty unless enabled): sparse, the bins of each pixel that hold
  // light, with all C channels (tof/sparse_transient.h); transient.dense() is the (C,H,W,T) array.
  SparseTransient transient;
  GroundTruth gt;
  scene::Camera camera;    // the camera used
  scene::Emitter emitter;  // the emitter used
  RenderStats stats;
};

// The histogram axis used for `settings.transient` (defaults filled in as documented above):
// minimum path length = distance(camera, bounds) + distance(emitter, bounds); maximum =
// farthest-corner(camera) + farthest-corner(emitter) + (max_bounces - 1) * diagonal +
// delay_tail_m (fluorescence: the renderer passes kFluorescenceTailLifetimes * c * the longest
// lifetime, beyond which e^-10 of an exponential delay lies).
TransientAxis transient_axis(const scene::Bounds& bounds, const glm::dvec3& camera_position,
                             const glm::dvec3& emitter_position, const RenderSettings& settings,
                             double delay_tail_m = 0);
inline constexpr double kFluorescenceTailLifetimes = 10.0;
// Discrete-return ground truth: branches of the delta tree whose throughput falls below this
// share of the camera ray's inside a medium are not followed (docs/rendering.md).
inline constexpr double kMinReturnThroughput = 1e-9;

// Called with (pixels done, pixels total) from any thread; must be thread-safe and cheap.
using ProgressFn = std::function<void(std::int64_t, std::int64_t)>;

// The emitter used when the scene has none: at the camera centre plus the baseline (camera
// frame), pointing along the camera's view axis (-Z of camera space).
scene::Emitter make_camera_emitter(const scene::Camera& camera, const CameraEmitterSettings& s);

// The intrinsics of `camera` rendered at width x height: square pixels, the vertical field of
// view yfov spans the image height, the horizontal one follows from width / height; a file's
// aspectRatio is not used (docs/conventions.md). fx = fy = (height / 2) / tan(yfov / 2),
// cx = width / 2, cy = height / 2.
Intrinsics intrinsics_for(const scene::Camera& camera, int width, int height);

// Renders `scene` seen by `camera`, lit by `emitter` (estimator, channels, units, face-side
// convention: docs/rendering.md). The camera and emitter positions must lie inside the
// coordinate range of scene.h, yfov in [kMinYfov, kMaxYfov], the emitter intensity in
// [0, kMaxIntensity] and its colour in [0, 1]. The histogram's default axis uses the bounds of the mesh
// vertices (recomputed; scene.bounds is not read). Throws std::invalid_argument on bad settings,
// camera or emitter, std::runtime_error ("embree: ...") on bad geometry or an Embree error.
// Deterministic: the same settings.seed gives bit-identical results for any settings.threads
// and tile_size. `progress` is called once per finished tile.
RenderResult render(const scene::Scene& scene, const scene::Camera& camera, const scene::Emitter& emitter,
                    const RenderSettings& settings, const ProgressFn& progress = {});

}  // namespace tof::render
