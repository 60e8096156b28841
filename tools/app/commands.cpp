#include "tools/app/commands.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "sim/render/bench.h"
#include "sim/scene/gltf_loader.h"
#include "tools/app/bench_scenes.h"
#include "tools/app/calibrate_job.h"
#include "tools/app/dataset.h"
#include "tools/app/eval.h"
#include "tools/app/eval_solve.h"
#include "tools/app/progress.h"
#include "tools/app/render_job.h"
#include "tools/app/rig.h"
#include "tools/app/solve_job.h"
#include "tools/app/units.h"
#include "tools/app/video_commands.h"

#ifdef TOF_HAVE_SOLVERS_BENCH
#include "solvers_bench.h"
#endif

namespace tof::app {
namespace {

glm::dvec3 parse_vec3(const std::vector<double>& v, const char* option) {
  if (v.size() != 3) throw std::invalid_argument(std::string(option) + ": expected X,Y,Z");
  return {v[0], v[1], v[2]};
}

// Options every rendering command shares (render, bench render): one block, one helper.
struct RigOptions {
  std::string rig;
  std::optional<int> width, height, spp, threads;
  std::string seed_text = "1";
  std::uint64_t seed() const { return parse_seed(seed_text, "--seed"); }
};

void add_rig_options(CLI::App* sub, RigOptions& o) {
  sub->add_option("--rig", o.rig, "Sensor rig JSON (scenes/rigs/*.json)")->check(CLI::ExistingFile);
  sub->add_option("--width", o.width, "Image width in pixels (overrides the rig)");
  sub->add_option("--height", o.height, "Image height in pixels (overrides the rig)");
  sub->add_option("--spp", o.spp, "Samples per pixel (overrides the rig)");
  sub->add_option("--seed", o.seed_text, "Random seed in [0, 2^64 - 1]; the same seed gives the same outputs for any --threads");
  sub->add_option("--threads", o.threads, "Worker threads (0 = all cores)");
}

// An integer option's range, checked where it enters so that the error names the option.
void check_range(const std::optional<int>& v, const char* option, long long lo, long long hi) {
  if (v && (*v < lo || *v > hi))
    throw std::invalid_argument(std::string(option) + ": expected an integer in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], got " + std::to_string(*v));
}

// The rig file with the shared overrides applied (not yet validated).
Rig rig_with_overrides(const RigOptions& o) {
  check_range(o.width, "--width", 1, 16384);
  check_range(o.height, "--height", 1, 16384);
  check_range(o.spp, "--spp", 1, render::kMaxSpp);
  check_range(o.threads, "--threads", 0, 4096);
  o.seed();  // refuses an out-of-range --seed before any work
  Rig rig = o.rig.empty() ? Rig{} : load_rig(o.rig);
  if (o.width) rig.width = *o.width;
  if (o.height) rig.height = *o.height;
  if (o.spp) rig.render.spp = *o.spp;
  return rig;
}

struct RenderOptions : RigOptions {
  std::string scene, out;
  std::optional<int> max_bounces, phase_steps;
  std::vector<double> frequencies;
  bool transient = false;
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
      throw std::invalid_argument("--frequencies: value " + std::to_string(i + 1) + " (" + fmt::format("{}", o.frequencies[i]) +
                                  "): expected a frequency in (0, 1e13] Hz");
  if (!o.baseline.empty()) {
    const glm::dvec3 b = parse_vec3(o.baseline, "--baseline");
    for (int i = 0; i < 3; ++i)
      if (!(std::abs(b[i]) <= render::kMaxBaselineM))
        throw std::invalid_argument("--baseline: expected offsets in [-1000, 1000] m, got " + fmt::format("{}", b[i]));
  }
  if (o.yfov && !(*o.yfov > 0 && *o.yfov < 180)) throw std::invalid_argument("--yfov: expected an angle in (0, 180) degrees");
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
      throw std::invalid_argument("--t-start: expected a path length in [0, 1e9] m (or the time it takes light), got '" +
                                  o.t_start + "'");
  }
  if (!o.bin_width.empty()) {
    job.transient.bin_width_m = length_option(o.bin_width, "--bin-width");
    if (!(job.transient.bin_width_m >= render::kMinBinWidthM && job.transient.bin_width_m <= 1e9))
      throw std::invalid_argument("--bin-width: expected a bin width in [1e-6, 1e9] m of path length (3.3 fs and up), got '" +
                                  o.bin_width + "'");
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
  job.note = [](const std::string& line) { std::printf("%s\n", line.c_str()); std::fflush(stdout); };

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

struct BenchOptions : RigOptions {
  std::string scene = "scenes/default.gltf";
};

// tof bench render: path tracer throughput against a pure Embree loop on the same BVH, both
// measured in this run (a benchmark prints ratios; it never asserts a speed).
void run_bench_render(const BenchOptions& o) {
  Rig rig = rig_with_overrides(o);
  validate(rig);
  const scene::Scene scene = scene::load_gltf(o.scene);
  const Viewpoint view = resolve_viewpoint(scene, rig, std::nullopt);
  render::RenderSettings rs = render_settings(rig);
  rs.seed = o.seed();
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
  std::string input, out, method = "mpencil", K = "1", criterion = "mdl", subspace = "mpencil", code;
  int K_max = 4;
  std::optional<double> sigma, lambda, range_min, range_max, tau_min, tau_max;
  std::optional<int> oversampling, max_iterations;
  std::string unwrap = "lattice";
  bool rho = false, no_subsurface = false;
  int threads = 0;
};

void run_solve(const SolveOptions& o) {
  SolveJob job;
  job.input = o.input;
  job.out_dir = o.out;
  job.threads = o.threads;
  job.method = o.method;
  job.subspace = o.subspace;
  job.code_file = o.code;
  job.fli_rho = o.rho;
  if (o.tau_min) job.fli_tau_min = *o.tau_min;
  if (o.tau_max) job.fli_tau_max = *o.tau_max;
  job.transient_subsurface = !o.no_subsurface;
  job.unwrap = o.unwrap;
  auto& s = job.settings;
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

void add_commands(CLI::App& app) {
  add_video_commands(app);
  add_dataset_command(app);
  auto bo = std::make_shared<BenchOptions>();
  auto* bench = app.add_subcommand("bench", "Benchmarks (speed measurements, printed as ratios)");
  bench->require_subcommand(1);
  auto* br = bench->add_subcommand("render", "Path tracer throughput against a pure Embree loop on the same BVH");
  br->add_option("scene", bo->scene, "glTF scene (default scenes/default.gltf)")->check(CLI::ExistingFile);
  add_rig_options(br, *bo);
  br->callback([bo] { run_bench_render(*bo); });

  struct BenchSolversOptions {
    std::string out = "out/bench-solvers";
    bool full = false;
    std::uint64_t seed = 1;
    int threads = 0;
    std::vector<std::string> only;
  };
  auto bs = std::make_shared<BenchSolversOptions>();
  auto* bsc = bench->add_subcommand("solvers", "Solver speed and accuracy against the Cramer-Rao bound (CSV per experiment)");
  bsc->add_option("--out", bs->out, "Output folder for the CSVs")->capture_default_str();
  bsc->add_flag("--full", bs->full, "The papers' trial counts (default: quick)");
  bsc->add_option_function<std::string>(
      "--seed", [bs](const std::string& t) { bs->seed = parse_seed(t, "--seed"); },
      "Random seed in [0, 2^64 - 1] (accuracy columns are deterministic from it)");
  bsc->add_option("--threads", bs->threads, "Worker threads (0 = all cores)");
  bsc->add_option("--only", bs->only, "Run only these experiments");
  bsc->callback([bs] {
#ifdef TOF_HAVE_SOLVERS_BENCH
    tof::bench::SolversBenchOptions o;
    o.out_dir = bs->out;
    o.quick = !bs->full;
    o.seed = bs->seed;
    o.threads = bs->threads;
    o.only = bs->only;
    const int rc = tof::bench::run_solvers_bench(o, std::cout);
    if (rc == 1) {
      std::string names;
      for (const auto& n : tof::bench::solvers_bench_experiments()) names += (names.empty() ? "" : ", ") + n;
      throw std::invalid_argument("--only: unknown experiment (valid: " + names + ")");
    }
    if (rc != 0) throw std::runtime_error(bs->out + ": a benchmark CSV could not be written");
#else
    throw std::runtime_error("bench solvers: not in this build (solvers/bench is not part of the CMake build)");
#endif
  });

  // tof bench scenes: the end-to-end scoreboard (tools/app/bench_scenes.h).
  auto bn = std::make_shared<ScenesBenchOptions>();
  auto* bnc = bench->add_subcommand("scenes", "Seed scenes rendered, solved with every method and scored (scoreboard.csv, continuous.csv)");
  bnc->add_option("--out", bn->out_dir, "Output folder for the CSVs")->capture_default_str();
  bnc->add_option("--work", bn->work_dir, "Renders and solver outputs (default OUT/work)");
  bnc->add_option("--scenes", bn->scenes_dir, "Folder with <scene>.gltf and rigs/<scene>.json")->capture_default_str();
  bnc->add_flag("--full", [bn](std::int64_t) { bn->quick = false; }, "The rigs' resolution and spp, all pixels (default: quick)");
  bnc->add_option_function<std::string>(
      "--seed", [bn](const std::string& t) { bn->seed = parse_seed(t, "--seed"); },
      "Random seed in [0, 2^64 - 1] (accuracy columns are deterministic from it)");
  bnc->add_option("--threads", bn->threads, "Worker threads (0 = all cores)");
  bnc->add_option("--only", bn->only, "Only these scenes, comma separated")->delimiter(',');
  bnc->add_flag("--no-continuous", [bn](std::int64_t) { bn->continuous = false; }, "Skip the continuous-multipath experiment");
  bnc->add_option("--render-pixels", bn->max_render_pixels)->group("");  // test hooks
  bnc->add_option("--pixels", bn->max_solve_pixels)->group("");
  bnc->add_flag("--reuse-renders", bn->reuse_renders)->group("");
  bnc->callback([bn] {
    const int rc = run_scenes_bench(*bn, std::cout);
    if (rc == 1) {
      std::string names;
      for (const auto& n : scenes_bench_scenes()) names += (names.empty() ? "" : ", ") + n;
      throw std::invalid_argument("--only: unknown scene (valid: " + names + ")");
    }
    if (rc != 0) throw std::runtime_error(bn->out_dir + ": a CSV could not be written");
  });

  auto ro = std::make_shared<RenderOptions>();
  auto* render = app.add_subcommand("render", "Render a glTF scene for a rig: phasors, transient, frames, range");
  render->add_option("scene", ro->scene, "glTF 2.0 scene (.gltf or .glb)")->required()->check(CLI::ExistingFile);
  render->add_option("--out", ro->out, "Output folder (created)")->required();
  add_rig_options(render, *ro);
  render->add_option("--frequencies", ro->frequencies, "Modulation frequencies in Hz, comma separated")
      ->delimiter(',');
  render->add_option("--phase-steps", ro->phase_steps, "Phase steps Q per frequency, offsets 2 pi q / Q");
  render->add_flag("--transient", ro->transient, "Also store the time histogram (transient.npy)");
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

  auto so = std::make_shared<SolveOptions>();
  auto* solve = app.add_subcommand("solve", "Multi-return solvers over every pixel of a measurement");
  solve->add_option("input", so->input, "A tof render folder, or measurements.json + measurements.npy (docs/formats.md)")
      ->required();
  solve->add_option("--out", so->out, "Output folder")->required();
  std::string method_help;  // from the solvers' registry: name (measurement kinds it takes)
  for (const solvers::MethodInfo& mi : solvers::methods()) {
    method_help += (method_help.empty() ? "One of " : ", ") + std::string(mi.name) + " (";
    for (std::size_t i = 0; i < mi.kinds.size(); ++i) method_help += (i ? ", " : "") + std::string(kind_name(mi.kinds[i]));
    method_help += ")";
  }
  solve->add_option("--method", so->method, method_help)->capture_default_str();
  solve->add_option("--subspace", so->subspace, "slo: method on the Fourier coefficients (mpencil, cadzow, esprit, prony, nls)")
      ->capture_default_str();
  solve->add_option("--code", so->code, "Correlation code file from `tof calibrate` (replaces the input's phi-hat)")
      ->check(CLI::ExistingFile);
  solve->add_flag("--rho", so->rho, "fli: also fit the direct reflection rho");
  solve->add_option("--tau-min", so->tau_min, "fli: shortest lifetime searched, s");
  solve->add_option("--tau-max", so->tau_max, "fli: longest lifetime searched, s");
  solve->add_option("--unwrap", so->unwrap, "unwrap: lattice (ML Chinese remainder) or freenect2 (Kinect v2 baseline)")
      ->capture_default_str();
  solve->add_flag("--no-subsurface", so->no_subsurface, "transient: never fit the exponential tail");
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

  struct EvalOptions {
    std::string dir, truth;
    std::optional<double> sigma;
  };
  auto eo = std::make_shared<EvalOptions>();
  auto* eval = app.add_subcommand(
      "eval", "Errors against ground truth: of a render folder's four-bucket range (DIR), or of a `tof solve` "
              "output (EST_DIR TRUTH) per return, as ratios to the Cramer-Rao bound");
  eval->add_option("dir", eo->dir, "Output folder of tof render, or of tof solve (with TRUTH)")
      ->required()
      ->check(CLI::ExistingDirectory);
  eval->add_option("truth", eo->truth, "Render folder with the ground truth (range_gt.npy, returns_gt.npy)")
      ->check(CLI::ExistingDirectory);
  eval->add_option("--sigma", eo->sigma, "Noise std of one measurement value (default: the truth folder's noise_sigma.npy)");
  eval->callback([eo] {
    const bool solve_dir = std::filesystem::exists(std::filesystem::path(eo->dir) / "solve.json");
    if (solve_dir) {
      if (eo->truth.empty()) throw std::invalid_argument("eval: a tof solve folder needs TRUTH (the render folder)");
      const SolveEvalReport r = evaluate_solve(eo->dir, eo->truth, eo->sigma);
      std::fputs(format_table(r).c_str(), stdout);
      write_eval(r);
      return;
    }
    if (!eo->truth.empty() || eo->sigma)
      throw std::invalid_argument(eo->dir + ": TRUTH and --sigma apply to a tof solve folder (solve.json)");
    const EvalReport r = evaluate_range(eo->dir);
    std::fputs(format_table(r).c_str(), stdout);
    write_eval(r);
  });

  auto co = std::make_shared<CalibrateJob>();
  auto* cal = app.add_subcommand("calibrate",
                                 "Correlation function phi and phi-hat_m of a coded-ToF camera from a capture of one "
                                 "flat target at a known range (thesis 4.4.1)");
  cal->add_option("capture", co->input, "Correlation measurement: tof render folder or measurements pair")->required();
  cal->add_option("--range-m", co->range_m, "The target's range (half the optical path), metres")->required();
  cal->add_option("--out", co->out, "Code file to write (phi.json), read by tof solve --code")->required();
  cal->add_option("--harmonics", co->harmonics, "Omega (default: the capture's phi-hat size, else (N - 1) / 2)");
  cal->callback([co] {
    const CalibrateSummary c = run_calibrate_job(*co);
    std::printf("calibrated %s: %d pixels, N = %d samples, Omega = %d; gain %.6g, residual rms %.6g; wrote %s\n",
                co->input.c_str(), c.pixels, c.samples, c.harmonics, c.gain, c.residual, co->out.c_str());
  });
}

}  // namespace tof::app
