// Experiment `mse_snr`: thesis Fig. 4-2(a) (sec. 4.4.1). b_m = sum_k beta_k exp(-j w0 m t_k)
// (eq. 4.13), K = 3, N = 2 eta K + 1 (eta = 1..5), normalised delays t_k uniform in [0, 1)
// (one period; no minimum separation, as in the thesis), beta_k uniform in [0.5, 1], SNR from
// -10 to 38 dB in 2 dB steps, SNR = ||b||^2 / (N sigma^2) per pixel, CN(0, sigma^2) noise.
// Realised as the phasor model at f_m = m df, m = 1..N (df = 10 MHz; delay t = range / R,
// R = c / (2 df)), solved by PixelSolver with mpencil and cadzow. MSE of the normalised delays
// (matched circularly, errors in [0, 1/2]) averaged over returns and trials, in dB (the thesis'
// figure); also the median over trials of the per-trial squared error, which tracks the CRB
// (the mean is dominated by the draws with near-coincident delays, which no method resolves).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "bench_util.h"
#include "tof/conventions.h"
#include "tof/solvers/crb.h"
#include "tof/solvers/solve.h"

namespace tof::bench::detail {

using namespace tof::solvers;

bool run_mse_snr(const Ctx& ctx) {
  constexpr std::uint64_t kExpId = 2;
  constexpr int K = 3;
  const int trials = ctx.opt.quick ? 200 : 5000;
  const double df = 10e6, R = kSpeedOfLight / (2 * df);
  Csv csv(ctx.opt.out_dir, "mse_snr.csv",
          {"eta", "N", "K", "snr_db", "method", "trials", "answered_rate", "mse", "mse_db", "crb_mean_db",
           "crb_median_db", "median_se_db"});
  ctx.log << "  trials per point: " << trials << "\n";
  for (int eta = 1; eta <= 5; ++eta) {
    const int N = 2 * eta * K + 1;
    const std::vector<double> f = uniform_frequencies(df, df, N);  // m df, m = 1..N
    for (int snr = -10; snr <= 38; snr += 2) {
      std::vector<std::vector<cd>> data(trials);
      std::vector<std::vector<double>> truth(trials);
      std::vector<double> crb2(trials, -1);  // mean over k of CRB^2 (normalised), -1 singular
      parallel_trials(trials, [&](int t) {
        Rng rng(stream_seed(ctx.opt.seed, kExpId, eta * 1000 + (snr + 100), t));
        std::vector<double> r(K);
        std::vector<cd> a(K);
        for (int k = 0; k < K; ++k) r[k] = R * rng.uniform();
        for (int k = 0; k < K; ++k) a[k] = rng.uniform(0.5, 1.0);
        data[t] = phasor_data(f, r, a);
        double p = 0;
        for (const cd& v : data[t]) p += std::norm(v);
        const double sigma = std::sqrt(p / N / std::pow(10.0, snr / 10.0));
        add_complex_noise(data[t], sigma, rng);
        truth[t] = r;
        const std::vector<double> c = range_crb(f, r, a, sigma);
        if (!c.empty()) {
          double s = 0;
          for (double v : c) s += (v / R) * (v / R);
          crb2[t] = s / K;
        }
      });
      std::vector<double> finite;
      double crb_sum = 0;
      for (double v : crb2)
        if (v >= 0) {
          finite.push_back(v);
          crb_sum += v;
        }
      double crb_median = -1;
      if (!finite.empty()) {
        std::nth_element(finite.begin(), finite.begin() + finite.size() / 2, finite.end());
        crb_median = finite[finite.size() / 2];
      }
      for (Method m : {Method::MPencil, Method::Cadzow}) {
        SolverSettings s;
        s.method = m;
        s.K = K;
        const PixelSolver solver(f, s);
        std::vector<double> se(trials, -1);
        parallel_trials(trials, [&](int t) {
          const PixelResult r = solver.solve(data[t]);
          if (!answered(r, K)) return;
          double sum = 0;
          for (double e : match_errors(r.ranges, truth[t], R)) sum += (e / R) * (e / R);
          se[t] = sum / K;
        });
        double sum = 0;
        int n = 0;
        for (double v : se)
          if (v >= 0) {
            sum += v;
            ++n;
          }
        const double mse = n ? sum / n : -1;
        std::vector<double> ok;  // per-trial squared errors, for the median
        for (double v : se)
          if (v >= 0) ok.push_back(v);
        double med = -1;
        if (!ok.empty()) {
          std::nth_element(ok.begin(), ok.begin() + ok.size() / 2, ok.end());
          med = ok[ok.size() / 2];
        }
        csv.row({std::to_string(eta), std::to_string(N), std::to_string(K), std::to_string(snr),
                 std::string(method_name(m)), std::to_string(trials), num(double(n) / trials), num_or_empty(mse, n > 0),
                 num_or_empty(10 * std::log10(mse), n > 0 && mse > 0),
                 num_or_empty(10 * std::log10(crb_sum / finite.size()), !finite.empty() && crb_sum > 0),
                 num_or_empty(10 * std::log10(crb_median), crb_median > 0),
                 num_or_empty(10 * std::log10(med), med > 0)});
        if (snr % 12 == 2 || snr == 38) {
          char buf[160];
          std::snprintf(buf, sizeof buf,
                        "  eta=%d N=%-2d snr=%3d dB %-8s MSE %7.2f dB, median SE %7.2f dB (median CRB %7.2f dB)\n", eta,
                        N, snr, std::string(method_name(m)).c_str(), n && mse > 0 ? 10 * std::log10(mse) : 0.0,
                        med > 0 ? 10 * std::log10(med) : 0.0, crb_median > 0 ? 10 * std::log10(crb_median) : 0.0);
          ctx.log << buf << std::flush;
        }
      }
    }
  }
  return csv.commit(ctx.log);
}

}  // namespace tof::bench::detail
