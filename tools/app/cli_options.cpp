#include "tools/app/cli_options.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include <CLI/CLI.hpp>

#include "sim/render/render.h"

namespace tof::app {

glm::dvec3 parse_vec3(const std::vector<double>& v, const char* option) {
  if (v.size() != 3) throw std::invalid_argument(std::string(option) + ": expected X,Y,Z");
  return {v[0], v[1], v[2]};
}

void add_rig_options(CLI::App* sub, RigOptions& o) {
  sub->add_option("--rig", o.rig, "Sensor rig JSON (scenes/rigs/*.json)")->check(CLI::ExistingFile);
  sub->add_option("--width", o.width, "Image width in pixels (overrides the rig)");
  sub->add_option("--height", o.height, "Image height in pixels (overrides the rig)");
  sub->add_option("--spp", o.spp, "Samples per pixel (overrides the rig)");
  sub->add_option("--sampler", o.sampler,
                  "Random numbers of the path tracer: sobol (Owen-scrambled, the default) or independent "
                  "(overrides the rig; docs/rendering.md)")
      ->check(CLI::IsMember({"sobol", "independent"}));
  sub->add_option("--seed", o.seed_text,
                  "Random seed in [0, 2^64 - 1]; the same seed gives the same outputs for any --threads");
  sub->add_option("--threads", o.threads, "Worker threads (0 = all cores)");
}

void check_range(const std::optional<int>& v, const char* option, long long lo, long long hi) {
  if (v && (*v < lo || *v > hi))
    throw std::invalid_argument(std::string(option) + ": expected an integer in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], got " + std::to_string(*v));
}

Rig rig_with_overrides(const RigOptions& o) {
  check_range(o.width, "--width", 1, 16384);
  check_range(o.height, "--height", 1, 16384);
  check_range(o.spp, "--spp", 1, render::kMaxSpp);
  check_range(o.threads, "--threads", 0, 4096);
  o.seed();  // refuses an out-of-range --seed before any work
  Rig rig = o.rig.empty() ? Rig{} : camera::load_rig(o.rig);
  if (o.width) rig.width = *o.width;
  if (o.height) rig.height = *o.height;
  if (o.spp) rig.render.spp = *o.spp;
  if (!o.sampler.empty()) {
    if (o.sampler != "sobol" && o.sampler != "independent")
      throw std::invalid_argument("--sampler: expected sobol or independent, got '" + o.sampler + "'");
    rig.render.sampler = o.sampler == "sobol" ? render::RenderSampler::Sobol : render::RenderSampler::Independent;
  }
  return rig;
}

RenderJob make_render_job(const RenderOptions& o) {
  check_range(o.max_bounces, "--max-bounces", 1, 1024);
  check_range(o.phase_steps, "--phase-steps", 3, sensor::kMaxPhaseSteps);
  check_range(o.bins, "--bins", 1, render::kMaxBins);
  for (std::size_t i = 0; i < o.frequencies.size(); ++i)
    if (!(o.frequencies[i] > 0 && o.frequencies[i] <= render::kMaxFrequencyHz))
      throw std::invalid_argument("--frequencies: value " + std::to_string(i + 1) + " (" +
                                  fmt::format("{}", o.frequencies[i]) + "): expected a frequency in (0, 1e13] Hz");
  if (!o.baseline.empty()) {
    const glm::dvec3 b = parse_vec3(o.baseline, "--baseline");
    for (int i = 0; i < 3; ++i)
      if (!(std::abs(b[i]) <= render::kMaxBaselineM))
        throw std::invalid_argument("--baseline: expected offsets in [-1000, 1000] m, got " + fmt::format("{}", b[i]));
  }
  if (o.yfov && !(*o.yfov > 0 && *o.yfov < 180))
    throw std::invalid_argument("--yfov: expected an angle in (0, 180) degrees");
  RenderJob job;
  job.scene_path = o.scene;
  job.out_dir = o.out;
  job.rig = rig_with_overrides(o);
  Rig& rig = job.rig;
  if (o.max_bounces) rig.render.max_bounces = *o.max_bounces;
  if (o.phase_steps) {
    rig.lockin.phase_steps = *o.phase_steps;
    rig.lockin.phase_offsets.clear();
  }
  if (!o.frequencies.empty()) {
    rig.frequencies_hz = o.frequencies;
    if (!rig.lockin.phase_offsets.empty() && rig.lockin.phase_offsets.size() != o.frequencies.size())
      rig.lockin.phase_offsets.clear();  // the rig's per-frequency offsets no longer apply
  }
  if (!o.baseline.empty()) rig.emitter.baseline_m = parse_vec3(o.baseline, "--baseline");
  validate(rig);
  job.seed = o.seed();
  job.threads = o.threads.value_or(0);
  job.transient = rig.render.transient;  // the rig's histogram, overridden by the options
  job.transient.enabled = job.transient.enabled || o.transient || !o.t_start.empty() || !o.bin_width.empty() || o.bins;
  if (o.transient_format != "dense" && o.transient_format != "sparse" && o.transient_format != "both")
    throw std::invalid_argument("--transient-format: expected dense, sparse or both, got '" + o.transient_format + "'");
  job.transient_format = o.transient_format == "sparse" ? TransientFormat::Sparse
                         : o.transient_format == "both" ? TransientFormat::Both
                                                        : TransientFormat::Dense;
  auto length_option = [](const std::string& text, const char* option) {
    try {
      return parse_path_length(text);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string(option) + ": " + e.what());
    }
  };
  if (!o.t_start.empty()) {
    job.transient.start_m = length_option(o.t_start, "--t-start");
    if (!(job.transient.start_m >= 0 && job.transient.start_m <= 1e9))
      throw std::invalid_argument(
          "--t-start: expected a path length in [0, 1e9] m (or the time it takes light), got '" + o.t_start + "'");
  }
  if (!o.bin_width.empty()) {
    job.transient.bin_width_m = length_option(o.bin_width, "--bin-width");
    if (!(job.transient.bin_width_m >= render::kMinBinWidthM && job.transient.bin_width_m <= 1e9))
      throw std::invalid_argument(
          "--bin-width: expected a bin width in [1e-6, 1e9] m of path length (3.3 fs and up), got '" + o.bin_width +
          "'");
  }
  if (o.bins) job.transient.bins = *o.bins;
  if (!o.camera_position.empty() || !o.camera_target.empty()) {
    CameraSpec c = rig.camera.value_or(CameraSpec{});
    if (o.camera_position.empty() || o.camera_target.empty())
      throw std::invalid_argument("--camera-position and --camera-target go together");
    c.position = parse_vec3(o.camera_position, "--camera-position");
    c.target = parse_vec3(o.camera_target, "--camera-target");
    if (o.yfov) {
      c.yfov_deg = *o.yfov;
      rig.yfov_deg = *o.yfov;  // the command line's lens replaces the rig's (docs/formats.md)
    }
    job.camera_override = c;
  }
  const bool noise_knob =
      o.max_seconds || o.noise_percentile || o.noise_window_bins || o.max_spp || !o.noise_channel.empty();
  if (noise_knob && !o.noise_target)
    throw std::invalid_argument(
        "--noise-channel, --noise-window-bins, --noise-percentile, --max-spp and --max-seconds go with --noise-target");
  if (o.noise_target) {
    render::NoiseTargetSettings t;
    t.relative_noise = *o.noise_target;
    t.channel = o.noise_channel;
    t.window_bins = o.noise_window_bins.value_or(t.window_bins);
    t.percentile = o.noise_percentile.value_or(t.percentile);
    t.max_spp = o.max_spp.value_or(t.max_spp);
    t.max_seconds = o.max_seconds.value_or(t.max_seconds);
    try {
      t.validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--noise-target: ") + e.what());
    }
    job.noise_target = t;
    job.transient.enabled = true;
  }
  job.write_exr = !o.no_exr;
  return job;
}

}  // namespace tof::app
