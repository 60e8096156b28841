// Common types of the multi-return solvers: the in-memory measurement view, the settings, the
// per-pixel and batched results, and the status codes.
//
// Measurement model (docs/conventions.md, thesis eq. 3.8 / 5.8):
//   M(f_n) = sum_k a_k exp(-j 2 pi f_n 2 r_k / c),   n = 0..F-1,
// r_k the range (metres, half the optical path) and a_k the complex amplitude of return k.
// The library knows nothing of files: callers hand it arrays.
#pragma once

#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tof::solvers {

// Per-pixel outcome. The numeric values are the codes of status.npy (docs/solvers.md); never
// renumber them.
enum class Status : std::uint8_t {
  Ok = 0,
  KUncertain = 1,       // the number of returns is doubtful (auto-K at its limit, or a return
                        // weaker than the noise floor with a fixed K)
  IllConditioned = 2,   // returns not resolved: the Vandermonde matrix of the estimated ranges
                        // or the data matrix is (numerically) rank deficient
  BelowNoiseFloor = 3,  // no return detectable (all-zero data, or energy below the noise level)
  InvalidInput = 4,     // non-finite data, too few frequencies for K, non-uniform spacing for a
                        // subspace method, bad frequency list; the result holds zeros
};
std::string_view status_name(Status s);
// What a status means when the solver gives no more specific reason (solve.json
// /status_reasons; docs/solvers.md).
std::string_view status_meaning(Status s);

// Admissible modulation frequencies (docs/solvers.md, "Input checks"): below 1 Hz the range
// scale c / (2 f) exceeds 1.5e8 m and the poles of any real scene coincide at z = 1; above
// 1e15 Hz (optical carriers) the model no longer describes an intensity modulation. Both
// bounds keep every range and phase product far from overflow.
inline constexpr double kMinFrequencyHz = 1.0;
inline constexpr double kMaxFrequencyHz = 1e15;

// Solver families. Names on the command line are exactly those of method_name().
enum class Method : std::uint8_t { FourBucket, Prony, MPencil, Esprit, Cadzow, Omp, Lasso, Nls };
std::string_view method_name(Method m);
// Parses "four-bucket", "prony", "mpencil", "esprit", "cadzow", "omp", "lasso", "nls". Returns
// nullopt for any other name; method_names() lists the valid ones for the error message.
std::optional<Method> parse_method(std::string_view name);
std::string method_names();

// Model-order criterion for K = auto (docs/solvers.md, "Model order").
enum class OrderCriterion : std::uint8_t {
  Mdl,        // Wax-Kailath minimum description length on the FB-smoothed covariance (default)
  Aic,        // Akaike information criterion on the same eigenvalues
  Threshold,  // count covariance eigenvalues above (1 + t) sigma^2; needs noise_sigma
};
std::string_view criterion_name(OrderCriterion c);
std::optional<OrderCriterion> parse_criterion(std::string_view name);

// Plain settings with defaults; validate() is the one place they are checked.
struct SolverSettings {
  Method method = Method::MPencil;
  int K = 1;            // number of returns; ignored when auto_K
  bool auto_K = false;  // choose K per pixel in [1, K_max]
  int K_max = 4;        // largest K for auto_K (then also the slot count of the batch
                        // result); ignored for a fixed K (slots = K)
  OrderCriterion criterion = OrderCriterion::Mdl;
  double threshold_factor = 1.0;  // Threshold criterion: eigenvalue > (1 + t) sigma^2 (t > 0)
  int oversampling = 8;           // OMP/LASSO grid: spacing = c / (2 oversampling N df)
  double lasso_lambda = 0;        // <= 0: automatic (universal threshold, docs/solvers.md)
  int max_iterations = 500;       // LASSO (FISTA), NLS (Levenberg-Marquardt), Cadzow
  double tolerance = 1e-10;       // relative stopping tolerance of the iterative methods
  double noise_sigma = -1;        // std of the complex noise, E|e|^2 = sigma^2; < 0: unknown
  double range_min = 0;           // metres; OMP/LASSO grid lower end
  double range_max = -1;          // metres; < 0: the unambiguous range c / (2 df)
  double max_condition = 1e8;     // Vandermonde condition number above which IllConditioned
};

// Returns an empty string when the settings are usable, else a message naming the field.
std::string validate(const SolverSettings& s);

// Read-only view of an (H, W, F) row-major complex64 array (pixel (y, x) starts at
// data + (y * W + x) * F) measured at frequencies_hz (F entries, > 0, distinct).
struct PhasorMeasurement {
  const std::complex<float>* data = nullptr;
  int H = 0, W = 0, F = 0;
  std::vector<double> frequencies_hz;
};

// One pixel's estimate. Returns are sorted by range; slots beyond K are zero.
struct PixelResult {
  int K = 0;
  std::vector<double> ranges;                    // metres, size K
  std::vector<std::complex<double>> amplitudes;  // complex a_k, size K (|a_k| = amplitude)
  double residual = 0;                           // || M - model ||_2 over the F frequencies
  double condition = 0;                          // 2-norm condition number of the K columns
  double lambda = 0;                             // LASSO weight used (0 for other methods)
  Status status = Status::Ok;
  const char* reason = nullptr;  // static text: why status != Ok (null: the
                                 // status's meaning, status_meaning())
};

// Batched result over an H x W frame with K_max slots per pixel (row-major, slot fastest).
struct Result {
  int H = 0, W = 0, K_max = 0;
  std::vector<std::uint8_t> k;                   // H*W returns found
  std::vector<Status> status;                    // H*W
  std::vector<double> ranges;                    // H*W*K_max metres, zero-filled
  std::vector<std::complex<double>> amplitudes;  // H*W*K_max, zero-filled
  std::vector<double> residual;                  // H*W
  std::vector<double> condition;                 // H*W
  std::vector<double> lambda;                    // H*W (LASSO), zeros otherwise
  std::vector<const char*> reason;               // H*W static texts (PixelResult::reason) or
                                                 // empty; null entries: status_meaning()
  std::string error;                             // non-empty: the run was refused (settings
                                                 // or measurement invalid); arrays are empty
  std::size_t index(int y, int x) const { return static_cast<std::size_t>(y) * W + x; }
};

}  // namespace tof::solvers
