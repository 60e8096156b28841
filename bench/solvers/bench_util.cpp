#include "bench_util.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Dense>

#include "tof/rng.h"

#include "tof/conventions.h"

namespace tof::bench::detail {

namespace {
std::uint64_t splitmix(std::uint64_t& x) { return mix64(x += kGolden64); }  // splitmix64 (tof/rng.h)
std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t x = seed;
  std::uint64_t h = splitmix(x);
  for (std::uint64_t v : {a, b, c}) {
    x = h ^ (v * 0xD1B54A32D192ED03ULL + 0x8CB92BA72F3D8DD7ULL);
    h = splitmix(x);
  }
  return h;
}

Rng::Rng(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& s : s_) s = splitmix(x);
}

std::uint64_t Rng::next() {  // xoshiro256** (Blackman & Vigna 2018)
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double Rng::normal() {  // Box-Muller, u1 in (0, 1]
  const double u1 = 1.0 - uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

cd Rng::cnormal(double sigma) {  // |z|^2 ~ sigma^2 Exp(1), uniform phase: E|z|^2 = sigma^2
  const double u1 = 1.0 - uniform(), u2 = uniform();
  return std::polar(sigma * std::sqrt(-std::log(u1)), kTwoPi * u2);
}

std::vector<double> uniform_frequencies(double f0, double df, int N) {
  std::vector<double> f(N);
  for (int n = 0; n < N; ++n) f[n] = f0 + df * n;
  return f;
}

std::vector<cd> phasor_data(const std::vector<double>& f, const std::vector<double>& r, const std::vector<cd>& a) {
  std::vector<cd> m(f.size(), cd(0, 0));
  for (std::size_t n = 0; n < f.size(); ++n)
    for (std::size_t k = 0; k < r.size(); ++k) m[n] += a[k] * std::polar(1.0, -kTwoPi * f[n] * range_to_delay(r[k]));
  return m;
}

void add_complex_noise(std::vector<cd>& m, double sigma, Rng& rng) {
  for (cd& v : m) v += rng.cnormal(sigma);
}

tof::solvers::CorrelationCode mseq_code() {
  static const char* kMseq = "0101110110001111100110100100001";  // thesis eq. 4.15
  const double T = kCodedPeriod, w0 = kTwoPi / T, chip = T / 31.0;
  tof::solvers::CorrelationCode code;
  code.period_s = T;
  code.sample_period_s = T / kCodedN;
  for (int m = -kCodedOmega; m <= kCodedOmega; ++m) {
    cd p = 0;  // p-hat_m = (1/T) int_0^T p(t) exp(-j m w0 t) dt, chip by chip
    for (int c = 0; c < 31; ++c) {
      if (kMseq[c] != '1') continue;
      if (m == 0) {
        p += chip / T;
      } else {
        const cd e0 = std::polar(1.0, -m * w0 * c * chip), e1 = std::polar(1.0, -m * w0 * (c + 1) * chip);
        p += (e0 - e1) / (cd(0, 1) * (m * w0) * T);
      }
    }
    code.phi_hat.push_back(cd(std::norm(p), 0));  // eq. 4.9: phi = p correlated with p
  }
  return code;
}

std::vector<double> coded_samples(const tof::solvers::CorrelationCode& code, int N, const std::vector<double>& r,
                                  const std::vector<double>& beta, double D) {
  const int omega = static_cast<int>(code.phi_hat.size() / 2);
  const double w0 = kTwoPi / code.period_s, ts = code.sample_period_s;
  std::vector<double> y(N, D);
  for (int n = 0; n < N; ++n)
    for (std::size_t k = 0; k < r.size(); ++k) {
      const double tau = range_to_delay(r[k]);
      cd s = 0;
      for (int m = -omega; m <= omega; ++m) s += code.phi_hat[m + omega] * std::polar(1.0, m * w0 * (n * ts - tau));
      y[n] += beta[k] * s.real();
    }
  return y;
}

std::vector<double> range_crb_real(const std::vector<double>& f, const std::vector<double>& r,
                                   const std::vector<double>& beta, double sigma, const std::vector<cd>& gains) {
  const int M = static_cast<int>(f.size()), K = static_cast<int>(r.size());
  Eigen::MatrixXcd D(M, 2 * K);
  for (int m = 0; m < M; ++m)
    for (int k = 0; k < K; ++k) {
      const double w = 4 * kPi * f[m] / kSpeedOfLight;
      const cd v = gains[m] * std::polar(1.0, -w * r[k]);
      D(m, k) = cd(0, -w) * beta[k] * v;  // d c_m / d r_k
      D(m, K + k) = v;                    // d c_m / d beta_k
    }
  const Eigen::MatrixXd J = (2.0 / (sigma * sigma)) * (D.adjoint() * D).real();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(J);
  if (!lu.isInvertible()) return {};
  const Eigen::MatrixXd C = lu.inverse();
  std::vector<double> out(K);
  for (int k = 0; k < K; ++k) {
    if (!(C(k, k) > 0)) return {};
    out[k] = std::sqrt(C(k, k));
  }
  return out;
}

double circular_error(double est, double truth, double period) {
  double d = std::fmod(std::abs(est - truth), period);
  return std::min(d, period - d);
}

std::vector<double> match_errors(const std::vector<double>& est, const std::vector<double>& truth, double period) {
  const bool est_small = est.size() <= truth.size();
  const std::vector<double>& small = est_small ? est : truth;
  const std::vector<double>& large = est_small ? truth : est;
  const std::size_t m = small.size();
  std::vector<int> idx(large.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::vector<double> best(m, 0.0);
  double best_cost = 1e300;
  do {  // permutations of the larger set; the first m entries are the assignment
    double cost = 0;
    for (std::size_t i = 0; i < m; ++i) cost += std::pow(circular_error(small[i], large[idx[i]], period), 2);
    if (cost < best_cost) {
      best_cost = cost;
      for (std::size_t i = 0; i < m; ++i) best[i] = circular_error(small[i], large[idx[i]], period);
    }
  } while (std::next_permutation(idx.begin(), idx.end()));
  return best;
}

std::vector<double> draw_separated(Rng& rng, int K, double lo, double hi, double min_sep, double period) {
  std::vector<double> r(K);
  for (int attempt = 0;; ++attempt) {
    for (double& v : r) v = rng.uniform(lo, hi);
    bool ok = true;
    for (int i = 0; i < K && ok; ++i)
      for (int j = i + 1; j < K && ok; ++j) ok = circular_error(r[i], r[j], period) >= min_sep;
    if (ok || attempt > 100000) break;  // the callers' separations are always feasible
  }
  return r;
}

void parallel_trials(int n, const std::function<void(int)>& f) {
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& b) {
    for (int i = b.begin(); i != b.end(); ++i) f(i);
  });
}

double time_serial(int n, int reps, const std::function<void(int)>& f) {
  double best = 1e300;
  for (int rep = 0; rep < reps; ++rep) {
    const auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) f(i);
    best = std::min(best, seconds_since(t0) / std::max(n, 1));
  }
  return best;
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string num_or_empty(double v, bool present) { return present ? num(v) : std::string(); }

Csv::Csv(std::string dir, std::string name, std::vector<std::string> header)
    : dir_(std::move(dir)), name_(std::move(name)), cols_(header.size()) {
  row(header);
}

void Csv::row(const std::vector<std::string>& fields) {
  for (std::size_t i = 0; i < cols_; ++i) {
    if (i) text_ += ',';
    if (i < fields.size()) text_ += fields[i];
  }
  text_ += '\n';
}

bool Csv::commit(std::ostream& log) const {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  const fs::path final_path = fs::path(dir_) / name_, tmp = fs::path(dir_) / (name_ + ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text_;
    if (!out) {
      log << "error: cannot write " << tmp.string() << "\n";
      return false;
    }
  }
  fs::rename(tmp, final_path, ec);
  if (ec) {
    log << "error: cannot rename " << tmp.string() << ": " << ec.message() << "\n";
    return false;
  }
  log << "  wrote " << final_path.string() << "\n";
  return true;
}

bool answered(const tof::solvers::PixelResult& r, int K) {
  using tof::solvers::Status;
  return r.K == K && r.status != Status::BelowNoiseFloor && r.status != Status::InvalidInput;
}

std::string label(const MethodSetting& m) {
  std::string s(tof::solvers::method_name(m.method));
  if (m.setting != "default") s += "[" + m.setting + "]";
  return s;
}

}  // namespace tof::bench::detail
