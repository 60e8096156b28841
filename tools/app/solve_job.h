// `tof solve`: run one method over every pixel of a measurement (any kind of measurements.h)
// and write the per-pixel returns, status and diagnostics (docs/formats.md, "Solver output").
#pragma once

#include <string>
#include <vector>

#include "tof/solvers/types.h"

namespace tof::app {

struct SolveJob {
  std::string input;   // render folder, measurements folder, or measurements .json/.npy
  std::string out_dir;
  // One of solvers::method_names() (phasor and correlation kinds), or "slo" (correlation:
  // the subspace method `subspace` on b_m), "fli" (phasor, correlation), "transient"
  // (time-series), "unwrap" (multi-frequency phasor, solvers/unwrap.h).
  std::string method = "mpencil";
  solvers::SolverSettings settings;  // settings.method is set from `method` / `subspace`
  std::string subspace = "mpencil";  // slo: prony, mpencil, esprit, cadzow or nls on b_m
  std::string code_file;             // correlation: phi / phi-hat from `tof calibrate`
  bool fli_rho = false;              // fli: fit rho != 0
  double fli_tau_min = 1e-10, fli_tau_max = 1e-6;
  bool transient_subsurface = true;  // transient: allow the exponential tail
  std::string unwrap = "lattice";    // unwrap: lattice or freenect2
  int threads = 0;     // 0 = all cores; results do not depend on it
};

struct SolveSummary {
  std::string source, kind;
  int H = 0, W = 0, F = 0;  // F: values per pixel (frequencies, samples or time bins)
  int K_max = 0;
  double seconds = 0;
  std::size_t status_counts[5] = {0, 0, 0, 0, 0};
  // Per status that occurred: "reason (count); reason (count)" (solve.json /status_reasons).
  std::string status_reasons[5];
  bool has_gt = false;
  std::size_t gt_pixels = 0;       // pixels scored (score_first_return, eval.h)
  std::size_t surface_pixels = 0;  // range_gt > 0
  double first_return_rmse = 0;    // metres, over the scored pixels
  double first_return_median = 0;  // median |error|, metres
  std::string why_not_scored;      // gt_pixels == 0: why
};

// Throws std::runtime_error / std::invalid_argument naming what is wrong (settings are
// validated by solvers::validate and reported with the option name).
SolveSummary run_solve_job(const SolveJob& job);

std::string format_summary(const SolveJob& job, const SolveSummary& s);

}  // namespace tof::app
