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

void run_render(const RenderOptions& o) {
  RenderJob job = make_render_job(o);
  const Rig& rig = job.rig;
  job.note = [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };

  ProgressBar bar("render");
  if (job.noise_target)
    job.on_noise_pass = [&bar](const render::NoisePass& p, const render::NoiseTargetSettings& t) {
      bar.restart("render (next pass)");
      std::printf("noise target %.3g: %d spp, noise %.3g (%d windows) after %.2f s\n", t.relative_noise, p.spp, p.noise,
                  p.counted, p.seconds);
      std::fflush(stdout);
    };
  const auto summary = run_render_job(job, [&](std::int64_t d, std::int64_t t) { bar.update(d, t); });
  bar.finish();
  for (const std::string& w : summary.scene_warnings) std::fprintf(stderr, "tof: warning: %s\n", w.c_str());
  const auto& st = summary.stats;
  if (summary.noise_target_line.size()) std::printf("%s\n", summary.noise_target_line.c_str());
  std::printf("rendered %s: %dx%d, %d spp, %zu frequencies, camera from %s, emitter %s\n", o.scene.c_str(),
              summary.width, summary.height, summary.spp, rig.frequencies_hz.size(), summary.camera_source.c_str(),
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
  render->add_option("--noise-target", ro->noise_target,
                     "Render the histogram in passes until its frame noise is at most P (relative, e.g. 0.1; "
                     "docs/rendering.md, Noise target); --spp is the first pass");
  render->add_option("--noise-channel", ro->noise_channel,
                     "Channel the noise target applies to (default inter_reflection, else total)");
  render->add_option("--noise-window-bins", ro->noise_window_bins, "Bins per frame window of the noise target (1)");
  render->add_option("--noise-percentile", ro->noise_percentile,
                     "Percentile of the frame noise over the windows holding light that must meet the target (90)");
  render->add_option("--max-spp", ro->max_spp, "Noise target: at most this many samples per pixel (16384)");
  render->add_option("--max-seconds", ro->max_seconds,
                     "Noise target: stop before a pass that would end later (0: none)");
  render->callback([ro] { run_render(*ro); });
}

}  // namespace tof::app
