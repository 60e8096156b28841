#include "tools/app/solve_job.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <filesystem>
#include <map>
#include <new>
#include <stdexcept>
#include <variant>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "tof/solvers/return_status.h"
#include "tools/app/eval.h"
#include "tools/app/version.h"
#include "tools/io/atomic_file.h"
#include "tools/io/measurement_io.h"
#include "tools/io/npy.h"

namespace tof::app {
namespace fs = std::filesystem;

namespace {

nlohmann::json settings_json(const SolveJob& job) {
  const solvers::SolverSettings& s = job.settings;
  // The multi-return method that ran on the values: the method itself, slo's --subspace, or
  // none (fli, transient and unwrap have their own fits).
  nlohmann::json inner = nullptr;
  if (solvers::parse_method(job.method))
    inner = job.method;
  else if (job.method == "slo")
    inner = job.subspace;
  return {{"method", job.method},
          {"inner_method", inner},
          {"K", s.auto_K ? nlohmann::json("auto") : nlohmann::json(s.K)},
          {"K_max", s.K_max},
          {"criterion", std::string(solvers::criterion_name(s.criterion))},
          {"oversampling", s.oversampling},
          {"lasso_lambda", s.lasso_lambda},
          {"max_iterations", s.max_iterations},
          {"tolerance", s.tolerance},
          {"noise_sigma", s.noise_sigma},
          {"range_min_m", s.range_min},
          {"range_max_m", s.range_max},
          {"max_condition", s.max_condition},
          {"code_file", job.code_file}};
}

// What `tof eval` needs to recompute the model (and its Cramer-Rao bound) without the input.
nlohmann::json measurement_json(const Measurement& m) {
  nlohmann::json j = io::kind_fields_json(m);
  j.update({{"source", m.source},
            {"height", m.H},
            {"width", m.W},
            {"values_per_pixel", m.S},
            {"units", m.units},
            {"noise_sigma", m.noise_sigma}});
  return j;
}

// solve.json /parameters: the settings the method actually used (null when it reports none).
nlohmann::json parameters_json(const std::vector<solvers::Parameter>& params) {
  if (params.empty()) return nullptr;
  nlohmann::json j;
  for (const auto& p : params) std::visit([&](const auto& v) { j[p.name] = v; }, p.value);
  return j;
}

// solve.json /return_status: what the per-return flags mean, the criteria's numbers, the
// window and noise source they used, and how many returns carry each flag.
nlohmann::json return_status_json(const solvers::Solution& r, const SolveSummary& sum) {
  nlohmann::json j;
  j["codes"] = {{"0", "ok"},
                {"1", "below the noise floor: matched-filter SNR < " + fmt::format("{}", solvers::kReturnMinSnr)},
                {"2", "outside the range window"},
                {"4", "unresolved: a neighbour closer than " + fmt::format("{}", solvers::kReturnResolveFactor) +
                          " combined Cramer-Rao stds"},
                {"8", "noise checks not made (noise std unknown, or no bound for the method)"},
                {"16", "the pixel's status is ill-conditioned, below the noise floor or invalid"},
                {"255", "no return in this slot"}};
  j["range_window_m"] = {r.return_range_lo, r.return_range_hi};
  j["noise_sigma_source"] =
      r.return_sigma_source.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.return_sigma_source);
  j["counts"] = sum.return_flag_counts;
  return j;
}

// solve.json (docs/formats.md, "Solver output").
nlohmann::json solve_json(const SolveJob& job, const Measurement& d, const solvers::Solution& r,
                          const SolveSummary& sum) {
  const bool lasso = job.method == "lasso";
  nlohmann::json meta;
  meta["format"] = "tof-solve";
  meta["format_version"] = 2;
  meta["commit"] = version_string();
  meta["input"] = d.source;
  meta["width"] = d.W;
  meta["height"] = d.H;
  meta["kind"] = kind_name(d.kind);
  meta["method"] = job.method;
  if (d.kind == MeasurementKind::Phasor) meta["frequencies_hz"] = d.frequencies_hz;
  meta["measurement"] = measurement_json(d);
  meta["settings"] = settings_json(job);
  meta["parameters"] = parameters_json(r.parameters);
  meta["K_max"] = r.K_max;
  meta["seconds"] = sum.seconds;
  meta["seconds_per_pixel"] = sum.seconds / std::max<std::size_t>(1, static_cast<std::size_t>(d.H) * d.W);
  nlohmann::json codes, counts;
  for (int s = 0; s < 5; ++s) {
    const std::string name(solvers::status_name(static_cast<solvers::Status>(s)));
    codes[std::to_string(s)] = name;
    counts[name] = sum.status_counts[s];
  }
  meta["status_codes"] = codes;
  meta["status_counts"] = counts;
  nlohmann::json reasons = nlohmann::json::object();
  for (int si = 1; si < 5; ++si)
    if (sum.status_counts[si] > 0)
      reasons[std::string(solvers::status_name(static_cast<solvers::Status>(si)))] = sum.status_reasons[si];
  meta["status_reasons"] = reasons;
  meta["arrays"] = {{"ranges.npy", "(H,W,K_max) float32 metres, sorted, zero beyond k"},
                    {"amplitudes.npy", "(H,W,K_max) complex64 a_k of M(f) = sum a_k exp(-j 4 pi f r_k / c)"},
                    {"k.npy", "(H,W) uint8 returns found"},
                    {"status.npy", "(H,W) uint8 status code (status_codes)"},
                    {"residual.npy", "(H,W) float32 ||M - model||_2"},
                    {"condition.npy", "(H,W) float32 condition number of the fitted Vandermonde columns"},
                    {"return_status.npy", "(H,W,K_max) uint8 per-return flags (return_status)"}};
  if (lasso) meta["arrays"]["lambda.npy"] = "(H,W) float32 LASSO weight used";
  meta["return_status"] = return_status_json(r, sum);
  for (const auto& e : r.extras) meta["arrays"][e.name] = e.doc;
  if (sum.has_gt) {
    nlohmann::json g{{"pixels", sum.gt_pixels}, {"surface_pixels", sum.surface_pixels}};
    if (sum.gt_pixels > 0) {
      g["rmse_m"] = sum.first_return_rmse;
      g["median_abs_m"] = sum.first_return_median;
    } else {
      g["rmse_m"] = nullptr;
      g["median_abs_m"] = nullptr;
      g["why"] = "no pixel scored: " + sum.why_not_scored;
    }
    meta["first_return_vs_range_gt"] = g;
  }
  return meta;
}

}  // namespace

SolveSummary run_solve_job(const SolveJob& job) {
  // Option errors first, before any file is read.
  if (const std::string err = solvers::method_error(job.method); !err.empty()) throw std::invalid_argument(err);
  Measurement d = io::read_measurements(job.input);
  if (!job.code_file.empty()) io::apply_code_file(d, job.code_file);
  SolveSummary sum;
  sum.source = d.source;
  sum.kind = kind_name(d.kind);
  sum.H = d.H;
  sum.W = d.W;
  sum.F = d.S;

  const auto t0 = std::chrono::steady_clock::now();
  solvers::Solution r = solvers::solve(d, job);
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.run_status == solvers::RunStatus::OutOfMemory) throw std::bad_alloc();
  if (!r.ok()) throw std::invalid_argument(r.message);
  const std::size_t npix = static_cast<std::size_t>(d.H) * d.W, K = r.K_max;

  sum.K_max = r.K_max;
  std::vector<float> ranges(npix * K), residual(npix), condition(npix), lambda(npix);
  std::vector<std::complex<float>> amps(npix * K);
  std::vector<std::uint8_t> status(npix);
  for (std::size_t i = 0; i < npix * K; ++i) {
    ranges[i] = static_cast<float>(r.ranges[i]);
    amps[i] = std::complex<float>(r.amplitudes[i]);
  }
  std::map<std::string, std::size_t> reason_counts[5];
  for (std::size_t i = 0; i < npix; ++i) {
    residual[i] = static_cast<float>(r.residual[i]);
    condition[i] = static_cast<float>(r.condition[i]);
    lambda[i] = static_cast<float>(r.lambda[i]);
    status[i] = static_cast<std::uint8_t>(r.status[i]);
    const std::size_t si = std::min<std::size_t>(status[i], 4);
    ++sum.status_counts[si];
    if (si != 0) ++reason_counts[si][r.reason[i] ? r.reason[i] : std::string(solvers::status_meaning(r.status[i]))];
  }
  std::array<std::size_t, 256> per_flag{};  // named once per flag value, not once per return
  for (const std::uint8_t f : r.return_status) ++per_flag[f];
  for (int f = 0; f < 256; ++f)
    if (per_flag[f] > 0 && f != solvers::kReturnAbsent)
      sum.return_flag_counts[solvers::return_flag_names(static_cast<std::uint8_t>(f))] = per_flag[f];
  for (int si = 1; si < 5; ++si)
    for (const auto& [why, n] : reason_counts[si])
      sum.status_reasons[si] += (sum.status_reasons[si].empty() ? "" : "; ") + why + " (" + std::to_string(n) + ")";

  // Against ground truth: the first (nearest) return is the direct one for a camera whose
  // emitter sits at the lens (every other path is longer). One scoring with `tof eval`.
  if (d.range_gt) {
    sum.has_gt = true;
    const FirstReturnScore sc = score_first_return(ranges, r.k, K, *d.range_gt);
    sum.gt_pixels = sc.stats.pixels;
    sum.surface_pixels = sc.surface_pixels;
    sum.first_return_rmse = sc.stats.rmse;
    sum.first_return_median = sc.stats.median_abs;
    sum.why_not_scored = sc.why_none;
  }

  io::ensure_directory(job.out_dir);
  auto path = [&](const std::string& name) { return (fs::path(job.out_dir) / name).string(); };
  const std::size_t H = d.H, W = d.W;
  io::write_npy(path("ranges.npy"), {H, W, K}, ranges);
  io::write_npy(path("amplitudes.npy"), {H, W, K}, amps);
  io::write_npy(path("k.npy"), {H, W}, r.k);
  io::write_npy(path("status.npy"), {H, W}, status);
  io::write_npy(path("residual.npy"), {H, W}, residual);
  io::write_npy(path("condition.npy"), {H, W}, condition);
  io::write_npy(path("return_status.npy"), {H, W, K}, r.return_status);
  const bool lasso = job.method == "lasso";
  if (lasso) io::write_npy(path("lambda.npy"), {H, W}, lambda);
  for (const auto& e : r.extras) io::write_npy(path(e.name), e.shape, e.data);

  io::write_file_atomic(path("solve.json"), solve_json(job, d, r, sum).dump(2) + "\n");
  return sum;
}

std::string format_summary(const SolveJob& job, const SolveSummary& s) {
  std::string out = fmt::format(
      "solved {} ({}): {}x{} pixels, {} values each, method {}, K {}\n", s.source, s.kind, s.W, s.H, s.F, job.method,
      job.settings.auto_K
          ? fmt::format("auto ({}, max {})", solvers::criterion_name(job.settings.criterion), job.settings.K_max)
          : std::to_string(job.settings.K));
  const std::size_t npix = static_cast<std::size_t>(s.H) * s.W;
  out += fmt::format("{:.3f} s ({:.3g} s/pixel)\n", s.seconds, s.seconds / std::max<std::size_t>(1, npix));
  out += "status:";
  for (int i = 0; i < 5; ++i)
    if (s.status_counts[i] > 0)
      out += fmt::format(" {} {}", solvers::status_name(static_cast<solvers::Status>(i)), s.status_counts[i]);
  out += "\n";
  for (int i = 1; i < 5; ++i)
    if (s.status_counts[i] > 0)
      out += fmt::format("  {}: {}\n", solvers::status_name(static_cast<solvers::Status>(i)), s.status_reasons[i]);
  if (!s.return_flag_counts.empty()) {
    out += "returns (return_status.npy):";
    for (const auto& [flags, n] : s.return_flag_counts) out += fmt::format(" {} {}", flags, n);
    out += "\n";
  }
  if (s.has_gt && s.gt_pixels > 0)
    out += fmt::format("first return against range_gt: RMSE {:.3f} mm, median |e| {:.3f} mm over {} pixels\n",
                       s.first_return_rmse * 1e3, s.first_return_median * 1e3, s.gt_pixels);
  else if (s.has_gt)
    out += fmt::format("first return against range_gt: no pixel scored ({})\n", s.why_not_scored);
  out += fmt::format("outputs in {}\n", job.out_dir);
  return out;
}

void set_K_and_criterion(SolveJob& job, const std::string& K, const std::string& criterion) {
  solvers::SolverSettings& s = job.settings;
  if (K == "auto") {
    s.auto_K = true;
  } else {
    try {
      std::size_t used = 0;
      s.K = std::stoi(K, &used);
      if (used != K.size()) throw std::invalid_argument("trailing characters");
    } catch (const std::exception&) {
      throw std::invalid_argument("--K: expected a positive integer or 'auto', got '" + K + "'");
    }
  }
  const auto crit = solvers::parse_criterion(criterion);
  if (!crit) throw std::invalid_argument("--criterion: expected mdl, aic or threshold, got '" + criterion + "'");
  s.criterion = *crit;
}

}  // namespace tof::app
