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

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "tools/app/cli_options.h"
#include "tools/app/solve_job.h"

namespace tof::app {
namespace {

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

void add_solve_command(CLI::App& app) {
  auto so = std::make_shared<SolveOptions>();
  auto* solve = app.add_subcommand("solve", "Multi-return solvers over every pixel of a measurement");
  solve->add_option("input", so->input, "A tof render folder, or measurements.json + measurements.npy (docs/formats.md)")
      ->required();
  solve->add_option("--out", so->out, "Output folder")->required();
  solve->add_option("--method", so->method,
                    "One of " + solvers::method_names() +
                        " (phasor; all but four-bucket also correlation), slo (correlation), fli (phasor, correlation), transient (time-series), "
                        "unwrap (phasor, >= 2 frequencies)")
      ->capture_default_str();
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
}

}  // namespace tof::app
