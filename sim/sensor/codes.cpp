#include "sim/sensor/codes.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

#include "tof/conventions.h"

namespace tof::sensor {
namespace {

// Xilinx XAPP052 (Alfke 1996) tap lists, written as polynomials: bit i = coefficient of x^i.
// Each was checked primitive (x^(2^n-1) = 1 and x^((2^n-1)/q) != 1 for every prime q | 2^n-1).
constexpr std::uint64_t kPrimitive[33] = {
    0,         0,          0x7,        0xd,        0x19,       0x29,       0x61,      0xc1,      0x171,
    0x221,     0x481,      0xa01,      0x1053,     0x201b,     0x402b,     0xc001,    0x1a011,   0x24001,
    0x40801,   0x80047,    0x120001,   0x280001,   0x600001,   0x840001,   0x1c20001, 0x2400001, 0x4000047,
    0x8000027, 0x12000001, 0x28000001, 0x40000053, 0x90000001, 0x100400007};

int degree_of(std::uint64_t poly) { return poly == 0 ? -1 : 63 - std::countl_zero(poly); }

double sinc(double x) { return x == 0.0 ? 1.0 : std::sin(kPi * x) / (kPi * x); }

// Length of the overlap of [x0, x0 + lx) and [y0, y0 + ly) on a circle of circumference T
// (lx, ly <= T).
double circular_overlap(double x0, double lx, double y0, double ly, double T) {
  x0 = std::fmod(x0, T);
  if (x0 < 0) x0 += T;
  y0 = std::fmod(y0, T);
  if (y0 < 0) y0 += T;
  double total = 0;
  for (int k = -1; k <= 1; ++k) {
    const double a = std::max(x0 + k * T, y0), b = std::min(x0 + k * T + lx, y0 + ly);
    if (b > a) total += b - a;
  }
  return total;
}

struct Piece {
  double start, length, value;
};

// Constant pieces of a Square or Chips code over [0, T).
std::vector<Piece> pieces(const Code& c) {
  std::vector<Piece> out;
  const double T = c.period_s;
  if (c.kind == CodeKind::Square) {
    out.push_back({0.0, c.duty * T, c.high});
    out.push_back({c.duty * T, (1.0 - c.duty) * T, c.low});
  } else {
    const double w = T / static_cast<double>(c.chips.size());
    for (std::size_t n = 0; n < c.chips.size(); ++n) out.push_back({n * w, w, c.low + (c.high - c.low) * c.chips[n]});
  }
  return out;
}

}  // namespace

std::uint64_t primitive_polynomial(int degree) {
  if (degree < 2 || degree > 32)
    throw std::invalid_argument("primitive_polynomial: degree must be in 2..32, got " + std::to_string(degree));
  return kPrimitive[degree];
}

std::vector<std::uint8_t> lfsr_sequence(std::uint64_t poly, std::uint32_t initial_state, LfsrForm form,
                                        std::size_t length) {
  const int n = degree_of(poly);
  if (n < 2 || n > 32) throw std::invalid_argument("lfsr: polynomial degree must be in 2..32");
  if ((poly & 1u) == 0) throw std::invalid_argument("lfsr: polynomial needs a constant term (x^0)");
  const std::uint64_t mask = (n == 64) ? ~0ull : ((1ull << n) - 1);
  std::uint64_t state = initial_state & mask;
  if (state == 0)
    throw std::invalid_argument("lfsr: initial state must be non-zero in its " + std::to_string(n) + " bits");
  if (length == 0) length = static_cast<std::size_t>(mask);
  std::vector<std::uint8_t> out(length);
  const std::uint64_t taps = poly & mask;  // coefficients of x^0..x^(n-1)
  const std::uint64_t toggle = poly >> 1;  // Galois toggle mask, includes bit n-1
  for (std::size_t k = 0; k < length; ++k) {
    const std::uint64_t bit = state & 1u;
    out[k] = static_cast<std::uint8_t>(bit);
    if (form == LfsrForm::Fibonacci) {
      // s[k+n] = XOR_{i<n, coeff x^i} s[k+i]; state bit j holds s[k+j].
      const std::uint64_t next = static_cast<std::uint64_t>(std::popcount(state & taps) & 1);
      state = (state >> 1) | (next << (n - 1));
    } else {
      state >>= 1;
      if (bit) state ^= toggle;
    }
  }
  return out;
}

std::vector<std::uint8_t> chips_from_string(const std::string& s) {
  if (s.empty()) throw std::invalid_argument("chips: expected a non-empty string of 0 and 1");
  std::vector<std::uint8_t> out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '0' && s[i] != '1')
      throw std::invalid_argument("chips: character " + std::to_string(i) + " is '" + std::string(1, s[i]) +
                                  "', expected 0 or 1");
    out.push_back(static_cast<std::uint8_t>(s[i] - '0'));
  }
  return out;
}

std::string chips_to_string(const std::vector<std::uint8_t>& chips) {
  std::string s;
  for (auto b : chips) s += b ? '1' : '0';
  return s;
}

std::vector<int> chip_correlation_pm1(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  if (a.size() != b.size() || a.empty())
    throw std::invalid_argument("chip_correlation_pm1: sequences must have equal non-zero length");
  const std::size_t N = a.size();
  std::vector<int> R(N, 0);
  for (std::size_t k = 0; k < N; ++k)
    for (std::size_t n = 0; n < N; ++n) R[k] += (2 * a[n] - 1) * (2 * b[(n + k) % N] - 1);
  return R;
}

Code sinusoid_code(double f) {
  Code c;
  c.kind = CodeKind::Sinusoid;
  c.period_s = 1.0 / f;
  return c;
}

Code square_code(double f, double duty) {
  Code c;
  c.kind = CodeKind::Square;
  c.period_s = 1.0 / f;
  c.duty = duty;
  return c;
}

Code chip_code(const std::vector<std::uint8_t>& chips, double rate) {
  Code c;
  c.kind = CodeKind::Chips;
  c.chips.assign(chips.begin(), chips.end());
  c.period_s = static_cast<double>(chips.size()) / rate;
  return c;
}

double chip_rate_hz(const Code& c) {
  return c.kind == CodeKind::Chips ? static_cast<double>(c.chips.size()) / c.period_s : 1.0 / c.period_s;
}

void validate(const Code& c) {
  if (!(c.period_s > 0) || !std::isfinite(c.period_s))
    throw std::invalid_argument("code: period_s must be a positive finite number");
  if (!std::isfinite(c.low) || !std::isfinite(c.high)) throw std::invalid_argument("code: low/high must be finite");
  if (c.kind == CodeKind::Square && !(c.duty > 0 && c.duty < 1))
    throw std::invalid_argument("code: duty must be in (0, 1), got " + std::to_string(c.duty));
  if (c.kind == CodeKind::Chips) {
    if (c.chips.empty()) throw std::invalid_argument("code: chips must not be empty");
    for (double v : c.chips)
      if (!std::isfinite(v)) throw std::invalid_argument("code: chips must be finite");
  }
}

std::complex<double> code_coefficient(const Code& c, int m) {
  std::complex<double> shape;
  if (c.kind == CodeKind::Sinusoid) {
    shape = m == 0 ? 0.5 : (std::abs(m) == 1 ? 0.25 : 0.0);
  } else if (c.kind == CodeKind::Square) {
    // (1/T) int_0^{dT} exp(-j 2 pi m t/T) dt = d sinc(m d) exp(-j pi m d).
    shape = c.duty * sinc(m * c.duty) * std::polar(1.0, -kPi * m * c.duty);
  } else {
    // Chip pulse of width T/N: (1/N) sinc(m/N) exp(-j pi m/N), times DFT_m of the chips.
    const double N = static_cast<double>(c.chips.size());
    std::complex<double> dft = 0;
    for (std::size_t n = 0; n < c.chips.size(); ++n)
      dft += c.chips[n] * std::polar(1.0, -kTwoPi * std::fmod(static_cast<double>(m) * n, N) / N);
    shape = (1.0 / N) * sinc(m / N) * std::polar(1.0, -kPi * m / N) * dft;
  }
  return (m == 0 ? c.low : 0.0) + (c.high - c.low) * shape;
}

double code_value(const Code& c, double t) {
  const double T = c.period_s;
  double u = std::fmod(t, T);
  if (u < 0) u += T;
  double shape;
  if (c.kind == CodeKind::Sinusoid) {
    shape = 0.5 * (1.0 + std::cos(kTwoPi * u / T));
  } else if (c.kind == CodeKind::Square) {
    shape = u < c.duty * T ? 1.0 : 0.0;
  } else {
    const std::size_t N = c.chips.size();
    const std::size_t n = std::min(N - 1, static_cast<std::size_t>(u / T * N));
    shape = c.chips[n];
  }
  return c.low + (c.high - c.low) * shape;
}

double code_mean(const Code& c) { return code_coefficient(c, 0).real(); }

Response response_from_rise_time(double tr) {
  if (!(tr > 0)) throw std::invalid_argument("rise_time_s must be > 0");
  // First-order step response 1 - exp(-t/tau): 10-90 % in tau ln 9; f_c = 1 / (2 pi tau).
  return Response{std::log(9.0) / (kTwoPi * tr)};
}

std::complex<double> response_gain(const Response& r, double f) {
  if (r.bandwidth_hz <= 0) return 1.0;
  return 1.0 / std::complex<double>(1.0, f / r.bandwidth_hz);
}

CorrelationSpec self_correlation(const Code& c) {
  CorrelationSpec s;
  s.illumination = c;
  s.reference = c;
  return s;
}

void validate(const CorrelationSpec& s) {
  validate(s.illumination);
  validate(s.reference);
  if (std::abs(s.illumination.period_s - s.reference.period_s) > 1e-12 * s.illumination.period_s)
    throw std::invalid_argument("correlation: illumination and reference periods differ");
  if (!(code_mean(s.illumination) > 0))
    throw std::invalid_argument("correlation: illumination mean must be > 0 (it is optical power)");
  if (!(s.modulation_contrast >= 0 && s.modulation_contrast <= 1))
    throw std::invalid_argument("correlation: modulation_contrast must be in [0, 1]");
  if (!std::isfinite(s.illumination_response.bandwidth_hz) || !std::isfinite(s.demodulation_response.bandwidth_hz))
    throw std::invalid_argument("correlation: bandwidth_hz must be finite");
}

double period_s(const CorrelationSpec& s) { return s.illumination.period_s; }

std::vector<std::complex<double>> phi_hat(const CorrelationSpec& s, int M) {
  validate(s);
  if (M < 0) throw std::invalid_argument("phi_hat: M must be >= 0");
  const double T = period_s(s);
  const double p0 = code_mean(s.illumination);
  std::vector<std::complex<double>> out(2 * M + 1);
  for (int m = -M; m <= M; ++m) {
    const double f = m / T;
    const std::complex<double> p = code_coefficient(s.illumination, m) * response_gain(s.illumination_response, f) / p0;
    std::complex<double> r = code_coefficient(s.reference, m) * response_gain(s.demodulation_response, f);
    if (m != 0) r *= s.modulation_contrast;
    out[m + M] = p * std::conj(r);
  }
  return out;
}

double phi_from_coefficients(const std::vector<std::complex<double>>& ph, double T, double t) {
  const int M = static_cast<int>(ph.size() / 2);
  double y = ph[M].real();
  for (int m = 1; m <= M; ++m) {
    // Hermitian pair m, -m (phi real): 2 Re(phi_hat_m e^{j w m t}).
    const std::complex<double> e = std::polar(1.0, kTwoPi * std::fmod(m * t / T, 1.0));
    y += (ph[M + m] * e).real() + (ph[M - m] * std::conj(e)).real();
  }
  return y;
}

bool phi_has_closed_form(const CorrelationSpec& s) {
  return s.illumination_response.bandwidth_hz <= 0 && s.demodulation_response.bandwidth_hz <= 0;
}

double phi_exact(const CorrelationSpec& s, double t, int harmonics) {
  validate(s);
  const double T = period_s(s);
  if (!phi_has_closed_form(s)) return phi_from_coefficients(phi_hat(s, harmonics), T, t);
  if (s.illumination.kind == CodeKind::Sinusoid || s.reference.kind == CodeKind::Sinusoid)
    return phi_from_coefficients(phi_hat(s, 1), T, t);  // only m = 0, +-1 survive the product
  // phi(t) = (1-c) mean(r) + c (1/T) int p(u+t) r(u) du / mean(p): overlaps of constant pieces.
  const auto pp = pieces(s.illumination), rp = pieces(s.reference);
  double corr = 0;
  for (const Piece& a : pp)
    for (const Piece& b : rp) {
      if (a.value == 0 || b.value == 0) continue;
      // p(u + t) = a.value for u in [a.start - t, a.start - t + a.length).
      corr += a.value * b.value * circular_overlap(a.start - t, a.length, b.start, b.length, T);
    }
  corr /= T;
  const double c = s.modulation_contrast;
  return (1.0 - c) * code_mean(s.reference) + c * corr / code_mean(s.illumination);
}

double PhiTable::operator()(double t) const {
  const std::size_t L = values.size();
  double u = std::fmod(t / period_s, 1.0);
  if (u < 0) u += 1.0;
  const double x = u * L;
  std::size_t k = static_cast<std::size_t>(x);
  if (k >= L) k = L - 1;
  const double f = x - k;
  return values[k] * (1.0 - f) + values[(k + 1) % L] * f;
}

PhiTable tabulate_phi(const CorrelationSpec& s, int samples, int harmonics) {
  validate(s);
  if (samples < 2) throw std::invalid_argument("tabulate_phi: samples must be >= 2");
  PhiTable tab;
  tab.period_s = period_s(s);
  tab.values.resize(samples);
  const bool closed = phi_has_closed_form(s);
  const auto ph = closed ? std::vector<std::complex<double>>{} : phi_hat(s, harmonics);
  for (int k = 0; k < samples; ++k) {
    const double t = tab.period_s * k / samples;
    tab.values[k] = closed ? phi_exact(s, t) : phi_from_coefficients(ph, tab.period_s, t);
  }
  const double dt = tab.period_s / samples;
  for (int k = 0; k < samples; ++k)
    tab.max_abs_slope = std::max(tab.max_abs_slope, std::abs(tab.values[(k + 1) % samples] - tab.values[k]) / dt);
  return tab;
}

}  // namespace tof::sensor
