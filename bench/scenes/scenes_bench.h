// `tof bench scenes`: the end-to-end scoreboard (docs/results.md). Every seed scene
// (docs/scenes.md) is rendered with its rig by run_render_job (the code behind `tof render`),
// solved with every method that applies to its measurement kind by run_solve_job (`tof solve`)
// and scored by evaluate_solve (`tof eval EST TRUTH`): the direct return (estimate 0) against
// range_gt.npy, every return against returns_gt.npy / returns_count.npy. Two CSVs (columns in docs/results.md and
// scenes_bench_columns()):
//   scoreboard.csv  one row per scene x rig x method x K: direct-return and every-return range
//                   error, ok rate, amplitude error, measured time; rows of methods that do not
//                   apply carry the reason in `skipped`;
//   continuous.csv  continuous multipath (cornell-corner, wax-slab re-rendered at 19 uniform
//                   frequencies n x 10 MHz, where the K-sparse model is wrong): direct-return
//                   error against K = 1..4 per method, and the per-pixel k that --K auto picks.
// Both written atomically (temporary name + rename), plus scenes_meta.csv (mode, seed, machine
// load, wall times). Accuracy columns are deterministic from the seed for any thread count
// (the renderer and the solvers are); timing columns are measurements.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace tof::app {

struct ScenesBenchOptions {
  std::string out_dir = "out/bench-scenes";  // the CSVs
  std::string work_dir;                      // renders and solver outputs; "" = out_dir/work
  std::string scenes_dir = "scenes";         // <scene>.gltf and rigs/<scene>.json
  bool quick = true;                         // quick: reduced resolution / spp / solved pixels; full: the rigs'
  std::uint64_t seed = 1;
  int threads = 0;                // 0 = all cores
  std::vector<std::string> only;  // scene names; empty = all seven
  // Test hooks (hidden options): cap the rendered pixels and the solved pixels per method
  // (0 = the mode's values), reuse finished renders of the same settings.
  int max_render_pixels = 0;
  int max_solve_pixels = 0;
  bool reuse_renders = false;
  bool continuous = true;  // also the continuous-multipath experiment
};

// Runs the benchmark, prints progress and the scoreboard table to `log`. Returns 0 on success,
// 1 when a name in `only` is unknown (nothing is run), 2 when a CSV cannot be written. A scene
// whose render fails is reported (rows with `skipped` = the error) and the others still run.
int run_scenes_bench(const ScenesBenchOptions& opt, std::ostream& log);

// The scene names accepted in `only`, in run order.
std::vector<std::string> scenes_bench_scenes();

// Header rows of scoreboard.csv and continuous.csv (the documented columns, in order).
std::string scoreboard_csv_header();
std::string continuous_csv_header();

}  // namespace tof::app
