#include "tools/app/render_job.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "sim/render/settings_json.h"
#include "sim/scene/gltf_loader.h"
#include "tof/conventions.h"
#include "tof/json_fields.h"
#include "tof/rng.h"
#include "tof/solvers/snr.h"
#include "tools/app/version.h"
#include "tools/io/atomic_file.h"
#include "tools/io/exr.h"
#include "tools/io/measurement_io.h"
#include "tools/io/npy.h"

namespace tof::app {
namespace {

using Shape = std::vector<std::size_t>;
namespace fs = std::filesystem;

nlohmann::json mat4_rows(const glm::dmat4& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m[0][r], m[1][r], m[2][r], m[3][r]});  // glm is column-major
  return rows;
}

nlohmann::json vec3(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

// meta.json "raw_frames": the order, sign convention and units of frames.npy / frames.exr.
nlohmann::json raw_frames_json(const camera::CameraFrames& fr, const std::vector<std::string>& names, bool exr) {
  nlohmann::json j;
  j["files"] = exr ? nlohmann::json{"frames.npy", "frames.exr"} : nlohmann::json{"frames.npy"};
  j["shape"] = fr.shape;
  j["axes"] = fr.axes;
  j["unit"] = fr.unit;
  j["exr_channels_in_npy_order"] = names;
  j["exr_note"] = "OpenEXR sorts channels by name; select them by name (zero-padded sample index for s<nnnn>)";
  if (fr.axes.rfind("F,Q", 0) == 0) {
    j["sample"] = "f<i>.q<j>: rig frequency i (rig_frequencies_hz), phase step j (phase_offsets_rad[i][j])";
    j["sign"] = "c_q = D + A cos(theta_q - phi), phi = 4 pi f r / c grows with range; M = A exp(-j phi)";
  } else if (fr.axes.rfind("N", 0) == 0) {
    j["sample"] = "s<n>: code delay n T / N (sensor.sample_delays_s[n])";
    j["sign"] = "y_n = sum_k w_k phi(n T / N - tau_k) + ambient; phi(s) = sum_m phi_hat_m exp(+j 2 pi m s / T)";
  } else {
    j["sample"] = "s<n>: time bin n, [start + n w, start + (n + 1) w) (sensor.sample_delays_s[n] = bin start)";
    j["sign"] =
        "bin counts of the pulse response: a return of weight w at delay tau adds w times the "
        "Gaussian's integral over the bin";
  }
  j["saturation"] = fr.has_sensor ? "saturation.npy bit 1 saturated, bit 2 clipped; saturation_mask.npy OR over samples"
                                  : "none (minimal sensor)";
  return j;
}

// The stored part [lo, hi) of the histogram axis: everything, or (crop) the bins where any
// channel of any pixel holds light (an all-dark transient keeps one bin).
struct TransientWindow {
  std::size_t lo = 0, hi = 0, T = 0;
};

TransientWindow transient_window(const render::RenderResult& res, bool crop) {
  TransientWindow w;
  w.T = static_cast<std::size_t>(std::max(res.axis.bins, 0));
  w.hi = w.T;
  if (!crop || w.T == 0) return w;
  w.lo = w.T;
  w.hi = 0;
  for (std::uint32_t b : res.transient.bin) {
    w.lo = std::min<std::size_t>(w.lo, b);
    w.hi = std::max<std::size_t>(w.hi, b + 1);
  }
  if (w.hi <= w.lo) w.lo = 0, w.hi = 1;
  return w;
}

// Writes .npy files into one folder and records each in meta.json "arrays".
struct NpyWriter {
  std::string dir;
  nlohmann::json arrays;
  const std::set<std::string>* only = nullptr;  // RenderJob::outputs; null: every array
  // Whether array `name` ("phasors.npy") is wanted.
  bool wants(const std::string& name) const { return !only || only->count(name.substr(0, name.size() - 4)); }
  template <class T>
  void operator()(const char* name, const Shape& shape, const std::vector<T>& data, const char* axes,
                  const char* unit) {
    if (!wants(name)) return;
    io::write_npy((fs::path(dir) / name).string(), shape, data);
    arrays[name] = {{"shape", shape}, {"axes", axes}, {"unit", unit}};
  }
};

// The arrays of the render, the frames and the estimates (docs/formats.md).
void write_capture_npy(const camera::Capture& c, const RenderJob& job, const TransientWindow& tw, NpyWriter& npy) {
  const render::RenderResult& res = c.render;
  const camera::CameraFrames& frames = c.frames;
  const std::size_t F = res.frequencies_hz.size(), C = res.channels.size(), Hs = res.height, Ws = res.width;
  const std::size_t Frig = job.rig.frequencies_hz.size();
  npy("phasors.npy", Shape{C, F, Hs, Ws}, res.phasors, "C,F,H,W", "W m^-2 sr^-1 per W sr^-1 (complex)");
  npy("steady.npy", Shape{C, Hs, Ws}, res.steady, "C,H,W", "W m^-2 sr^-1 per W sr^-1");
  if (job.write_transient && !res.transient.empty()) {
    const SparseTransient& t = res.transient;
    const char* unit = "W m^-2 sr^-1 per W sr^-1 per bin";
    if (job.transient_format != TransientFormat::Sparse && npy.wants("transient.npy")) {
      // Dense export, streamed row by row from the sparse histogram (rows (c, pixel), bins [lo, hi)).
      const Shape shape{C, Hs, Ws, tw.hi - tw.lo};
      std::vector<float> row(tw.T);
      io::write_npy_rows<float>((fs::path(npy.dir) / "transient.npy").string(), shape, [&](std::size_t r, float* out) {
        std::fill(row.begin(), row.end(), 0.0f);
        t.add_row(static_cast<int>(r / t.pixels), r % t.pixels, row.data());
        std::copy(row.begin() + static_cast<std::ptrdiff_t>(tw.lo), row.begin() + static_cast<std::ptrdiff_t>(tw.hi),
                  out);
      });
      npy.arrays["transient.npy"] = {{"shape", shape}, {"axes", "C,H,W,T"}, {"unit", unit}};
    }
    if (job.transient_format != TransientFormat::Dense) {
      // Sparse layout (docs/formats.md, "Transient"): bins relative to the stored axis.
      std::vector<std::uint32_t> bins(t.bin);
      for (std::uint32_t& b : bins) b -= static_cast<std::uint32_t>(tw.lo);
      npy("transient_offsets.npy", Shape{Hs * Ws + 1}, t.offsets, "H*W+1",
          "entries of pixel p = row * W + col are [offsets[p], offsets[p + 1])");
      npy("transient_bins.npy", Shape{t.nnz()}, bins, "E", "bin index on the stored axis (meta.json transient)");
      npy("transient_values.npy", Shape{t.nnz(), C}, t.values, "E,C", unit);
    }
  }
  npy("frames.npy", frames.shape, frames.frames, frames.axes.c_str(), frames.unit.c_str());
  if (frames.has_sensor) {
    npy("frames_clean.npy", frames.shape, frames.clean_e, frames.axes.c_str(), "electrons, noise-free");
    npy("frames_electrons.npy", frames.shape, frames.noisy_e, frames.axes.c_str(), "electrons, with noise");
    npy("saturation.npy", frames.shape, frames.flags, frames.axes.c_str(), "bit 1 saturated, bit 2 clipped");
    npy("saturation_mask.npy", Shape{Hs, Ws}, c.saturation.mask, "H,W", "OR of saturation.npy over samples");
  }
  if (!frames.lockin.empty()) {
    const camera::Estimates& est = c.estimates;
    npy("amplitude_est.npy", Shape{Frig, Hs, Ws}, est.amplitude, "F,H,W",
        frames.has_sensor ? "electrons" : "radiance units");
    npy("phase_est.npy", Shape{Frig, Hs, Ws}, est.phase, "F,H,W", "rad, [0, 2 pi)");
    npy("range_est.npy", Shape{Frig, Hs, Ws}, est.range, "F,H,W", "m, wrapped to [0, c/2f)");
  }
  npy("range_gt.npy", Shape{Hs, Ws}, res.gt.range, "H,W", "m");
  npy("depth_gt.npy", Shape{Hs, Ws}, res.gt.depth, "H,W", "m");
  npy("distance_gt.npy", Shape{Hs, Ws}, res.gt.distance, "H,W", "m");
  npy("normal_gt.npy", Shape{Hs, Ws, 3}, res.gt.normal, "H,W,3", "unit vector, world");
  npy("base_color_gt.npy", Shape{Hs, Ws, 3}, res.gt.base_color, "H,W,3", "linear rgb");
  if (res.gt.max_returns > 0) {
    const std::size_t Kmax = res.gt.max_returns;
    npy("returns_gt.npy", Shape{Hs, Ws, Kmax, 2}, res.gt.returns, "H,W,K,2",
        "[...,0] range L/2 in m, [...,1] amplitude in radiance units; sorted by range, 0 beyond returns_count");
    npy("returns_count.npy", Shape{Hs, Ws}, res.gt.returns_count, "H,W", "discrete returns per pixel");
  }
  npy("object_id.npy", Shape{Hs, Ws}, res.gt.object_id, "H,W", "glTF node index, -1 = miss");
  npy("material_id.npy", Shape{Hs, Ws}, res.gt.material_id, "H,W", "glTF material index, -1 = miss/default");
}

// frames_flat.npy: the Kinect v2 frames in FLAT's layout (docs/datasets.md, "FLAT layout"):
// (H, W, 9) int32 per draw, channel k = 3 g + p with frequency groups g = (middle, lowest,
// highest) of the rig's three (80, 16, 120 MHz for Kinect v2) and phase steps p in the rig's
// order, the differential value dn_p - mean_p(dn) of the three steps (the 2-tap pixel's A - B,
// no offset), times FLAT's row sign (+1 on row 0, alternating, mirrored about the middle row).
void write_frames_flat(const camera::Capture& c, const RenderJob& job, const std::vector<std::uint16_t>& dn,
                       NpyWriter& npy) {
  const std::vector<double>& f = job.rig.frequencies_hz;
  if (c.frames.axes.rfind("F,Q", 0) != 0 || f.size() != 3 || job.rig.lockin.phase_steps != 3)
    throw std::invalid_argument(job.rig.file +
                                ": outputs: frames_flat needs a lock-in rig with 3 frequencies and 3 "
                                "phase steps (FLAT's Kinect v2 layout), this rig has " +
                                std::to_string(f.size()) + " and " + std::to_string(job.rig.lockin.phase_steps));
  std::array<std::size_t, 3> by_f{0, 1, 2};
  std::sort(by_f.begin(), by_f.end(), [&](std::size_t a, std::size_t b) { return f[a] < f[b]; });
  const std::array<std::size_t, 3> group{by_f[1], by_f[0], by_f[2]};  // FLAT: 80, 16, 120 MHz
  const std::size_t H = c.render.height, W = c.render.width, npix = H * W, D = dn.size() / (9 * npix);
  auto row_sign = [&](std::size_t r) {
    const std::size_t m = std::min(r, H - 1 - r);
    return m % 2 == 0 ? 1 : -1;
  };
  std::vector<std::int32_t> out(dn.size());
  for (std::size_t d = 0; d < D; ++d)
    for (std::size_t p = 0; p < npix; ++p)
      for (std::size_t g = 0; g < 3; ++g) {
        const std::uint16_t* s = dn.data() + d * 9 * npix + group[g] * 3 * npix + p;  // (F, Q, H, W)
        const long sum = static_cast<long>(s[0]) + s[npix] + s[2 * npix];
        for (std::size_t q = 0; q < 3; ++q) {
          const double v = (3.0 * s[q * npix] - static_cast<double>(sum)) / 3.0;
          out[(d * npix + p) * 9 + 3 * g + q] = static_cast<std::int32_t>(std::lround(v)) * row_sign(p / W);
        }
      }
  Shape shape{H, W, 9};
  if (job.noise_draws > 1) shape.insert(shape.begin(), D);
  npy("frames_flat.npy", shape, out, job.noise_draws > 1 ? "D,H,W,9" : "H,W,9",
      "DN, differential (dn_q - mean_q dn), FLAT channel order k = 3 g + q (g: 80, 16, 120 MHz), FLAT row sign");
}

// frames_dn.npy (the frames as uint16 DN; with noise_draws > 1 a leading axis of draws) and
// mask.npy (1 = a surface with ground truth and no saturated sample). Returns the seconds the
// further draws took.
double write_dataset_arrays(const camera::Capture& c, const RenderJob& job, NpyWriter& npy) {
  const std::size_t Hs = c.render.height, Ws = c.render.width, npix = Hs * Ws;
  // Only when asked by name: a plain render folder (outputs unset) does not hold them.
  auto asked = [&](const char* n) { return npy.only && npy.only->count(n); };
  if (asked("mask")) {
    std::vector<std::uint8_t> mask(npix);
    for (std::size_t p = 0; p < npix; ++p)
      mask[p] = c.render.gt.range[p] > 0 && (c.saturation.mask.empty() || c.saturation.mask[p] == 0);
    npy("mask.npy", Shape{Hs, Ws}, mask, "H,W", "1 = a surface with ground truth and no saturated sample");
  }
  if (!asked("frames_dn") && !asked("frames_flat")) return 0;
  if (!c.frames.has_sensor)
    throw std::invalid_argument(job.rig.file +
                                ": outputs: frames_dn needs a rig with a sensor (frames in DN); this "
                                "rig's frames are in radiance units: ask for frames");
  const std::uint64_t first = camera::noise_seed(job.seed);
  std::vector<std::uint16_t> dn;
  auto append = [&](const std::vector<float>& f) {
    for (float v : f) dn.push_back(static_cast<std::uint16_t>(std::clamp(std::lround(v), 0L, 65535L)));
  };
  append(c.frames.frames);
  const auto t0 = std::chrono::steady_clock::now();
  for (int d = 1; d < job.noise_draws; ++d)
    append(camera::make_camera_frames(job.rig, c.render, noise_draw_seed(first, d)).frames);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Shape shape = c.frames.shape;
  std::string axes = c.frames.axes;
  if (job.noise_draws > 1) {
    shape.insert(shape.begin(), static_cast<std::size_t>(job.noise_draws));
    axes = "D," + axes;
  }
  npy("frames_dn.npy", shape, dn, axes.c_str(), "DN (ADC counts, the camera's integers); D: noise draws of one render");
  if (asked("frames_flat")) write_frames_flat(c, job, dn, npy);
  return seconds;
}

// frames.exr channels in frames.npy order.
std::vector<std::string> exr_frame_names(const camera::Capture& c, const Rig& rig) {
  std::vector<std::string> names;
  const std::size_t npix = static_cast<std::size_t>(c.render.width) * c.render.height;
  const std::size_t S = c.frames.frames.size() / std::max<std::size_t>(1, npix);
  if (c.frames.axes.rfind("F,Q", 0) == 0) {
    for (std::size_t f = 0; f < rig.frequencies_hz.size(); ++f)
      for (int q = 0; q < rig.lockin.phase_steps; ++q) names.push_back(fmt::format("f{}.q{}", f, q));
  } else {
    for (std::size_t n = 0; n < S; ++n) names.push_back(fmt::format("s{:04}", n));
  }
  return names;
}

void write_capture_exr(const camera::Capture& c, const std::vector<std::string>& frame_names, const std::string& dir) {
  const render::RenderResult& res = c.render;
  const int W = res.width, H = res.height;
  const std::size_t F = res.frequencies_hz.size(), C = res.channels.size(), npix = static_cast<std::size_t>(W) * H;
  auto path = [&](const char* name) { return (fs::path(dir) / name).string(); };
  io::write_exr(path("steady.exr"), W, H, res.channels, res.steady);
  if (!frame_names.empty()) io::write_exr(path("frames.exr"), W, H, frame_names, c.frames.frames);
  // range.exr: range_est per frequency, then the three ground-truth distances.
  std::vector<float> planes(c.estimates.range);
  std::vector<std::string> names;
  for (std::size_t f = 0; f < c.estimates.range.size() / std::max<std::size_t>(1, npix); ++f)
    names.push_back(fmt::format("range_est.f{}", f));
  for (const auto* gt : {&res.gt.range, &res.gt.depth, &res.gt.distance})
    planes.insert(planes.end(), gt->begin(), gt->end());
  names.insert(names.end(), {"range_gt", "depth_gt", "distance_gt"});
  io::write_exr(path("range.exr"), W, H, names, planes);
  // phasors.exr: re/im per channel and frequency.
  if (F > 0) {
    std::vector<float> ph(2 * C * F * npix);
    names.clear();
    for (std::size_t ch = 0; ch < C; ++ch)
      for (std::size_t f = 0; f < F; ++f) {
        for (const char* part : {"re", "im"}) names.push_back(fmt::format("{}.f{}.{}", res.channels[ch], f, part));
        const std::size_t base = (ch * F + f) * npix, out = 2 * (ch * F + f) * npix;
        for (std::size_t i = 0; i < npix; ++i) {
          ph[out + i] = res.phasors[base + i].real();
          ph[out + npix + i] = res.phasors[base + i].imag();
        }
      }
    io::write_exr(path("phasors.exr"), W, H, names, ph);
  }
}

// meta.json without "arrays", "low_signal" and "unwrap" (docs/formats.md).
nlohmann::json capture_meta(const camera::Capture& c, const RenderJob& job, const RenderJobSummary& summary,
                            const TransientWindow& tw, const std::vector<std::string>& frame_names) {
  const render::RenderResult& res = c.render;
  const render::RenderSettings& rs = c.settings;
  nlohmann::json meta;
  meta["format"] = "tof-render";
  meta["format_version"] = 1;
  meta["commit"] = version_string();
  meta["scene"] = job.scene_path;
  meta["scene_warnings"] = summary.scene_warnings;  // the loader's, then the render's
  meta["rig"] = camera::rig_to_json(job.rig);
  meta["width"] = res.width;
  meta["height"] = res.height;
  meta["image_origin"] = "row 0 = top, column 0 = left, as the camera sees it";
  const render::Intrinsics& K = res.intrinsics;  // what the image was rendered with
  meta["intrinsics"] = {{"fx", K.fx},
                        {"fy", K.fy},
                        {"cx", K.cx},
                        {"cy", K.cy},
                        {"yfov_rad", res.camera.yfov},
                        {"model", "pinhole; pixel (col, row) centre at (col + 0.5, row + 0.5)"}};
  meta["camera_to_world"] = mat4_rows(res.camera.camera_to_world);
  meta["camera_convention"] = "camera looks along its -Z, +Y up, +X right (glTF)";
  meta["camera_source"] = summary.camera_source;
  const auto& em = res.emitter;
  meta["emitter"] = {{"type", em.type == scene::Emitter::Type::Spot ? "spot" : "point"},
                     {"position_m", vec3(em.position)},
                     {"direction", vec3(em.direction)},
                     {"intensity_w_sr", em.intensity},
                     {"profile", render::profile_name(em.profile)},
                     {"inner_cone_rad", em.inner_cone},
                     {"outer_cone_rad", em.outer_cone},
                     {"exponent", em.exponent},
                     {"source", summary.emitter_source}};
  meta["frequencies_hz"] = res.frequencies_hz;
  meta["rig_frequencies_hz"] = job.rig.frequencies_hz;
  meta["phase_offsets_rad"] = c.frames.offsets;
  meta["channels"] = res.channels;
  meta["sensor"] = c.frames.meta;
  meta["phasor_convention"] = "H(f) = sum w exp(-j 2 pi f L / c); phase phi = -arg H; range = c phi / (4 pi f)";
  meta["speed_of_light_m_s"] = kSpeedOfLight;
  if (job.write_transient && !res.transient.empty()) {
    const double start_m = res.axis.start_m + static_cast<double>(tw.lo) * res.axis.bin_width_m;
    meta["transient"] = {{"start_m", start_m},
                         {"bin_width_m", res.axis.bin_width_m},
                         {"bins", tw.hi - tw.lo},
                         {"rendered_start_m", res.axis.start_m},
                         {"rendered_bins", res.axis.bins},
                         {"start_s", start_m / kSpeedOfLight},
                         {"bin_width_s", res.axis.bin_width_m / kSpeedOfLight},
                         {"axis", "optical path length L of bin t covers [start + t w, start + (t+1) w)"},
                         {"format", job.transient_format == TransientFormat::Dense    ? "dense"
                                    : job.transient_format == TransientFormat::Sparse ? "sparse"
                                                                                      : "both"},
                         {"stored_bins", res.transient.nnz()}};
  } else {
    meta["transient"] = nullptr;
  }
  if (c.noise_report) {
    const render::NoiseTargetSettings& t = *job.noise_target;
    const render::NoiseTargetReport& r = *c.noise_report;
    nlohmann::json passes = nlohmann::json::array();
    for (const render::NoisePass& p : r.passes)
      passes.push_back({{"spp", p.spp},
                        {"noise", std::isfinite(p.noise) ? nlohmann::json(p.noise) : nlohmann::json(nullptr)},
                        {"windows_counted", p.counted},
                        {"seconds", job.record_timing ? nlohmann::json(p.seconds) : nlohmann::json(nullptr)}});
    meta["noise_target"] = {{"relative_noise", t.relative_noise},
                            {"channel", r.channel},
                            {"window_bins", t.window_bins},
                            {"percentile", t.percentile},
                            {"max_spp", t.max_spp},
                            {"max_seconds", t.max_seconds},
                            {"reached", r.reached},
                            {"noise", std::isfinite(r.noise) ? nlohmann::json(r.noise) : nlohmann::json(nullptr)},
                            {"spp", r.spp},
                            {"stop", r.stop},
                            {"passes", passes},
                            {"estimator",
                             "two independent halves (seeds seed and half_b_seed(seed)); frame noise of a window = "
                             "RMS of (a - b) / 2 over the mean of (a + b) / 2 on its lit pixels; the percentile over "
                             "windows with >= max(16, 1 % of the pixels) lit (docs/rendering.md, Noise target)"}};
  } else {
    meta["noise_target"] = nullptr;
  }
  meta["spp"] = rs.spp;
  meta["seed"] = rs.seed;
  meta["max_bounces"] = rs.max_bounces;
  const camera::Saturation& sat = c.saturation;
  if (c.frames.has_sensor)
    meta["saturation"] = {
        {"saturated_pixel_fraction", sat.pixel_fraction},
        {"saturated_pixels", sat.pixels},
        {"saturated_sample_fraction", sat.sample_fraction},
        {"warn_above_fraction", kSaturationWarnFraction},
        {"definition", "a pixel counts when any of its samples is saturated or clipped (saturation.npy != 0)"}};
  else
    meta["saturation"] = nullptr;
  // Raw frames: what each channel of frames.npy / frames.exr is.
  meta["raw_frames"] = raw_frames_json(c.frames, frame_names, job.write_exr);
  meta["stats"] = {{"seconds", job.record_timing ? nlohmann::json(res.stats.seconds) : nlohmann::json(nullptr)},
                   {"camera_rays", res.stats.camera_rays},
                   {"shadow_rays", res.stats.shadow_rays},
                   {"extension_rays", res.stats.extension_rays},
                   {"samples", res.stats.samples},
                   {"specular_events", res.stats.specular_events},
                   {"sheet_shadow_hits", res.stats.sheet_shadow_hits},
                   {"medium_events", res.stats.medium_events},
                   {"fluorescence_events", res.stats.fluorescence_events},
                   {"transient_out_of_range", res.stats.transient_out_of_range},
                   {"transient_out_of_range_weight", res.stats.transient_out_of_range_weight}};
  return meta;
}

// The measurement in the form `tof solve` reads (docs/formats.md), the per-pixel low-signal
// mask beside the saturation mask, and the unwrapped range.
void write_measurement_outputs(const camera::Capture& c, const std::string& dir, NpyWriter& npy, nlohmann::json& meta) {
  const Measurement& m = c.measurement;
  const std::size_t Hs = m.H, Ws = m.W, npix = Hs * Ws;
  if (npy.wants("measurements.npy")) {
    io::write_measurements(dir, m);  // with noise_sigma.npy when the noise is known per pixel
    npy.arrays["measurements.npy"] = {{"shape", {Hs, Ws, static_cast<std::size_t>(m.S)}},
                                      {"axes", "H,W,S"},
                                      {"unit", m.units},
                                      {"kind", kind_name(m.kind)}};
    if (!m.noise_sigma_map.empty())
      npy.arrays["noise_sigma.npy"] = {{"shape", Shape{Hs, Ws}},
                                       {"axes", "H,W"},
                                       {"unit", "std of one measurement value (measurements.json units)"}};
  }
  const std::vector<float> snr = solvers::signal_to_noise(m);
  if (!snr.empty()) {
    std::vector<std::uint8_t> low(npix);
    for (std::size_t i = 0; i < npix; ++i) low[i] = snr[i] < solvers::kLowSignalSnr ? 1 : 0;
    npy("snr.npy", Shape{Hs, Ws}, snr, "H,W", "matched-filter signal-to-noise ratio (docs/formats.md)");
    npy("low_signal_mask.npy", Shape{Hs, Ws}, low, "H,W", "1 where snr < 3");
    meta["low_signal"] = {{"threshold_snr", solvers::kLowSignalSnr},
                          {"pixels", std::count(low.begin(), low.end(), 1)},
                          {"definition", m.kind == MeasurementKind::Phasor
                                             ? "snr = min_f |M(f)| / sigma_M, sigma_M^2 = E|e|^2 of the N-bucket phasor"
                                             : "snr = sqrt(max(0, sum (y - mean y)^2 - (S - 1) sigma^2)) / sigma"}};
  }
  if (c.unwrapped) {
    const camera::Unwrapped& u = *c.unwrapped;
    if (!u.error.empty()) {
      meta["unwrap"] = {{"method", "lattice"}, {"error", u.error}};  // e.g. no usable common divisor
    } else {
      npy("range_unwrapped.npy", Shape{Hs, Ws}, u.range_m, "H,W",
          "m, lattice unwrapping of range_est over rig frequencies");
      npy("confidence_unwrapped.npy", Shape{Hs, Ws}, u.confidence, "H,W", "[0, 1], 1 = unambiguous wrap decision");
      npy("status_unwrapped.npy", Shape{Hs, Ws}, u.status, "H,W", "solver status codes (docs/solvers.md)");
      meta["unwrap"] = {{"method", "lattice"}, {"unambiguous_range_m", u.unambiguous_range_m}};
    }
  }
}

// The uncropped dense transient.npy is written whole (streamed, not held): refused before the
// render when it would not fit on the output's file system.
void check_dense_transient_size(const RenderJob& job, const render::RenderSettings& rs) {
  if (!rs.transient.enabled || !job.write_transient || job.crop_transient ||
      job.transient_format == TransientFormat::Sparse)
    return;
  const double C = static_cast<double>(render::channel_names(rs).size());
  const double T = rs.transient.bins > 0 ? rs.transient.bins : render::kMaxDefaultBins;
  const double bytes = 4 * C * rs.width * static_cast<double>(rs.height) * T;
  fs::path where = fs::absolute(job.out_dir);
  std::error_code ec;
  while (!where.empty() && !fs::exists(where, ec)) where = where.parent_path();
  const fs::space_info sp = fs::space(where, ec);
  if (ec || static_cast<double>(sp.available) >= bytes) return;
  throw std::invalid_argument(fmt::format(
      "transient.npy would need about {:.3g} GB ({:g} channels x {}x{} px x {:g} bins x 4 B), more than the limit "
      "{:.3g} GB free on {}; reduce --bins or --width/--height, or write only the bins that hold light with "
      "--transient-format sparse",
      bytes / 1e9, C, rs.width, rs.height, T, static_cast<double>(sp.available) / 1e9, where.string()));
}

// Captures the job's scene into `out_dir` (a temporary folder or the caller's) and writes every
// output, meta.json last.
RenderJobSummary render_into(const RenderJob& job, const render::ProgressFn& progress, const std::string& out_dir,
                             bool made_folder) {
  const std::shared_ptr<const scene::Scene> loaded =
      job.scene ? job.scene : std::make_shared<const scene::Scene>(scene::load_gltf(job.scene_path));
  camera::CaptureOptions options = job;
  // Errors name the final meta.json (the temporary folder is gone after a failure).
  options.measurement_source = (fs::path(job.out_dir) / "meta.json").string();
  const auto t0 = std::chrono::steady_clock::now();
  const camera::Capture c = camera::capture(*loaded, job.rig, options, progress);

  RenderJobSummary summary;
  summary.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary.camera_source = c.view.camera_source;
  summary.emitter_source = c.view.emitter_source;
  summary.scene_warnings = loaded->warnings;
  summary.scene_warnings.insert(summary.scene_warnings.end(), c.warnings.begin(), c.warnings.end());
  summary.stats = c.render.stats;
  summary.width = c.render.width;
  summary.height = c.render.height;
  summary.saturated_fraction = c.saturation.pixel_fraction;
  summary.spp = c.settings.spp;
  if (c.noise_report) summary.noise_target_line = render::noise_target_summary(*job.noise_target, *c.noise_report);

  if (!made_folder) io::ensure_directory(out_dir);
  NpyWriter npy{out_dir, nlohmann::json()};
  const TransientWindow tw = transient_window(c.render, job.crop_transient);
  npy.only = job.outputs ? &*job.outputs : nullptr;
  write_capture_npy(c, job, tw, npy);
  summary.draw_seconds = write_dataset_arrays(c, job, npy);
  const std::vector<std::string> frame_names = exr_frame_names(c, job.rig);
  if (job.write_exr) write_capture_exr(c, frame_names, out_dir);
  // meta.json last: its presence marks a complete run.
  nlohmann::json meta = capture_meta(c, job, summary, tw, frame_names);
  write_measurement_outputs(c, out_dir, npy, meta);
  meta["arrays"] = npy.arrays;
  io::write_file_atomic((fs::path(out_dir) / "meta.json").string(), meta.dump(2) + "\n");
  return summary;
}

}  // namespace

bool is_replaceable_render_folder(const std::string& dir) {
  std::error_code ec;
  if (fs::is_empty(dir, ec) && !ec) return true;
  const fs::path meta = fs::path(dir) / "meta.json";
  if (!fs::is_regular_file(meta, ec)) return false;
  try {
    return json::read_file(meta.string()).value("format", "") == "tof-render";
  } catch (const std::exception&) {
    return false;  // unreadable: not known to be ours
  }
}

std::uint64_t noise_draw_seed(std::uint64_t first, int d) {
  return d == 0 ? first : mix64(first + static_cast<std::uint64_t>(d) * kGolden64);
}

const std::vector<std::string>& output_names() {
  static const std::vector<std::string> names{"phasors",
                                              "steady",
                                              "transient",
                                              "transient_offsets",
                                              "transient_bins",
                                              "transient_values",
                                              "frames",
                                              "frames_clean",
                                              "frames_electrons",
                                              "saturation",
                                              "saturation_mask",
                                              "amplitude_est",
                                              "phase_est",
                                              "range_est",
                                              "range_gt",
                                              "depth_gt",
                                              "distance_gt",
                                              "normal_gt",
                                              "base_color_gt",
                                              "returns_gt",
                                              "returns_count",
                                              "object_id",
                                              "material_id",
                                              "measurements",
                                              "snr",
                                              "low_signal_mask",
                                              "range_unwrapped",
                                              "confidence_unwrapped",
                                              "status_unwrapped",
                                              "frames_dn",
                                              "frames_flat",
                                              "mask"};
  return names;
}

RenderJobSummary run_render_job(const RenderJob& job, const render::ProgressFn& progress) {
  if (job.outputs)
    for (const std::string& n : *job.outputs)
      if (std::find(output_names().begin(), output_names().end(), n) == output_names().end())
        throw std::invalid_argument("outputs: unknown array '" + n +
                                    "' (known: " + fmt::format("{}", fmt::join(output_names(), ", ")) + ")");
  if (job.noise_draws < 1 || job.noise_draws > kMaxNoiseDraws)
    throw std::invalid_argument("noise_draws: expected an integer in [1, " + std::to_string(kMaxNoiseDraws) +
                                "], got " + std::to_string(job.noise_draws));
  // The final settings, checked before any work (camera::capture_settings: ranges, then the
  // memory the render, sensor and outputs need).
  const render::RenderSettings rs = camera::capture_settings(job.rig, job);
  if (job.note) job.note(estimate_memory(job.rig, rs).summary());
  check_dense_transient_size(job, rs);
  // The output folder: complete or absent (refused here, before the work, if it may not be replaced).
  std::optional<io::TemporaryFolder> folder;
  if (job.atomic_folder) folder.emplace(job.out_dir, is_replaceable_render_folder);
  const std::string out_dir = folder ? folder->path() : job.out_dir;

  try {
    RenderJobSummary summary = render_into(job, progress, out_dir, folder.has_value());
    if (folder) folder->commit();
    return summary;
  } catch (const std::exception& e) {
    // Name the files the user asked for, not the temporary folder (removed on the way out).
    std::string what = e.what();
    if (!folder) throw;
    bool renamed = false;
    for (std::size_t at = what.find(out_dir); at != std::string::npos;
         at = what.find(out_dir, at + job.out_dir.size())) {
      what.replace(at, out_dir.size(), job.out_dir);
      renamed = true;
    }
    if (!renamed) throw;
    throw std::runtime_error(what);
  }
}

}  // namespace tof::app
