// The per-kind solver runs behind `tof solve` (solve_job.cpp dispatches, writes the files).
// Each returns a solvers::Result (ranges, amplitudes, k, status, residual, condition per
// pixel) plus method-specific arrays written beside the common ones.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tof/solvers/slo.h"
#include "tof/solvers/types.h"
#include "tools/app/measurements.h"
#include "tools/app/solve_job.h"

namespace tof::app {

struct ExtraArray {
  std::string name;                 // file name, e.g. "lifetime.npy"
  std::vector<std::size_t> shape;
  std::vector<float> data;
  std::string doc;                  // solve.json /arrays entry
};

struct Solved {
  solvers::Result result;
  std::vector<ExtraArray> extras;
  nlohmann::json parameters;        // method-specific settings actually used (solve.json)
};

// Phasor kind, methods of solvers::solve (four-bucket .. nls).
Solved solve_phasor(const Measurement& m, const solvers::SolverSettings& s);
// Correlation kind: SloSolver (thesis ch. 4) with s.method on b_m, or omp / lasso on the
// Toeplitz dictionary of the samples.
Solved solve_coded(const Measurement& m, const solvers::SolverSettings& s);
// Fluorescence lifetime and range (thesis ch. 6) on phasors or on the b_m of correlation data.
Solved solve_fli(const Measurement& m, const SolveJob& job);
// Parametric transient (thesis ch. 1 Example IV) on time-series; job.settings.K returns in all
// (the direct one plus K - 1 inter-reflections).
Solved solve_transient(const Measurement& m, const SolveJob& job);

// Multi-frequency phase unwrapping of one-return pixels (solvers/unwrap.h) on a phasor
// measurement with >= 2 frequencies: phase -arg M and amplitude |M| per frequency.
Solved solve_unwrap(const Measurement& m, const SolveJob& job);

// A solvers validation message "field: what" (types.h validate, PixelSolver::error,
// fli.h validate) as the user's terms: the `tof solve` option for a settings field
// ("--K: ..."), else the measurement source in front; an std::invalid_argument to throw.
std::invalid_argument settings_error(const std::string& message, const Measurement& m);

// The code of a correlation measurement in the solvers' form.
solvers::CorrelationCode correlation_code(const Measurement& m);
// M' of SloSolver (slo.h): the largest m with |phi_hat_j| >= ratio max_{j >= 1} |phi_hat_j|, j <= m.
int used_harmonics(const std::vector<std::complex<double>>& phi_hat, double ratio);

}  // namespace tof::app
