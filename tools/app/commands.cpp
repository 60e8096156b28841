#include "tools/app/commands.h"

#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "sim/render/bench.h"
#include "sim/scene/gltf_loader.h"
#include "tools/app/eval.h"
#include "tools/app/progress.h"
#include "tools/app/render_job.h"
#include "tools/app/rig.h"
#include "tools/app/solve_job.h"
#include "tools/app/units.h"

#ifndef TOF_GIT_COMMIT
#define TOF_GIT_COMMIT "unknown"
#endif

namespace tof::app {
namespace {

glm::dvec3 parse_vec3(const std::vector<double>& v, const char* option) {
  if (v.size() != 3) throw std::invalid_argument(std::string(option) + ": expected X,Y,Z");
  return {v[0], v[1], v[2]};
}

struct RenderOptions {
  std::string scene, rig, out;
  std::optional<int> width, height, spp, threads, max_bounces, phase_steps;
  std::vector<double> frequencies;
  std::uint64_t seed = 1;
  bool transient = false;
  std::string t_start, bin_width;
  int bins = 0;
  std::vector<double> camera_position, camera_target, baseline;
  std::optional<double> yfov;
  bool no_exr = false;
};

void run_render(const RenderOptions& o) {
  RenderJob job;
  job.scene_path = o.scene;
  job.out_dir = o.out;
  job.rig = o.rig.empty() ? Rig{} : load_rig(o.rig);
  Rig& rig = job.rig;
  if (o.width) rig.width = *o.width;
  if (o.height) rig.height = *o.height;
  if (o.spp) rig.render.spp = *o.spp;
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
  job.seed = o.seed;
  job.threads = o.threads.value_or(0);
  job.transient = rig.render.transient;  // the rig's histogram, overridden by the options
  job.transient.enabled = job.transient.enabled || o.transient || !o.t_start.empty() || !o.bin_width.empty() || o.bins > 0;
  if (!o.t_start.empty()) job.transient.start_m = parse_path_length(o.t_start);
  if (!o.bin_width.empty()) job.transient.bin_width_m = parse_path_length(o.bin_width);
  if (o.bins > 0) job.transient.bins = o.bins;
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

  ProgressBar bar("render");
  const auto summary = run_render_job(job, [&](std::int64_t d, std::int64_t t) { bar.update(d, t); });
  bar.finish();
  const auto& st = summary.stats;
  std::printf("rendered %s: %dx%d, %d spp, %zu frequencies, camera from %s, emitter %s\n", o.scene.c_str(),
              summary.width, summary.height, rig.render.spp, rig.frequencies_hz.size(), summary.camera_source.c_str(),
              summary.emitter_source.c_str());
  std::printf("%.2f s, %.3g rays/s (%llu camera, %llu extension, %llu shadow); outputs in %s\n", st.seconds,
              (st.camera_rays + st.extension_rays + st.shadow_rays) / std::max(st.seconds, 1e-9),
              static_cast<unsigned long long>(st.camera_rays), static_cast<unsigned long long>(st.extension_rays),
              static_cast<unsigned long long>(st.shadow_rays), o.out.c_str());
}

struct BenchOptions {
  std::string scene = "scenes/default.gltf", rig;
  std::optional<int> width, height, spp, threads;
  std::uint64_t seed = 1;
};

// tof bench render: path tracer throughput against a pure Embree loop on the same BVH, both
// measured in this run (a benchmark prints ratios; it never asserts a speed).
void run_bench_render(const BenchOptions& o) {
  Rig rig = o.rig.empty() ? Rig{} : load_rig(o.rig);
  if (o.width) rig.width = *o.width;
  if (o.height) rig.height = *o.height;
  if (o.spp) rig.render.spp = *o.spp;
  validate(rig);
  const scene::Scene scene = scene::load_gltf(o.scene);
  const Viewpoint view = resolve_viewpoint(scene, rig, std::nullopt);
  render::RenderSettings rs = render_settings(rig);
  rs.seed = o.seed;
  rs.threads = o.threads.value_or(0);
  const render::BenchResult b = render::bench_render(scene, view.camera, view.emitter, rs);
  const auto& st = b.render;
  std::printf("bench render: %s, %dx%d, %d spp, %zu frequencies, threads %s\n", o.scene.c_str(), rig.width,
              rig.height, rig.render.spp, rig.frequencies_hz.size(),
              rs.threads == 0 ? "all" : std::to_string(rs.threads).c_str());
  std::printf("  path tracer : %8.3f s  %10.4g samples/s  %10.4g rays/s (%llu camera, %llu extension, %llu shadow)\n",
              st.seconds, b.samples_per_second, b.render_rays_per_second,
              static_cast<unsigned long long>(st.camera_rays), static_cast<unsigned long long>(st.extension_rays),
              static_cast<unsigned long long>(st.shadow_rays));
  std::printf("  pure Embree : %8.3f s  %10s            %10.4g rays/s (%llu rays, same BVH, random rays)\n",
              b.embree_seconds, "", b.embree_rays_per_second, static_cast<unsigned long long>(b.embree_rays));
  std::printf("  ratio       : path tracer rays/s / Embree rays/s = %.3f\n", b.ratio);
}

struct SolveOptions {
  std::string input, out, method = "mpencil", K = "1", criterion = "mdl";
  int K_max = 4;
  std::optional<double> sigma, lambda, range_min, range_max;
  std::optional<int> oversampling, max_iterations;
  int threads = 0;
};

void run_solve(const SolveOptions& o) {
  SolveJob job;
  job.input = o.input;
  job.out_dir = o.out;
  job.threads = o.threads;
  auto& s = job.settings;
  const auto method = solvers::parse_method(o.method);
  if (!method) throw std::invalid_argument("--method: unknown method '" + o.method + "' (valid: " + solvers::method_names() + ")");
  s.method = *method;
  if (o.K == "auto") {
    s.auto_K = true;
  } else {
    try {
      std::size_t used = 0;
      s.K = std::stoi(o.K, &used);
      if (used != o.K.size()) throw std::invalid_argument("trailing characters");
    } catch (const std::exception&) {
      throw std::invalid_argument("--K: expected a positive integer or 'auto', got '" + o.K + "'");
    }
  }
  s.K_max = o.K_max;
  const auto crit = solvers::parse_criterion(o.criterion);
  if (!crit) throw std::invalid_argument("--criterion: expected mdl, aic or threshold, got '" + o.criterion + "'");
  s.criterion = *crit;
  if (o.sigma) s.noise_sigma = *o.sigma;
  if (o.lambda) s.lasso_lambda = *o.lambda;
  if (o.range_min) s.range_min = *o.range_min;
  if (o.range_max) s.range_max = *o.range_max;
  if (o.oversampling) s.oversampling = *o.oversampling;
  if (o.max_iterations) s.max_iterations = *o.max_iterations;
  const SolveSummary sum = run_solve_job(job);
  std::fputs(format_summary(job, sum).c_str(), stdout);
}

}  // namespace

const char* version_string() { return TOF_GIT_COMMIT; }

void add_commands(CLI::App& app) {
  auto bo = std::make_shared<BenchOptions>();
  auto* bench = app.add_subcommand("bench", "Benchmarks (speed measurements, printed as ratios)");
  bench->require_subcommand(1);
  auto* br = bench->add_subcommand("render", "Path tracer throughput against a pure Embree loop on the same BVH");
  br->add_option("scene", bo->scene, "glTF scene (default scenes/default.gltf)")->check(CLI::ExistingFile);
  br->add_option("--rig", bo->rig, "Sensor rig JSON")->check(CLI::ExistingFile);
  br->add_option("--width", bo->width, "Image width");
  br->add_option("--height", bo->height, "Image height");
  br->add_option("--spp", bo->spp, "Samples per pixel");
  br->add_option("--threads", bo->threads, "Worker threads (0 = all cores)");
  br->add_option("--seed", bo->seed, "Random seed");
  br->callback([bo] { run_bench_render(*bo); });

  auto ro = std::make_shared<RenderOptions>();
  auto* render = app.add_subcommand("render", "Render a glTF scene for a rig: phasors, transient, frames, range");
  render->add_option("scene", ro->scene, "glTF 2.0 scene (.gltf or .glb)")->required()->check(CLI::ExistingFile);
  render->add_option("--out", ro->out, "Output folder (created)")->required();
  render->add_option("--rig", ro->rig, "Sensor rig JSON (scenes/rigs/*.json)")->check(CLI::ExistingFile);
  render->add_option("--width", ro->width, "Image width in pixels (overrides the rig)");
  render->add_option("--height", ro->height, "Image height in pixels (overrides the rig)");
  render->add_option("--frequencies", ro->frequencies, "Modulation frequencies in Hz, comma separated")
      ->delimiter(',');
  render->add_option("--phase-steps", ro->phase_steps, "Phase steps Q per frequency, offsets 2 pi q / Q");
  render->add_flag("--transient", ro->transient, "Also store the time histogram (transient.npy)");
  render->add_option("--t-start", ro->t_start, "First histogram bin: a time (ps, ns) or a path length (m, mm)");
  render->add_option("--bin-width", ro->bin_width, "Histogram bin width: a time (10ps) or a path length (3mm)");
  render->add_option("--bins", ro->bins, "Number of histogram bins");
  render->add_option("--spp", ro->spp, "Samples per pixel (overrides the rig)");
  render->add_option("--max-bounces", ro->max_bounces, "Scattering events per path (1 = direct only)");
  render->add_option("--seed", ro->seed, "Random seed; the same seed gives the same outputs for any --threads");
  render->add_option("--threads", ro->threads, "Worker threads (0 = all cores)");
  render->add_option("--camera-position", ro->camera_position, "Camera position X,Y,Z in metres (with --camera-target)")
      ->delimiter(',');
  render->add_option("--camera-target", ro->camera_target, "Point the camera looks at, X,Y,Z")->delimiter(',');
  render->add_option("--yfov", ro->yfov, "Vertical field of view in degrees for --camera-position");
  render->add_option("--baseline", ro->baseline, "Emitter offset from the camera centre X,Y,Z (camera frame, m)")
      ->delimiter(',');
  render->add_flag("--no-exr", ro->no_exr, "Write .npy arrays only");
  render->callback([ro] { run_render(*ro); });

  auto so = std::make_shared<SolveOptions>();
  auto* solve = app.add_subcommand("solve", "Multi-return solvers over every pixel of a measurement");
  solve->add_option("input", so->input, "A tof render folder, or measurements.json + measurements.npy (docs/formats.md)")
      ->required();
  solve->add_option("--out", so->out, "Output folder")->required();
  solve->add_option("--method", so->method, "One of " + solvers::method_names())->capture_default_str();
  solve->add_option("--K", so->K, "Returns per pixel, or 'auto' (model-order selection per pixel)")->capture_default_str();
  solve->add_option("--K-max", so->K_max, "Largest K for --K auto")->capture_default_str();
  solve->add_option("--criterion", so->criterion, "Model order for --K auto: mdl, aic, threshold")->capture_default_str();
  solve->add_option("--sigma", so->sigma, "Noise std of the complex measurement (E|e|^2 = sigma^2), if known");
  solve->add_option("--lambda", so->lambda, "LASSO weight (default: automatic, reported)");
  solve->add_option("--oversampling", so->oversampling, "OMP/LASSO range grid oversampling");
  solve->add_option("--range-min", so->range_min, "OMP/LASSO grid start, metres");
  solve->add_option("--range-max", so->range_max, "OMP/LASSO grid end, metres (default c / 2 df)");
  solve->add_option("--max-iterations", so->max_iterations, "Iterative methods' iteration cap");
  solve->add_option("--threads", so->threads, "Worker threads (0 = all cores); results do not depend on it");
  solve->callback([so] { run_solve(*so); });

  auto dir = std::make_shared<std::string>();
  auto* eval = app.add_subcommand("eval", "Range error of a render folder against its ground truth");
  eval->add_option("dir", *dir, "Output folder of tof render")->required()->check(CLI::ExistingDirectory);
  eval->callback([dir] {
    const EvalReport r = evaluate_range(*dir);
    std::fputs(format_table(r).c_str(), stdout);
    write_eval(r);
  });
}

}  // namespace tof::app
