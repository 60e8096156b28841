// Experiments `stability_separation`, `stability_amplitude`, `stability_order` (stability
// maps) on one phasor configuration: N = 19 uniform frequencies 20..200 MHz
// (df = 10 MHz, bandwidth B = 180 MHz), resolution cell c / (2 B) = 0.833 m, unambiguous range
// R = c / (2 df) = 14.99 m. Noise CN(0, sigma^2) with SNR = 1 / sigma^2 per sample, i.e. the
// SNR of the strongest return (amplitude 1). Methods: prony, mpencil, esprit, cadzow, omp,
// lasso, nls with default settings and the true K (unless stated), noise level not given.
//
// Success of a trial: the pixel was not refused (below-noise-floor / invalid-input), returned
// the returns it was asked for, and every matched return is within the tolerance
//   tol = 0.25 min(separation, c / 2B)     (separation map; 0.25 c / 2B elsewhere).
// Breakdown thresholds (`<experiment>_breakdown.csv`): the lowest SNR from which on (all larger
// SNRs of the grid) the success rate stays >= 0.9; the smallest separation / amplitude ratio
// from which on (all larger values) it stays >= 0.9. Empty value: never reached.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bench_util.h"
#include "tof/conventions.h"
#include "tof/solvers/solve.h"

namespace tof::bench::detail {

namespace {

using namespace tof::solvers;

constexpr int kN = 19;
constexpr double kDf = 10e6, kF0 = 20e6;
constexpr double kSuccess = 0.9;
const double kR = kSpeedOfLight / (2 * kDf);
const double kCell = kSpeedOfLight / (2 * (kN - 1) * kDf);

const std::vector<Method>& methods() {
  static const std::vector<Method> m = {Method::Prony, Method::MPencil, Method::Esprit, Method::Cadzow,
                                        Method::Omp,   Method::Lasso,   Method::Nls};
  return m;
}

std::vector<int> snr_grid() {
  std::vector<int> s;
  for (int v = 0; v <= 60; v += 5) s.push_back(v);
  return s;
}

int trials(const Ctx& ctx) { return ctx.opt.quick ? 40 : 400; }

struct Cell {
  double success = 0, answered = 0, flagged = 0, rmse = -1;
};

// Runs every method on `trials` pixels; returns per method the rates (success per trial from
// `ok`, which receives the result and the trial index).
template <class Make, class Ok>
std::vector<Cell> run_cell(const Ctx& ctx, const std::vector<PixelSolver>& solvers, int K, int n, Make make, Ok ok) {
  const std::vector<double> f = uniform_frequencies(kF0, kDf, kN);
  std::vector<std::vector<cd>> data(n);
  std::vector<std::vector<double>> truth(n);
  parallel_trials(n, [&](int t) { make(t, data[t], truth[t]); });
  std::vector<Cell> out;
  for (const PixelSolver& s : solvers) {
    std::vector<int> succ(n, 0), ans(n, 0), flag(n, 0);
    std::vector<double> se(n, -1);
    parallel_trials(n, [&](int t) {
      const PixelResult r = s.solve(data[t]);
      flag[t] = r.status != Status::Ok;
      ans[t] = answered(r, K);
      succ[t] = ok(r, truth[t]);
      if (ans[t]) {
        double sum = 0;
        const auto e = match_errors(r.ranges, truth[t], kR);
        for (double v : e) sum += v * v;
        se[t] = e.empty() ? -1 : sum / e.size();
      }
    });
    Cell c;
    double sum = 0;
    int ns = 0;
    for (int t = 0; t < n; ++t) {
      c.success += succ[t];
      c.answered += ans[t];
      c.flagged += flag[t];
      if (se[t] >= 0) {
        sum += se[t];
        ++ns;
      }
    }
    c.success /= n;
    c.answered /= n;
    c.flagged /= n;
    if (ns) c.rmse = std::sqrt(sum / ns);
    out.push_back(c);
  }
  return out;
}

std::vector<PixelSolver> make_solvers(int K, bool auto_K = false) {
  std::vector<PixelSolver> s;
  for (Method m : methods()) {
    SolverSettings st;
    st.method = m;
    st.K = K;
    st.auto_K = auto_K;
    st.K_max = 5;
    s.emplace_back(uniform_frequencies(kF0, kDf, kN), st);
  }
  return s;
}

bool within(const PixelResult& r, const std::vector<double>& truth, int want, double tol) {
  if (r.status == Status::BelowNoiseFloor || r.status == Status::InvalidInput || r.K < want) return false;
  for (double e : match_errors(r.ranges, truth, kR))
    if (e > tol) return false;
  return true;
}

// Lowest index i such that rate[j] >= kSuccess for all j >= i (grid sorted from worst to best
// condition); -1 when rate.back() < kSuccess.
int threshold_index(const std::vector<double>& rate) {
  int i = static_cast<int>(rate.size());
  while (i > 0 && rate[i - 1] >= kSuccess) --i;
  return i == static_cast<int>(rate.size()) ? -1 : i;
}

// Concatenation by append (GCC 12 warns falsely, -Wrestrict, on "literal" + std::string).
template <class... A>
std::string cat(const A&... a) {
  std::string s;
  (s.append(a), ...);
  return s;
}

void progress(const Ctx& ctx, const std::string& what, const std::vector<Cell>& c) {
  std::string s = cat("  ", what, " success:");
  for (std::size_t i = 0; i < c.size(); ++i)
    s += cat(" ", std::string(method_name(methods()[i])), "=", num(c[i].success));
  ctx.log << s << "\n" << std::flush;
}

}  // namespace

bool run_stability_separation(const Ctx& ctx) {
  constexpr std::uint64_t kExpId = 3;
  const std::vector<double> seps = {2, 1.5, 1, 0.8, 0.6, 0.5, 0.4, 0.3, 0.2, 0.15, 0.1};  // cells
  const std::vector<int> snrs = snr_grid();
  const int n = trials(ctx);
  const auto solvers = make_solvers(2);
  Csv csv(ctx.opt.out_dir, "stability_separation.csv",
          {"method", "snr_db", "separation_cells", "separation_m", "tolerance_m", "trials", "success_rate",
           "answered_rate", "flagged_rate", "rmse_m"});
  const std::size_t M = methods().size();
  // rate[m][sep][snr]
  std::vector<std::vector<std::vector<double>>> rate(
      M, std::vector<std::vector<double>>(seps.size(), std::vector<double>(snrs.size())));
  for (std::size_t si = 0; si < snrs.size(); ++si)
    for (std::size_t pi = 0; pi < seps.size(); ++pi) {
      const double sep = seps[pi] * kCell, tol = 0.25 * std::min(seps[pi], 1.0) * kCell;
      const double sigma = std::pow(10.0, -snrs[si] / 20.0);
      const auto f = uniform_frequencies(kF0, kDf, kN);
      const auto cells = run_cell(
          ctx, solvers, 2, n,
          [&](int t, std::vector<cd>& d, std::vector<double>& truth) {
            Rng rng(stream_seed(ctx.opt.seed, kExpId, si * 100 + pi, t));
            const double c = rng.uniform(0.1 * kR, 0.9 * kR);
            truth = {c - sep / 2, c + sep / 2};
            d = phasor_data(f, truth, {cd(1, 0), cd(1, 0)});
            add_complex_noise(d, sigma, rng);
          },
          [&](const PixelResult& r, const std::vector<double>& truth) { return within(r, truth, 2, tol); });
      for (std::size_t m = 0; m < M; ++m) {
        rate[m][pi][si] = cells[m].success;
        csv.row({std::string(method_name(methods()[m])), std::to_string(snrs[si]), num(seps[pi]), num(sep), num(tol),
                 std::to_string(n), num(cells[m].success), num(cells[m].answered), num(cells[m].flagged),
                 num_or_empty(cells[m].rmse, cells[m].rmse >= 0)});
      }
      if (pi == 2 || pi + 1 == seps.size())
        progress(ctx, cat("snr=", std::to_string(snrs[si]), " dB sep=", num(seps[pi]), " cell"), cells);
    }
  Csv bd(ctx.opt.out_dir, "stability_separation_breakdown.csv", {"method", "quantity", "condition", "value"});
  ctx.log << "\n  breakdown (success >= 0.9 from there on):\n";
  for (std::size_t m = 0; m < M; ++m) {
    const std::string name(method_name(methods()[m]));
    std::string line = cat("  ", name, ": breakdown SNR (dB) per separation:");
    for (std::size_t pi = 0; pi < seps.size(); ++pi) {
      const int i = threshold_index(rate[m][pi]);
      bd.row(
          {name, "breakdown_snr_db", cat("separation_cells=", num(seps[pi])), i >= 0 ? std::to_string(snrs[i]) : ""});
      line += cat(" ", num(seps[pi]), ":", i >= 0 ? std::to_string(snrs[i]) : std::string("-"));
    }
    ctx.log << line << "\n";
    for (std::size_t si = 0; si < snrs.size(); ++si) {
      std::vector<double> r;  // worst (smallest separation) to best
      for (std::size_t pi = seps.size(); pi-- > 0;) r.push_back(rate[m][pi][si]);
      const int i = threshold_index(r);
      bd.row({name, "min_separation_cells", cat("snr_db=", std::to_string(snrs[si])),
              i >= 0 ? num(seps[seps.size() - 1 - i]) : ""});
    }
  }
  return csv.commit(ctx.log) && bd.commit(ctx.log);
}

bool run_stability_amplitude(const Ctx& ctx) {
  constexpr std::uint64_t kExpId = 4;
  const std::vector<double> ratios = {1, 0.5, 0.3, 0.2, 0.1, 0.05, 0.03, 0.02, 0.01, 0.005, 0.002, 0.001};
  const std::vector<int> snrs = snr_grid();
  const int n = trials(ctx);
  const double sep = kCell, tol = 0.25 * kCell;
  const auto solvers = make_solvers(2);
  Csv csv(ctx.opt.out_dir, "stability_amplitude.csv",
          {"method", "snr_db", "amplitude_ratio", "separation_m", "tolerance_m", "trials", "success_rate",
           "answered_rate", "flagged_rate", "rmse_m"});
  const std::size_t M = methods().size();
  std::vector<std::vector<std::vector<double>>> rate(
      M, std::vector<std::vector<double>>(ratios.size(), std::vector<double>(snrs.size())));
  const auto f = uniform_frequencies(kF0, kDf, kN);
  for (std::size_t si = 0; si < snrs.size(); ++si)
    for (std::size_t ai = 0; ai < ratios.size(); ++ai) {
      const double sigma = std::pow(10.0, -snrs[si] / 20.0);
      const auto cells = run_cell(
          ctx, solvers, 2, n,
          [&](int t, std::vector<cd>& d, std::vector<double>& truth) {
            Rng rng(stream_seed(ctx.opt.seed, kExpId, si * 100 + ai, t));
            const double c = rng.uniform(0.1 * kR, 0.9 * kR);
            truth = {c - sep / 2, c + sep / 2};
            const bool weak_first = rng.uniform() < 0.5;  // the weak return is nearer or farther
            d = phasor_data(f, truth, weak_first ? std::vector<cd>{ratios[ai], 1.0} : std::vector<cd>{1.0, ratios[ai]});
            add_complex_noise(d, sigma, rng);
          },
          [&](const PixelResult& r, const std::vector<double>& truth) { return within(r, truth, 2, tol); });
      for (std::size_t m = 0; m < M; ++m) {
        rate[m][ai][si] = cells[m].success;
        csv.row({std::string(method_name(methods()[m])), std::to_string(snrs[si]), num(ratios[ai]), num(sep), num(tol),
                 std::to_string(n), num(cells[m].success), num(cells[m].answered), num(cells[m].flagged),
                 num_or_empty(cells[m].rmse, cells[m].rmse >= 0)});
      }
      if (ai == 4 || ai + 1 == ratios.size())
        progress(ctx, cat("snr=", std::to_string(snrs[si]), " dB ratio=", num(ratios[ai])), cells);
    }
  Csv bd(ctx.opt.out_dir, "stability_amplitude_breakdown.csv", {"method", "quantity", "condition", "value"});
  for (std::size_t m = 0; m < M; ++m) {
    const std::string name(method_name(methods()[m]));
    for (std::size_t ai = 0; ai < ratios.size(); ++ai) {
      const int i = threshold_index(rate[m][ai]);
      bd.row(
          {name, "breakdown_snr_db", cat("amplitude_ratio=", num(ratios[ai])), i >= 0 ? std::to_string(snrs[i]) : ""});
    }
    std::string line = cat("  ", name, ": smallest amplitude ratio per SNR:");
    for (std::size_t si = 0; si < snrs.size(); ++si) {
      std::vector<double> r;
      for (std::size_t ai = ratios.size(); ai-- > 0;) r.push_back(rate[m][ai][si]);
      const int i = threshold_index(r);
      const std::string v = i >= 0 ? num(ratios[ratios.size() - 1 - i]) : "";
      bd.row({name, "min_amplitude_ratio", cat("snr_db=", std::to_string(snrs[si])), v});
      line += cat(" ", std::to_string(snrs[si]), ":", v.empty() ? std::string("-") : v);
    }
    ctx.log << line << "\n";
  }
  return csv.commit(ctx.log) && bd.commit(ctx.log);
}

bool run_stability_order(const Ctx& ctx) {
  constexpr std::uint64_t kExpId = 5;
  const std::vector<int> snrs = {10, 20, 30, 40};
  const int n = trials(ctx), max_true = 4, max_assumed = 5;
  const double tol = 0.25 * kCell, amps[4] = {1.0, 0.7, 0.5, 0.35};
  Csv csv(ctx.opt.out_dir, "stability_order.csv",
          {"method", "snr_db", "true_K", "assumed_K", "trials", "success_rate", "k_correct_rate", "mean_k_found",
           "flagged_rate"});
  const auto f = uniform_frequencies(kF0, kDf, kN);
  std::vector<std::vector<PixelSolver>> solvers;  // index 0: auto (MDL, K_max 5); 1..5 fixed K
  solvers.push_back(make_solvers(1, true));
  for (int k = 1; k <= max_assumed; ++k) solvers.push_back(make_solvers(k));
  for (std::size_t si = 0; si < snrs.size(); ++si)
    for (int kt = 1; kt <= max_true; ++kt) {
      const double sigma = std::pow(10.0, -snrs[si] / 20.0);
      std::vector<std::vector<cd>> data(n);
      std::vector<std::vector<double>> truth(n);
      parallel_trials(n, [&](int t) {
        Rng rng(stream_seed(ctx.opt.seed, kExpId, si * 100 + kt, t));
        truth[t] = draw_separated(rng, kt, 0, kR, kCell, kR);
        data[t] = phasor_data(f, truth[t], std::vector<cd>(amps, amps + kt));
        add_complex_noise(data[t], sigma, rng);
      });
      for (int ka = 0; ka <= max_assumed; ++ka)
        for (std::size_t m = 0; m < methods().size(); ++m) {
          const PixelSolver& s = solvers[ka][m];
          std::vector<int> succ(n), kc(n), kf(n), fl(n);
          parallel_trials(n, [&](int t) {
            const PixelResult r = s.solve(data[t]);
            kf[t] = r.K;
            kc[t] = r.K == kt;
            fl[t] = r.status != Status::Ok;
            // fixed K: every matched return (all true ones when ka >= kt, all estimates else)
            // within tol; auto: the right K and every return within tol.
            succ[t] =
                ka == 0 ? (r.K == kt && within(r, truth[t], kt, tol)) : within(r, truth[t], std::min(ka, kt), tol);
          });
          double sr = 0, kr = 0, km = 0, fr = 0;
          for (int t = 0; t < n; ++t) {
            sr += succ[t];
            kr += kc[t];
            km += kf[t];
            fr += fl[t];
          }
          csv.row({std::string(method_name(methods()[m])), std::to_string(snrs[si]), std::to_string(kt),
                   ka == 0 ? "auto" : std::to_string(ka), std::to_string(n), num(sr / n), num(kr / n), num(km / n),
                   num(fr / n)});
          if (ka == 0 && m == 1) {
            char buf[160];
            std::snprintf(buf, sizeof buf,
                          "  snr=%d dB true K=%d: auto-K (MDL) picks the right K in %.0f %% (mpencil)\n", snrs[si], kt,
                          100 * kr / n);
            ctx.log << buf << std::flush;
          }
        }
    }
  return csv.commit(ctx.log);
}

}  // namespace tof::bench::detail
