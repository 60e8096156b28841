// Experiment `unwrap`: wrap-error rate of multi-frequency phase unwrapping
// against phasor noise, the lattice method against libfreenect2's Kinect v2 scheme (the
// baseline) on the same data: Kinect v2 frequencies 16, 80, 120 MHz (docs/sensor.md), one return
// per pixel at a range uniform over the combined unambiguous range, M(f) = a exp(-j 4 pi f r / c)
// plus CN(0, sigma^2) per frequency; phase = -arg M, amplitude |M| (the four-bucket outputs).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "bench_util.h"
#include "tof/conventions.h"
#include "tof/solvers/unwrap.h"

namespace tof::bench::detail {

using tof::solvers::Status;
using tof::solvers::UnwrapMethod;

bool run_unwrap(const Ctx& ctx) {
  constexpr std::uint64_t kExpId = 6;
  const std::vector<double> f = {16e6, 80e6, 120e6};
  const std::vector<double> sigmas = {0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4};
  // Amplitude sets: equal, and a weak 80 MHz (libfreenect2's hardest case is a weak mid frequency).
  const std::vector<std::vector<double>> amp_sets = {{1, 1, 1}, {1, 0.5, 1}};
  const int P = ctx.opt.quick ? 20000 : 200000;
  const std::size_t F = f.size();
  const double period = kSpeedOfLight / (2 * 8e6);           // gcd 8 MHz: 18.737 m
  const double tol = 0.25 * kSpeedOfLight / (2 * f.back());  // a quarter of the finest wrap
  Csv csv(ctx.opt.out_dir, "unwrap.csv",
          {"method", "amplitudes", "sigma", "snr_db", "pixels", "wrap_error_rate", "flagged_rate",
           "wrong_unflagged_rate", "median_abs_error_m", "us_per_px", "wrap_error_ratio_to_freenect2"});
  for (std::size_t ai = 0; ai < amp_sets.size(); ++ai)
    for (std::size_t si = 0; si < sigmas.size(); ++si) {
      const double sigma = sigmas[si];
      std::vector<float> phase(F * P), amp(F * P);
      std::vector<double> truth(P);
      parallel_trials(P, [&](int p) {
        Rng rng(stream_seed(ctx.opt.seed, kExpId, ai * 100 + si, p));
        truth[p] = rng.uniform(0, period);
        for (std::size_t k = 0; k < F; ++k) {
          const cd m =
              amp_sets[ai][k] * std::exp(cd(0, -4 * kPi * f[k] * truth[p] / kSpeedOfLight)) + rng.cnormal(sigma);
          double ph = -std::arg(m);
          if (ph < 0) ph += 2 * kPi;
          phase[k * P + p] = static_cast<float>(ph);
          amp[k * P + p] = static_cast<float>(std::abs(m));
        }
      });
      double baseline_rate = -1;
      for (UnwrapMethod method : {UnwrapMethod::Freenect2, UnwrapMethod::Lattice}) {
        tof::solvers::UnwrapSettings s;
        s.method = method;
        s.threads = 1;  // the timing column is single-thread
        const auto t0 = Clock::now();
        const auto out = tof::solvers::unwrap_frame(f, phase, amp, static_cast<std::size_t>(P), s);
        const double us = seconds_since(t0) / P * 1e6;
        int wrong = 0, flagged = 0, wrong_unflagged = 0;
        std::vector<double> err(P);
        for (int p = 0; p < P; ++p) {
          const bool fl = out.status[p] != Status::Ok;
          err[p] = circular_error(out.range_m[p], truth[p], period);
          const bool bad = err[p] > tol;
          wrong += bad;
          flagged += fl;
          wrong_unflagged += bad && !fl;
        }
        std::nth_element(err.begin(), err.begin() + P / 2, err.end());
        const double rate = double(wrong) / P;
        if (method == UnwrapMethod::Freenect2) baseline_rate = rate;
        const double ratio = baseline_rate > 0 ? rate / baseline_rate : (rate == 0 ? 1.0 : -1.0);
        const std::string amps = num(amp_sets[ai][0]) + "/" + num(amp_sets[ai][1]) + "/" + num(amp_sets[ai][2]);
        csv.row({std::string(tof::solvers::unwrap_method_name(method)), amps, num(sigma), num(-20 * std::log10(sigma)),
                 std::to_string(P), num(rate), num(double(flagged) / P), num(double(wrong_unflagged) / P),
                 num(err[P / 2]), num(us), num_or_empty(ratio, ratio >= 0)});
        char buf[200];
        std::snprintf(
            buf, sizeof buf, "  unwrap %-9s a=%s sigma=%.2f: wrap errors %.3f %%, flagged %.2f %%, %.2f us/px%s\n",
            std::string(tof::solvers::unwrap_method_name(method)).c_str(), amps.c_str(), sigma, 100 * rate,
            100.0 * flagged / P, us,
            method == UnwrapMethod::Lattice && ratio >= 0 ? ("  (x" + num(ratio) + " the freenect2 rate)").c_str()
                                                          : "");
        ctx.log << buf;
      }
    }
  return csv.commit(ctx.log);
}

}  // namespace tof::bench::detail
