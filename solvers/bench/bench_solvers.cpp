// Scratch micro-benchmark of the phasor methods (not a test; built only with
// -DTOF_BUILD_BENCH=ON). One thread, K = 3 returns, N = 2 eta K + 1 uniform frequencies
// (eta = 3: N = 19), fixed seed. Prints us/pixel and range RMSE per method, all in one run.
// Usage: bench_solvers [eta=3] [pixels=2000] [method]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "tof/conventions.h"
#include "tof/solvers/solve.h"

using namespace tof::solvers;
using cd = std::complex<double>;

int main(int argc, char** argv) {
  const int K = 3, eta = argc > 1 ? std::stoi(argv[1]) : 3, N = 2 * eta * K + 1;
  const int pixels = argc > 2 ? std::stoi(argv[2]) : 2000;
  std::vector<double> f;
  for (int n = 0; n < N; ++n) f.push_back(20e6 + 10e6 * n);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 0.01 / std::sqrt(2.0));
  std::vector<std::vector<cd>> data(pixels);
  std::vector<std::vector<double>> truth(pixels);
  for (int p = 0; p < pixels; ++p) {
    std::vector<double> r = {1.0 + u(rng), 5.0 + u(rng), 10.0 + u(rng)};
    const double a[3] = {1.0, 0.6, 0.45};
    data[p].assign(N, cd(0, 0));
    for (int n = 0; n < N; ++n) {
      for (int k = 0; k < K; ++k) data[p][n] += a[k] * std::polar(1.0, -2.0 * tof::kPi * f[n] * 2 * r[k] / tof::kSpeedOfLight);
      data[p][n] += cd(g(rng), g(rng));
    }
    truth[p] = r;
  }
  for (Method m : {Method::Prony, Method::MPencil, Method::Esprit, Method::Cadzow, Method::Omp, Method::Lasso, Method::Nls}) {
    if (argc > 3 && std::string(argv[3]) != method_name(m)) continue;
    SolverSettings s;
    s.method = m;
    s.K = K;
    const PixelSolver solver(f, s);
    const int reps = (m == Method::Lasso || m == Method::Cadzow) ? 1 : 5;
    double se = 0;
    int cnt = 0;
    double us = 1e300;  // minimum over repetitions (the machine is shared)
    for (int rep = 0; rep < reps; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int p = 0; p < pixels; ++p) {
        const PixelResult r = solver.solve(data[p]);
        if (rep == 0 && r.K == K)
          for (int k = 0; k < K; ++k) {
            se += std::pow(r.ranges[k] - truth[p][k], 2);
            ++cnt;
          }
      }
      us = std::min(us, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / pixels);
    }
    std::printf("%-8s N=%d K=%d  %9.2f us/pixel  range RMSE %.3e m\n", std::string(method_name(m)).c_str(), N, K, us,
                cnt ? std::sqrt(se / cnt) : -1.0);
  }
}
