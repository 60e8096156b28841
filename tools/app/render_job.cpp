#include "tools/app/render_job.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sim/render/settings_json.h"
#include "sim/scene/gltf_loader.h"
#include "tools/app/camera_frames.h"
#include "tof/conventions.h"
#include "tof/solvers/four_bucket.h"
#include "tools/io/atomic_file.h"
#include "tools/io/exr.h"
#include "tools/io/npy.h"

#ifndef TOF_GIT_COMMIT
#define TOF_GIT_COMMIT "unknown"
#endif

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


struct Estimates {
  std::vector<float> amplitude, phase, range;  // (F,H,W)
};

// Four-bucket (N-bucket) estimate per rig frequency and pixel from lock-in samples
// (F, Q, H, W) (thesis eq. 3.4); empty without lock-in samples (coded, impulse rigs).
Estimates estimate(const CameraFrames& fr, const std::vector<double>& freqs, std::size_t npix) {
  Estimates e;
  if (fr.lockin.empty()) return e;
  const std::size_t F = freqs.size(), Q = fr.offsets.empty() ? 0 : fr.offsets[0].size();
  e.amplitude.resize(F * npix);
  e.phase.resize(F * npix);
  e.range.resize(F * npix);
  std::vector<double> samples(Q);
  for (std::size_t f = 0; f < F; ++f) {
    for (std::size_t i = 0; i < npix; ++i) {
      for (std::size_t q = 0; q < Q; ++q) samples[q] = fr.lockin[(f * Q + q) * npix + i];
      const auto r = solvers::n_bucket(samples, fr.offsets[f], freqs[f]);
      e.amplitude[f * npix + i] = static_cast<float>(r.amplitude);
      e.phase[f * npix + i] = static_cast<float>(r.phase);
      e.range[f * npix + i] = static_cast<float>(r.range);
    }
  }
  return e;
}

}  // namespace

Viewpoint resolve_viewpoint(const scene::Scene& scene, const Rig& rig,
                            const std::optional<CameraSpec>& camera_override) {
  Viewpoint v;
  if (camera_override) {
    v.camera = make_camera(*camera_override, "command line");
    v.camera_source = "command line";
  } else if (scene.camera) {
    v.camera = *scene.camera;
    v.camera_source = "scene " + scene.camera->loc.pointer;
  } else if (rig.camera) {
    v.camera = make_camera(*rig.camera, rig.file.empty() ? "rig" : rig.file);
    v.camera_source = "rig " + rig.file;
  } else {
    throw std::runtime_error(scene.file +
                             ": the default scene has no perspective camera node; give one in the rig "
                             "(/camera) or with --camera-position/--camera-target");
  }
  if (scene.emitter) {
    v.emitter = *scene.emitter;
    v.emitter_source = "scene " + scene.emitter->loc.pointer;
  } else {
    v.emitter = render::make_camera_emitter(v.camera, rig.emitter);
    v.emitter_source = "camera + baseline";
  }
  return v;
}

RenderJobSummary run_render_job(const RenderJob& job, const render::ProgressFn& progress) {
  validate(job.rig);
  const scene::Scene scene = scene::load_gltf(job.scene_path);

  const Viewpoint view = resolve_viewpoint(scene, job.rig, job.camera_override);
  RenderJobSummary summary;
  summary.camera_source = view.camera_source;
  summary.emitter_source = view.emitter_source;

  render::RenderSettings rs = settings_for_rig(job.rig);
  rs.seed = job.seed;
  rs.threads = job.threads;
  const bool sensor_transient = rs.transient.enabled;
  rs.transient = job.transient;
  rs.transient.enabled = rs.transient.enabled || sensor_transient;
  const render::RenderResult res = render::render(scene, view.camera, view.emitter, rs, progress);
  const int W = res.width, H = res.height;
  const std::size_t F = res.frequencies_hz.size(), C = res.channels.size();
  const std::size_t npix = static_cast<std::size_t>(W) * H;
  summary.stats = res.stats;
  summary.width = W;
  summary.height = H;

  // The camera sees the total channel. Noise draws use their own seed stream (docs/sensor.md).
  const CameraFrames frames = make_camera_frames(job.rig, res, job.seed ^ 0x5E4D5E4D5E4D5E4DULL);
  const Estimates est = estimate(frames, job.rig.frequencies_hz, npix);

  io::ensure_directory(job.out_dir);
  auto path = [&](const char* name) { return (fs::path(job.out_dir) / name).string(); };
  const std::size_t Hs = H, Ws = W, Q = job.rig.lockin.phase_steps, Frig = job.rig.frequencies_hz.size();
  const bool has_estimates = !frames.lockin.empty();
  nlohmann::json arrays;
  auto npy = [&](const char* name, const Shape& shape, const auto& data, const char* axes, const char* unit) {
    io::write_npy(path(name), shape, data);
    arrays[name] = {{"shape", shape}, {"axes", axes}, {"unit", unit}};
  };
  npy("phasors.npy", Shape{C, F, Hs, Ws}, res.phasors, "C,F,H,W", "W m^-2 sr^-1 per W sr^-1 (complex)");
  npy("steady.npy", Shape{C, Hs, Ws}, res.steady, "C,H,W", "W m^-2 sr^-1 per W sr^-1");
  if (!res.transient.empty())
    npy("transient.npy", Shape{C, Hs, Ws, static_cast<std::size_t>(res.axis.bins)}, res.transient, "C,H,W,T",
        "W m^-2 sr^-1 per W sr^-1 per bin");
  npy("frames.npy", frames.shape, frames.frames, frames.axes.c_str(), frames.unit.c_str());
  if (frames.has_sensor) {
    npy("frames_clean.npy", frames.shape, frames.clean_e, frames.axes.c_str(), "electrons, noise-free");
    npy("frames_electrons.npy", frames.shape, frames.noisy_e, frames.axes.c_str(), "electrons, with noise");
    npy("saturation.npy", frames.shape, frames.flags, frames.axes.c_str(), "bit 1 saturated, bit 2 clipped");
    std::vector<std::uint8_t> mask(npix, 0);
    for (std::size_t i = 0; i < frames.flags.size(); ++i) mask[i % npix] |= frames.flags[i];
    npy("saturation_mask.npy", Shape{Hs, Ws}, mask, "H,W", "OR of saturation.npy over samples");
  }
  if (has_estimates) {
    npy("amplitude_est.npy", Shape{Frig, Hs, Ws}, est.amplitude, "F,H,W", frames.has_sensor ? "electrons" : "radiance units");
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

  const std::vector<std::string>& channels = res.channels;
  if (job.write_exr) {
    io::write_exr(path("steady.exr"), W, H, channels, res.steady);
    std::vector<std::string> names;
    const std::size_t S = frames.frames.size() / std::max<std::size_t>(1, npix);
    if (frames.axes.rfind("F,Q", 0) == 0) {
      for (std::size_t f = 0; f < Frig; ++f)
        for (std::size_t q = 0; q < Q; ++q) names.push_back(fmt::format("f{}.q{}", f, q));
    } else {
      for (std::size_t n = 0; n < S; ++n) names.push_back(fmt::format("s{:04}", n));
    }
    if (S > 0) io::write_exr(path("frames.exr"), W, H, names, frames.frames);
    // range.exr: range_est per frequency, then the three ground-truth distances.
    std::vector<float> planes(est.range);
    names.clear();
    for (std::size_t f = 0; f < est.range.size() / std::max<std::size_t>(1, npix); ++f)
      names.push_back(fmt::format("range_est.f{}", f));
    for (const auto* gt : {&res.gt.range, &res.gt.depth, &res.gt.distance}) planes.insert(planes.end(), gt->begin(), gt->end());
    names.insert(names.end(), {"range_gt", "depth_gt", "distance_gt"});
    io::write_exr(path("range.exr"), W, H, names, planes);
    // phasors.exr: re/im per channel and frequency.
    if (F > 0) {
      std::vector<float> ph(2 * C * F * npix);
      names.clear();
      for (std::size_t c = 0; c < C; ++c)
        for (std::size_t f = 0; f < F; ++f) {
          for (const char* part : {"re", "im"}) names.push_back(fmt::format("{}.f{}.{}", channels[c], f, part));
          const std::size_t base = (c * F + f) * npix, out = 2 * (c * F + f) * npix;
          for (std::size_t i = 0; i < npix; ++i) {
            ph[out + i] = res.phasors[base + i].real();
            ph[out + npix + i] = res.phasors[base + i].imag();
          }
        }
      io::write_exr(path("phasors.exr"), W, H, names, ph);
    }
  }

  // meta.json last: its presence marks a complete run.
  const double fy = 0.5 * H / std::tan(0.5 * res.camera.yfov);
  nlohmann::json meta;
  meta["format"] = "tof-render";
  meta["format_version"] = 1;
  meta["commit"] = TOF_GIT_COMMIT;
  meta["scene"] = job.scene_path;
  meta["rig"] = rig_to_json(job.rig);
  meta["width"] = W;
  meta["height"] = H;
  meta["image_origin"] = "row 0 = top, column 0 = left, as the camera sees it";
  meta["intrinsics"] = {{"fx", fy}, {"fy", fy}, {"cx", 0.5 * W}, {"cy", 0.5 * H}, {"yfov_rad", res.camera.yfov},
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
  meta["phase_offsets_rad"] = frames.offsets;
  meta["channels"] = channels;
  meta["sensor"] = frames.meta;
  meta["phasor_convention"] = "H(f) = sum w exp(-j 2 pi f L / c); phase phi = -arg H; range = c phi / (4 pi f)";
  meta["speed_of_light_m_s"] = kSpeedOfLight;
  if (!res.transient.empty()) {
    meta["transient"] = {{"start_m", res.axis.start_m},
                         {"bin_width_m", res.axis.bin_width_m},
                         {"bins", res.axis.bins},
                         {"start_s", res.axis.start_m / kSpeedOfLight},
                         {"bin_width_s", res.axis.bin_width_m / kSpeedOfLight},
                         {"axis", "optical path length L of bin t covers [start + t w, start + (t+1) w)"}};
  } else {
    meta["transient"] = nullptr;
  }
  meta["spp"] = rs.spp;
  meta["seed"] = rs.seed;
  meta["max_bounces"] = rs.max_bounces;
  meta["arrays"] = arrays;
  meta["stats"] = {{"seconds", res.stats.seconds},
                   {"camera_rays", res.stats.camera_rays},
                   {"shadow_rays", res.stats.shadow_rays},
                   {"extension_rays", res.stats.extension_rays},
                   {"samples", res.stats.samples},
                   {"specular_events", res.stats.specular_events},
                   {"sheet_shadow_hits", res.stats.sheet_shadow_hits},
                   {"transient_out_of_range", res.stats.transient_out_of_range},
                   {"transient_out_of_range_weight", res.stats.transient_out_of_range_weight}};
  io::write_file_atomic(path("meta.json"), meta.dump(2) + "\n");
  return summary;
}

}  // namespace tof::app
