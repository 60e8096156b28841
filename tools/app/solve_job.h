// `tof solve`: run one multi-return method over every pixel of a measurement and write the
// per-pixel returns, status and diagnostics (docs/formats.md, "Solver output").
#pragma once

#include <string>

#include "tof/solvers/types.h"

namespace tof::app {

struct SolveJob {
  std::string input;   // render folder, measurements folder, or measurements .json/.npy
  std::string out_dir;
  solvers::SolverSettings settings;
  int threads = 0;     // 0 = all cores; results do not depend on it
};

struct SolveSummary {
  std::string source;
  int H = 0, W = 0, F = 0;
  double seconds = 0;
  std::size_t status_counts[5] = {0, 0, 0, 0, 0};
  bool has_gt = false;
  std::size_t gt_pixels = 0;
  double first_return_rmse = 0;    // metres, over pixels with a surface and K >= 1
  double first_return_median = 0;  // median |error|, metres
};

// Throws std::runtime_error / std::invalid_argument naming what is wrong (settings are
// validated by solvers::validate and reported with the option name).
SolveSummary run_solve_job(const SolveJob& job);

std::string format_summary(const SolveJob& job, const SolveSummary& s);

}  // namespace tof::app
