// `tof render`: options -> RenderJob (tools/app/render_job.h), then a one-line summary.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "tools/app/cli_options.h"
#include "tools/app/progress.h"
#include "tools/app/render_job.h"

namespace tof::app {
namespace {

struct RenderOptions : RigOptions {
  std::string scene, out;
  std::optional<int> max_bounces, phase_steps;
  std::vector<double> frequencies;
  bool transient = false;
  std::string transient_format = "dense";
  std::string t_start, bin_width;
  std::optional<int> bins;
  std::vector<double> camera_position, camera_target, baseline;
  std::optional<double> yfov;
  bool no_exr = false;
};

void run_render(const RenderOptions& o) {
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
    if (o.yfov) c.yfov_deg = *o.yfov;
    job.camera_override = c;
  }
  job.write_exr = !o.no_exr;
  job.note = [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };

  ProgressBar bar("render");
  const auto summary = run_render_job(job, [&](std::int64_t d, std::int64_t t) { bar.update(d, t); });
  bar.finish();
  for (const std::string& w : summary.scene_warnings) std::fprintf(stderr, "tof: warning: %s\n", w.c_str());
  const auto& st = summary.stats;
  std::printf("rendered %s: %dx%d, %d spp, %zu frequencies, camera from %s, emitter %s\n", o.scene.c_str(),
              summary.width, summary.height, rig.render.spp, rig.frequencies_hz.size(), summary.camera_source.c_str(),
              summary.emitter_source.c_str());
  std::printf("%.2f s, %.3g rays/s (%llu camera, %llu extension, %llu shadow); outputs in %s\n", st.seconds,
              (st.camera_rays + st.extension_rays + st.shadow_rays) / std::max(st.seconds, 1e-9),
              static_cast<unsigned long long>(st.camera_rays), static_cast<unsigned long long>(st.extension_rays),
              static_cast<unsigned long long>(st.shadow_rays), o.out.c_str());
  if (summary.saturated_fraction >= 0)
    std::printf("saturated: %.3g %% of the pixels (warning above %.3g %%)\n", 100 * summary.saturated_fraction,
                100 * kSaturationWarnFraction);
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto ro = std::make_shared<RenderOptions>();
  auto* render = app.add_subcommand("render", "Render a glTF scene for a rig: phasors, transient, frames, range");
  render->add_option("scene", ro->scene, "glTF 2.0 scene (.gltf or .glb)")->required()->check(CLI::ExistingFile);
  render->add_option("--out", ro->out, "Output folder (created)")->required();
  add_rig_options(render, *ro);
  render->add_option("--frequencies", ro->frequencies, "Modulation frequencies in Hz, comma separated")->delimiter(',');
  render->add_option("--phase-steps", ro->phase_steps, "Phase steps Q per frequency, offsets 2 pi q / Q");
  render->add_flag("--transient", ro->transient, "Also store the time histogram (transient.npy)");
  render
      ->add_option("--transient-format", ro->transient_format,
                   "How the histogram is written: dense (transient.npy), sparse (transient_offsets/_bins/_values.npy, "
                   "only the bins that hold light) or both")
      ->check(CLI::IsMember({"dense", "sparse", "both"}));
  render->add_option("--t-start", ro->t_start, "First histogram bin: a time (ps, ns) or a path length (m, mm)");
  render->add_option("--bin-width", ro->bin_width, "Histogram bin width: a time (10ps) or a path length (3mm)");
  render->add_option("--bins", ro->bins, "Number of histogram bins");
  render->add_option("--max-bounces", ro->max_bounces, "Scattering events per path (1 = direct only)");
  render->add_option("--camera-position", ro->camera_position, "Camera position X,Y,Z in metres (with --camera-target)")
      ->delimiter(',');
  render->add_option("--camera-target", ro->camera_target, "Point the camera looks at, X,Y,Z")->delimiter(',');
  render->add_option("--yfov", ro->yfov, "Vertical field of view in degrees for --camera-position");
  render->add_option("--baseline", ro->baseline, "Emitter offset from the camera centre X,Y,Z (camera frame, m)")
      ->delimiter(',');
  render->add_flag("--no-exr", ro->no_exr, "Write .npy arrays only");
  render->callback([ro] { run_render(*ro); });
}

}  // namespace tof::app
