// Modulation codes, illumination / demodulation responses and the correlation function phi a
// lock-in pixel sees (thesis ch. 4.3.3 and 6.4, docs/sensor.md).
//
// Conventions (docs/conventions.md, docs/sensor.md):
//   * A code is a T-periodic waveform. Its Fourier series coefficients are normalised,
//       c_m = (1/T) integral_0^T x(t) exp(-j 2 pi m t / T) dt,  x(t) = sum_m c_m exp(j 2 pi m t / T).
//   * The pixel sees illumination p (the emitter's power waveform, normalised to mean 1 so that
//     the renderer's radiance is its mean) through the illumination response, and gates it with
//     the reference r (demodulation code through the demodulation response, AC part scaled by the
//     modulation contrast). The correlation function is
//       phi(s) = (1/T) integral_0^T p~(u + s) r~(u) du,                    (thesis eq. 4.9)
//     so a return of weight w and delay tau gives the sample w phi(t - tau) at reference delay t,
//     and phi-hat_m = p~-hat_m conj(r~-hat_m) (thesis eq. 4.9: phi-hat = p-hat p-hat*).
#pragma once

#include <complex>
#include <cstdint>
#include <string>
#include <vector>

namespace tof::sensor {

// ---- linear feedback shift registers -------------------------------------------------------

// Bounds on a chip code a rig may ask for (docs/sensor.md): its phi-hat costs chips x harmonics
// operations, so an LFSR of degree 24 (16.7 M chips) would run for hours, degree 32 exhaust memory.
inline constexpr int kMaxLfsrDegree = 16;
inline constexpr int kMaxChips = (1 << kMaxLfsrDegree) - 1;

// A primitive polynomial of degree 2..32 over GF(2): bit i is the coefficient of x^i (bits
// `degree` and 0 are set). Table: Xilinx XAPP052 taps, each verified primitive (order 2^n - 1)
// offline and, for degrees <= 20, by the test suite. Throws std::invalid_argument otherwise.
std::uint64_t primitive_polynomial(int degree);

enum class LfsrForm { Fibonacci, Galois };

// Output bits (0/1) of an LFSR with the given polynomial (degree = its highest set bit, 2..32).
//   Fibonacci: the sequence obeys s[k+n] = XOR of s[k+i] over the set coefficients x^i, i < n;
//              initial_state bit j is the first output bit s[j] (j = 0..n-1).
//   Galois:    state >>= 1 after outputting bit 0, XOR with (polynomial >> 1) when that bit was 1.
// length 0 means one full period 2^n - 1. initial_state must be non-zero in n bits.
// Example: x^5 + x^3 + 1 (0x29), Fibonacci, initial_state 0b11010 gives the seed's code
// 0101110110001111100110100100001 (thesis eq. 4.15; tested).
std::vector<std::uint8_t> lfsr_sequence(std::uint64_t polynomial, std::uint32_t initial_state,
                                        LfsrForm form = LfsrForm::Fibonacci, std::size_t length = 0);

// "0101..." -> {0,1,0,1,...}; throws std::invalid_argument on any other character or empty.
std::vector<std::uint8_t> chips_from_string(const std::string& s);
std::string chips_to_string(const std::vector<std::uint8_t>& chips);

// Periodic cross-correlation of two chip sequences of equal length N in +-1 form:
// R[k] = sum_n (2a[n]-1)(2b[(n+k) mod N]-1). An M-sequence's autocorrelation is N at k = 0 and
// -1 elsewhere.
std::vector<int> chip_correlation_pm1(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b);

// ---- codes -----------------------------------------------------------------------------------

enum class CodeKind {
  Sinusoid,  // shape (1 + cos(2 pi t / T)) / 2
  Square,    // shape 1 on [0, duty T), 0 elsewhere
  Chips,     // shape chips[n] on [n T/N, (n+1) T/N)
};

// x(t) = low + (high - low) * shape(t). Reference codes of two-tap differential pixels use
// low = -1, high = 1.
struct Code {
  CodeKind kind = CodeKind::Sinusoid;
  double period_s = 5e-8;     // T
  double duty = 0.5;          // Square only, in (0, 1)
  std::vector<double> chips;  // Chips only, chip values (0/1 from a chip string)
  double low = 0.0, high = 1.0;
};

Code sinusoid_code(double frequency_hz);
Code square_code(double frequency_hz, double duty = 0.5);
// Chip code with chip period T/N: give the chip rate in chips per second.
Code chip_code(const std::vector<std::uint8_t>& chips, double chip_rate_hz);
double chip_rate_hz(const Code& c);  // N / T for chips, 1 / T otherwise

// Throws std::invalid_argument naming the bad field.
void validate(const Code& c);

// Exact Fourier series coefficient c_m of the code (closed forms, docs/sensor.md):
//   sinusoid: c_0 = 1/2, c_{+-1} = 1/4;
//   square:   c_m = d sinc(m d) exp(-j pi m d), sinc(x) = sin(pi x) / (pi x);
//   chips:    c_m = (1/N) sinc(m/N) exp(-j pi m/N) sum_n b_n exp(-j 2 pi m n / N)
// (the chip pulse's transform times the DFT of the chips), then low/high applied.
std::complex<double> code_coefficient(const Code& c, int m);
// Value of the code at time t (periodic).
double code_value(const Code& c, double t);
// Mean over a period (= c_0).
double code_mean(const Code& c);

// ---- responses -------------------------------------------------------------------------------

// First-order low-pass G(f) = 1 / (1 + j f / f_c), applied to each harmonic m/T. A 10-90 % rise
// time t_r of the same filter is f_c = ln(9) / (2 pi t_r) (~0.35 / t_r). bandwidth_hz <= 0 means
// ideal (G = 1). Unequal rise and fall times are not linear time-invariant and not modelled.
struct Response {
  double bandwidth_hz = 0.0;
};
Response response_from_rise_time(double rise_time_10_90_s);
std::complex<double> response_gain(const Response& r, double frequency_hz);

// ---- correlation -----------------------------------------------------------------------------

struct CorrelationSpec {
  Code illumination;  // p; its mean must be > 0 (it is normalised to mean 1)
  Code reference;     // r (demodulation gate); same period as p
  Response illumination_response;
  Response demodulation_response;
  double modulation_contrast = 1.0;  // r~ = mean(r) + contrast (r_filtered - mean(r)), in [0, 1]
};

// Same code for illumination and reference (thesis: phi = C_{p, p-bar}).
CorrelationSpec self_correlation(const Code& c);
void validate(const CorrelationSpec& s);
double period_s(const CorrelationSpec& s);

// phi-hat_m for m = -M..M at index m + M (exact closed form; thesis eq. 4.9):
//   phi-hat_m = (p-hat_m G_p(m/T) / p-hat_0) conj(r-hat_m G_r(m/T)) * (contrast if m != 0).
std::vector<std::complex<double>> phi_hat(const CorrelationSpec& s, int M);

// phi(s) from coefficients: sum_{|m|<=M} phi_hat[m+M] exp(j 2 pi m s / T) (real part).
double phi_from_coefficients(const std::vector<std::complex<double>>& phi_hat, double period_s, double s);

// True when phi has a closed form in the time domain (both responses ideal): then phi_exact is
// exact (piecewise-linear overlap integrals of the codes' constant pieces, or the M = 1 series
// when a code is a sinusoid).
bool phi_has_closed_form(const CorrelationSpec& s);
// phi(s). Exact when phi_has_closed_form; otherwise the Fourier series with `harmonics` terms
// (truncation error <= sum_{|m|>M} |phi-hat_m|, which decays like m^-3 or faster with filters).
double phi_exact(const CorrelationSpec& s, double t, int harmonics = 2048);

// phi tabulated at L points s_k = k T / L of one period, linearly interpolated and periodic.
// Interpolation error <= (T/L)^2 / 8 * max|phi''| (zero between breakpoints of a piecewise-linear
// phi whose breakpoints are on the grid, e.g. chip codes with L a multiple of N).
struct PhiTable {
  double period_s = 0;
  std::vector<double> values;
  double max_abs_slope = 0;  // max |phi'| over the table (per second), from table differences
  double operator()(double t) const;
};
PhiTable tabulate_phi(const CorrelationSpec& s, int samples = 4096, int harmonics = 2048);

}  // namespace tof::sensor
