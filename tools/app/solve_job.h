// `tof solve`: run one method over every pixel of a measurement (any kind of tof/measurement.h)
// and write the per-pixel returns, status and diagnostics (docs/formats.md, "Solver output").
#pragma once

#include <map>
#include <string>
#include <vector>

#include "tof/solvers/front_door.h"

namespace tof::app {

// The solver's options (method, K, subspace, fli bounds, unwrap mode, threads ...) are
// solvers::SolveOptions (front_door.h); the job adds the files.
struct SolveJob : solvers::SolveOptions {
  std::string input;  // render folder, measurements folder, or measurements .json/.npy
  std::string out_dir;
  std::string code_file;  // correlation: phi / phi-hat from `tof calibrate`
};

struct SolveSummary {
  std::string source, kind;
  int H = 0, W = 0, F = 0;  // F: values per pixel (frequencies, samples or time bins)
  int K_max = 0;
  double seconds = 0;
  std::size_t status_counts[5] = {0, 0, 0, 0, 0};
  // Per status that occurred: "reason (count); reason (count)" (solve.json /status_reasons).
  std::string status_reasons[5];
  // Returns per flag combination of return_status.npy ("ok", "below-noise", ...), absent slots
  // not counted.
  std::map<std::string, std::size_t> return_flag_counts;
  bool has_gt = false;
  std::size_t gt_pixels = 0;       // pixels scored (score_first_return, eval.h)
  std::size_t surface_pixels = 0;  // range_gt > 0
  double first_return_rmse = 0;    // metres, over the scored pixels
  double first_return_median = 0;  // median |error|, metres
  std::string why_not_scored;      // gt_pixels == 0: why
};

// Throws std::runtime_error / std::invalid_argument naming what is wrong (a refused
// solvers::solve's message: the option name or the measurement source, and what).
SolveSummary run_solve_job(const SolveJob& job);

// --K (a positive integer or "auto") and --criterion (mdl, aic, threshold) into the job's
// settings; std::invalid_argument naming the option otherwise. The words `tof solve` and
// tof.solve (Python) take.
void set_K_and_criterion(SolveJob& job, const std::string& K, const std::string& criterion);

std::string format_summary(const SolveJob& job, const SolveSummary& s);

}  // namespace tof::app
