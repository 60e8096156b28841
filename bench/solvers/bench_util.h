// Internal helpers of the solvers benchmark: seeded per-trial generators, synthetic data written
// from the conventions of docs/conventions.md (independently of the solvers' forward model), circular
// matching of estimated to true ranges, CSV output with atomic rename, timing.
#pragma once

#include <chrono>
#include <complex>
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "solvers_bench.h"
#include "tof/solvers/slo.h"
#include "tof/solvers/types.h"

namespace tof::bench::detail {

using cd = std::complex<double>;

// splitmix64 chain: a stream seed from the run seed and up to three indices (experiment id,
// point, trial), so every trial's numbers are independent of scheduling.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0);

// xoshiro256** with our own uniform / Gaussian transforms (Box-Muller), so the streams are the
// same on every standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  std::uint64_t next();
  double uniform();  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  double normal();           // N(0, 1)
  cd cnormal(double sigma);  // CN(0, sigma^2): E|z|^2 = sigma^2

 private:
  std::uint64_t s_[4];
};

// Uniformly spaced frequency list f_n = f0 + n df, n = 0..N-1.
std::vector<double> uniform_frequencies(double f0, double df, int N);

// docs/conventions.md: M(f) = sum_k a_k exp(-j 2 pi f 2 r_k / c).
std::vector<cd> phasor_data(const std::vector<double>& f, const std::vector<double>& r, const std::vector<cd>& a);
void add_complex_noise(std::vector<cd>& m, double sigma, Rng& rng);

// Coded ToF (thesis eq. 4.15, 4.9): the 31-chip M-sequence, T = 50 ns, Omega = 29, N = 59,
// Ts = T / N; phi-hat_m = |p-hat_m|^2 with p-hat_m integrated chip by chip in closed form.
inline constexpr int kCodedOmega = 29, kCodedN = 59;
inline constexpr double kCodedPeriod = 50e-9;
tof::solvers::CorrelationCode mseq_code();
// y_n = sum_k beta_k phi(n Ts - tau_k) + D, phi(t) = sum_m phi-hat_m exp(j m w0 t) (eq. 4.5, 4.10).
std::vector<double> coded_samples(const tof::solvers::CorrelationCode& code, int N, const std::vector<double>& r,
                                  const std::vector<double>& beta, double D);

// Cramer-Rao bound (std per range, metres) for REAL amplitudes beta_k (known phase 0):
//   c_m = g_m sum_k beta_k exp(-j 4 pi f_m r_k / c) + CN(0, sigma^2),  theta = [r_k, beta_k],
//   J = (2 / sigma^2) Re(D^H D) (Kay 1993, eq. 15.52). Empty when J is singular. The coded kind's
//   amplitudes are real; the Toeplitz-dictionary methods (omp, lasso) fit real amplitudes, the
//   pole methods complex ones (range_crb of crb.h).
std::vector<double> range_crb_real(const std::vector<double>& f, const std::vector<double>& r,
                                   const std::vector<double>& beta, double sigma, const std::vector<cd>& gains);

// Distance on a circle of circumference `period` (ranges wrap at the unambiguous range).
double circular_error(double est, double truth, double period);
// Best injective assignment between the smaller and the larger set minimising the sum of squared
// circular errors (exhaustive, sizes <= 6). Returns the min(|est|, |truth|) absolute errors.
std::vector<double> match_errors(const std::vector<double>& est, const std::vector<double>& truth, double period);

// Draws K positions uniformly in [lo, hi) with a circular minimum separation (period) by rejection.
std::vector<double> draw_separated(Rng& rng, int K, double lo, double hi, double min_sep, double period);

// Runs f(i) for i in [0, n) with TBB; f must write only to slot i.
void parallel_trials(int n, const std::function<void(int)>& f);

// Seconds per item of f(0..n-1) run serially on the calling thread, minimum over reps.
double time_serial(int n, int reps, const std::function<void(int)>& f);

// "%.6g"; missing values are written as empty fields.
std::string num(double v);
std::string num_or_empty(double v, bool present);

// A CSV table written on commit() to dir/name.tmp and renamed to dir/name.
class Csv {
 public:
  Csv(std::string dir, std::string name, std::vector<std::string> header);
  void row(const std::vector<std::string>& fields);
  // Returns false (and logs) when the file cannot be written.
  bool commit(std::ostream& log) const;
  const std::string& name() const { return name_; }

 private:
  std::string dir_, name_;
  std::size_t cols_;
  std::string text_;
};

// Status classes used by every experiment: a pixel "has an answer" when it returned K returns
// and was not refused (below-noise-floor / invalid-input carry zeros).
bool answered(const tof::solvers::PixelResult& r, int K);

// One method and setting of the benchmark.
struct MethodSetting {
  tof::solvers::Method method;
  std::string setting;  // "default" or "name=value"
  tof::solvers::SolverSettings settings;
  double min_phi_ratio = 0.3;   // coded kind only
  bool real_amplitudes = true;  // coded kind only (CorrelationCode::real_amplitudes)
};
std::string label(const MethodSetting& m);  // "mpencil" or "omp[oversampling=16]"

struct Ctx {
  const SolversBenchOptions& opt;
  std::ostream& log;
};

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0);

// Experiment entry points (return false when a CSV could not be written).
bool run_speed_accuracy(const Ctx& ctx);
bool run_mse_snr(const Ctx& ctx);
bool run_stability_separation(const Ctx& ctx);
bool run_stability_amplitude(const Ctx& ctx);
bool run_stability_order(const Ctx& ctx);
bool run_unwrap(const Ctx& ctx);

}  // namespace tof::bench::detail
