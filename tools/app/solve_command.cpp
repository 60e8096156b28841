// `tof solve`: options -> SolveJob (tools/app/solve_job.h), then the summary.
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
#include "tools/app/solve_job.h"

namespace tof::app {
namespace {

// The options bind straight to the job (SolveJob = solvers::SolveOptions + files); only --K and
// --criterion, which are words, are translated after parsing, so that their errors follow
// CLI11's own (a missing INPUT is reported first).
struct SolveCommand {
  SolveJob job;
  std::string K = "1", criterion = "mdl";
};

void run_solve(SolveCommand& c) {
  set_K_and_criterion(c.job, c.K, c.criterion);
  const SolveSummary sum = run_solve_job(c.job);
  std::fputs(format_summary(c.job, sum).c_str(), stdout);
}

}  // namespace

void add_solve_command(CLI::App& app) {
  auto c = std::make_shared<SolveCommand>();
  SolveJob& j = c->job;
  solvers::SolverSettings& s = j.settings;
  auto* solve = app.add_subcommand("solve", "Multi-return solvers over every pixel of a measurement");
  solve->add_option("input", j.input, "A tof render folder, or measurements.json + measurements.npy (docs/formats.md)")
      ->required();
  solve->add_option("--out", j.out_dir, "Output folder")->required();
  std::string method_help;  // from the solvers' registry: name (measurement kinds it takes)
  for (const solvers::MethodInfo& mi : solvers::methods()) {
    method_help += (method_help.empty() ? "One of " : ", ") + std::string(mi.name) + " (";
    for (std::size_t i = 0; i < mi.kinds.size(); ++i)
      method_help += (i ? ", " : "") + std::string(kind_name(mi.kinds[i]));
    method_help += ")";
  }
  solve->add_option("--method", j.method, method_help)->capture_default_str();
  solve
      ->add_option("--subspace", j.subspace,
                   "slo: method on the Fourier coefficients (mpencil, cadzow, esprit, prony, nls)")
      ->capture_default_str();
  solve->add_option("--code", j.code_file, "Correlation code file from `tof calibrate` (replaces the input's phi-hat)")
      ->check(CLI::ExistingFile);
  solve->add_flag("--rho", j.fli_rho, "fli: also fit the direct reflection rho");
  solve->add_option("--tau-min", j.fli_tau_min, "fli: shortest lifetime searched, s");
  solve->add_option("--tau-max", j.fli_tau_max, "fli: longest lifetime searched, s");
  solve->add_option("--unwrap", j.unwrap, "unwrap: lattice (ML Chinese remainder) or freenect2 (Kinect v2 baseline)")
      ->capture_default_str();
  solve->add_flag("--no-subsurface{false}", j.transient_subsurface, "transient: never fit the exponential tail");
  solve->add_option("--K", c->K, "Returns per pixel, or 'auto' (model-order selection per pixel)")
      ->capture_default_str();
  solve->add_option("--K-max", s.K_max, "Largest K for --K auto")->capture_default_str();
  solve->add_option("--criterion", c->criterion, "Model order for --K auto: mdl, aic, threshold")
      ->capture_default_str();
  solve->add_option("--sigma", s.noise_sigma, "Noise std of the complex measurement (E|e|^2 = sigma^2), if known");
  solve->add_option("--lambda", s.lasso_lambda, "LASSO weight (default: automatic, reported)");
  solve->add_option("--oversampling", s.oversampling, "OMP/LASSO range grid oversampling");
  solve->add_option("--range-min", s.range_min, "OMP/LASSO grid start, metres");
  solve->add_option("--range-max", s.range_max, "OMP/LASSO grid end, metres (default c / 2 df)");
  solve->add_option("--max-iterations", s.max_iterations, "Iterative methods' iteration cap");
  solve->add_option("--threads", j.threads, "Worker threads (0 = all cores); results do not depend on it");
  solve->callback([c] { run_solve(*c); });
}

}  // namespace tof::app
