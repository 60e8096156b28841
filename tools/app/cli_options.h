// What several sub-commands share: the rig options (--rig, --width, --height, --spp, --seed,
// --threads) and the range checks that name the option. Each sub-command has its own file
// (tools/app/*_command.cpp) and registers itself on the CLI11 app; add_commands calls them all.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "camera/rig.h"
#include "tools/app/render_job.h"
#include "tools/app/units.h"

namespace CLI {
class App;
}

namespace tof::app {

using camera::Rig;

// X,Y,Z from a comma-separated option; std::invalid_argument naming `option` otherwise.
glm::dvec3 parse_vec3(const std::vector<double>& v, const char* option);

// Options every rendering command shares (render, bench render): one block, one helper.
struct RigOptions {
  std::string rig;
  std::optional<int> width, height, spp, threads;
  std::string sampler;  // "" = the rig's
  std::string seed_text = "1";
  std::uint64_t seed() const { return parse_seed(seed_text, "--seed"); }
};

void add_rig_options(CLI::App* sub, RigOptions& o);

// `tof render`'s options (also what tof.render takes from Python, by the same names).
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
  // --noise-target P and its knobs (render::NoiseTargetSettings; unset: the struct's defaults).
  std::optional<double> noise_target, max_seconds, noise_percentile;
  std::optional<int> noise_window_bins, max_spp;
  std::string noise_channel;
};

// The render job of `options` (rig, overrides, histogram, camera), checked with errors that name
// the option; out_dir and write_exr from the options, no note or progress.
RenderJob make_render_job(const RenderOptions& options);

// An integer option's range, checked where it enters so that the error names the option.
void check_range(const std::optional<int>& v, const char* option, long long lo, long long hi);

// The rig file with the shared overrides applied (not yet validated).
Rig rig_with_overrides(const RigOptions& o);

// The sub-commands, one file each.
void add_render_command(CLI::App& app);
void add_solve_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_calibrate_command(CLI::App& app);
void add_budget_command(CLI::App& app);
void add_bench_commands(CLI::App& app);
void add_video_commands(CLI::App& app);
void add_dataset_command(CLI::App& app);

}  // namespace tof::app
