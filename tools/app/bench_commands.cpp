// `tof bench render | solvers | scenes`: the benchmarks' command wiring. A benchmark prints
// ratios measured in the same run; it never asserts a speed.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "bench/scenes/scenes_bench.h"
#include "bench/solvers/solvers_bench.h"
#include "sim/render/bench.h"
#include "sim/scene/gltf_loader.h"
#include "tools/app/cli_options.h"
#include "tools/app/render_job.h"
#include "tools/app/version.h"

namespace tof::app {
namespace {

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
  std::printf("bench render: %s, %dx%d, %d spp, %zu frequencies, threads %s\n", o.scene.c_str(), rig.width, rig.height,
              rig.render.spp, rig.frequencies_hz.size(), rs.threads == 0 ? "all" : std::to_string(rs.threads).c_str());
  std::printf("  path tracer : %8.3f s  %10.4g samples/s  %10.4g rays/s (%llu camera, %llu extension, %llu shadow)\n",
              st.seconds, b.samples_per_second, b.render_rays_per_second,
              static_cast<unsigned long long>(st.camera_rays), static_cast<unsigned long long>(st.extension_rays),
              static_cast<unsigned long long>(st.shadow_rays));
  std::printf("  pure Embree : %8.3f s  %10s            %10.4g rays/s (%llu rays, same BVH, random rays)\n",
              b.embree_seconds, "", b.embree_rays_per_second, static_cast<unsigned long long>(b.embree_rays));
  std::printf("  ratio       : path tracer rays/s / Embree rays/s = %.3f\n", b.ratio);

  // The sampler and the histogram, each against its baseline in this run (sim/render/bench.h).
  const render::SamplerTransientBench t = render::bench_sampler_transient(scene, view.camera, view.emitter, rs);
  std::printf(
      "sampler (relative variance per pixel from two seeds; total / direct / inter_reflection / "
      "phasor at the highest frequency):\n");
  for (const auto& [name, e] : {std::pair{"sobol", t.sobol}, std::pair{"independent", t.independent}})
    std::printf("  %-11s : %8.3f s  var %.3e / %.3e / %.3e / %.3e\n", name, e.seconds, e.total, e.direct, e.inter,
                e.phasor_high);
  std::printf(
      "  ratio       : (variance x time) independent / sobol = %.3f (total), %.3f (direct), %.3f "
      "(inter_reflection)\n",
      t.variance_time_ratio,
      t.sobol.direct > 0 ? t.independent.direct * t.independent.seconds / (t.sobol.direct * t.sobol.seconds) : 0,
      t.sobol.inter > 0 ? t.independent.inter * t.independent.seconds / (t.sobol.inter * t.sobol.seconds) : 0);
  std::printf("transient (sparse histogram, %d bins, %llu (pixel, bin) entries hold light):\n", t.transient_bins,
              static_cast<unsigned long long>(t.transient_entries));
  std::printf("  time        : %.3f s with, %.3f s without: ratio %.3f\n", t.transient_seconds, t.phasor_seconds,
              t.transient_time_ratio);
  std::printf("  result size : %.4g MB with, %.4g MB without: ratio %.3f\n", t.transient_bytes / 1e6,
              t.phasor_bytes / 1e6, t.transient_memory_ratio);
}

}  // namespace

void add_bench_commands(CLI::App& app) {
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
  auto* bsc =
      bench->add_subcommand("solvers", "Solver speed and accuracy against the Cramer-Rao bound (CSV per experiment)");
  bsc->add_option("--out", bs->out, "Output folder for the CSVs")->capture_default_str();
  bsc->add_flag("--full", bs->full, "The papers' trial counts (default: quick)");
  bsc->add_option_function<std::string>(
      "--seed", [bs](const std::string& t) { bs->seed = parse_seed(t, "--seed"); },
      "Random seed in [0, 2^64 - 1] (accuracy columns are deterministic from it)");
  bsc->add_option("--threads", bs->threads, "Worker threads (0 = all cores)");
  bsc->add_option("--only", bs->only, "Run only these experiments");
  bsc->callback([bs] {
    tof::bench::SolversBenchOptions o;
    o.out_dir = bs->out;
    o.quick = !bs->full;
    o.seed = bs->seed;
    o.threads = bs->threads;
    o.only = bs->only;
    o.commit = version_string();
    const int rc = tof::bench::run_solvers_bench(o, std::cout);
    if (rc == 1) {
      std::string names;
      for (const auto& n : tof::bench::solvers_bench_experiments()) names += (names.empty() ? "" : ", ") + n;
      throw std::invalid_argument("--only: unknown experiment (valid: " + names + ")");
    }
    if (rc != 0) throw std::runtime_error(bs->out + ": a benchmark CSV could not be written");
  });

  // tof bench scenes: the end-to-end scoreboard (bench/scenes/scenes_bench.h).
  auto bn = std::make_shared<ScenesBenchOptions>();
  auto* bnc = bench->add_subcommand(
      "scenes", "Seed scenes rendered, solved with every method and scored (scoreboard.csv, continuous.csv)");
  bnc->add_option("--out", bn->out_dir, "Output folder for the CSVs")->capture_default_str();
  bnc->add_option("--work", bn->work_dir, "Renders and solver outputs (default OUT/work)");
  bnc->add_option("--scenes", bn->scenes_dir, "Folder with <scene>.gltf and rigs/<scene>.json")->capture_default_str();
  bnc->add_flag(
      "--full", [bn](std::int64_t) { bn->quick = false; }, "The rigs' resolution and spp, all pixels (default: quick)");
  bnc->add_option_function<std::string>(
      "--seed", [bn](const std::string& t) { bn->seed = parse_seed(t, "--seed"); },
      "Random seed in [0, 2^64 - 1] (accuracy columns are deterministic from it)");
  bnc->add_option("--threads", bn->threads, "Worker threads (0 = all cores)");
  bnc->add_option("--only", bn->only, "Only these scenes, comma separated")->delimiter(',');
  bnc->add_flag(
      "--no-continuous", [bn](std::int64_t) { bn->continuous = false; }, "Skip the continuous-multipath experiment");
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
}

}  // namespace tof::app
