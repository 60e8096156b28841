#include "sim/sensor/measure.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include "tof/check.h"

#include "tof/conventions.h"

namespace tof::sensor {

std::vector<double> harmonic_frequencies(double T, int M) {
  if (!(T > 0) || M < 0) throw std::invalid_argument("harmonic_frequencies: need period > 0 and harmonics >= 0");
  std::vector<double> f(M);
  for (int m = 1; m <= M; ++m) f[m - 1] = m / T;
  return f;
}

std::vector<int> find_frequencies(const std::vector<double>& rendered, const std::vector<double>& needed) {
  std::vector<int> idx;
  for (double f : needed) {
    int found = -1;
    for (std::size_t i = 0; i < rendered.size() && found < 0; ++i)
      if (std::abs(rendered[i] - f) <= 1e-9 * std::abs(f)) found = static_cast<int>(i);
    if (found < 0)
      throw std::invalid_argument("frequency " + std::to_string(f) +
                                  " Hz was not rendered (route (b) needs every harmonic m/T)");
    idx.push_back(found);
  }
  return idx;
}

std::vector<double> uniform_delays(double T, int N) {
  if (!(T > 0) || N < 1) throw std::invalid_argument("uniform_delays: need period > 0 and samples >= 1");
  std::vector<double> t(N);
  for (int n = 0; n < N; ++n) t[n] = T * n / N;
  return t;
}

std::vector<double> offsets_to_delays(const std::vector<double>& th, double f) {
  std::vector<double> t(th.size());
  for (std::size_t i = 0; i < th.size(); ++i) t[i] = th[i] / (kTwoPi * f);
  return t;
}

std::vector<float> lockin_from_phasors(const std::complex<float>* phasors, const float* steady, std::size_t npix,
                                       const std::vector<std::vector<double>>& offsets,
                                       const std::vector<std::complex<double>>& ph0,
                                       const std::vector<std::complex<double>>& ph1) {
  const std::size_t F = offsets.size();
  TOF_CHECK_EQ(ph0.size(), F) << "lockin_from_phasors: one phi_hat_0 per frequency";
  TOF_CHECK_EQ(ph1.size(), F) << "lockin_from_phasors: one phi_hat_1 per frequency";
  std::size_t total = 0;
  for (const auto& o : offsets) total += o.size();
  std::vector<float> out(total * npix);
  std::size_t row = 0;
  for (std::size_t f = 0; f < F; ++f) {
    for (double theta : offsets[f]) {
      if (!std::isfinite(theta)) throw std::invalid_argument("lockin_from_phasors: non-finite phase offset");
      const std::complex<double> k = 2.0 * ph1[f] * std::polar(1.0, theta);
      float* dst = out.data() + row * npix;
      const std::complex<float>* h = phasors + f * npix;
      for (std::size_t p = 0; p < npix; ++p) {
        const std::complex<double> hv(h[p].real(), h[p].imag());
        dst[p] = static_cast<float>(ph0[f].real() * steady[p] + (k * hv).real());
      }
      ++row;
    }
  }
  return out;
}

std::vector<float> coded_from_phasors(const std::complex<float>* phasors, const float* steady, std::size_t npix,
                                      const std::vector<int>& hidx, const std::vector<std::complex<double>>& ph,
                                      double T, const std::vector<double>& delays) {
  const int M = static_cast<int>(ph.size() / 2);
  if (ph.size() != static_cast<std::size_t>(2 * M + 1) || static_cast<int>(hidx.size()) < M)
    throw std::invalid_argument("coded_from_phasors: phi_hat must have 2M+1 entries and harmonic_index M");
  const std::size_t N = delays.size();
  std::vector<float> out(N * npix);
  // y(t) = phi_0 D + sum_{m=1}^M [phi_m H_m e^{j w m t} + phi_{-m} conj(H_m) e^{-j w m t}]
  // (H(-f) = conj H(f) for a real transient).
  std::vector<std::complex<double>> a(N * M), b(N * M);
  for (std::size_t n = 0; n < N; ++n)
    for (int m = 1; m <= M; ++m) {
      const std::complex<double> e = std::polar(1.0, kTwoPi * std::fmod(m * delays[n] / T, 1.0));
      a[n * M + m - 1] = ph[M + m] * e;
      b[n * M + m - 1] = ph[M - m] * std::conj(e);
    }
  for (std::size_t p = 0; p < npix; ++p)
    for (std::size_t n = 0; n < N; ++n) {
      double y = ph[M].real() * steady[p];
      for (int m = 1; m <= M; ++m) {
        const std::complex<float> hf = phasors[static_cast<std::size_t>(hidx[m - 1]) * npix + p];
        const std::complex<double> h(hf.real(), hf.imag());
        y += (a[n * M + m - 1] * h + b[n * M + m - 1] * std::conj(h)).real();
      }
      out[n * npix + p] = static_cast<float>(y);
    }
  return out;
}

std::vector<float> coded_from_histogram(const SparseTransient& hist, int channel, double start_m, double bw,
                                        const PhiTable& phi, const std::vector<double>& delays) {
  if (hist.bins < 1 || !(bw > 0) || !(start_m >= 0) || hist.empty())
    throw std::invalid_argument("coded_from_histogram: bad axis");
  if (channel < 0 || channel >= hist.channels) throw std::invalid_argument("coded_from_histogram: bad channel");
  const std::size_t N = delays.size(), npix = hist.pixels, C = static_cast<std::size_t>(hist.channels);
  std::vector<float> out(N * npix);
  for (std::size_t p = 0; p < npix; ++p) {
    for (std::size_t n = 0; n < N; ++n) {
      double y = 0;
      for (std::uint64_t e = hist.begin(p); e < hist.end(p); ++e) {
        const float h = hist.values[e * C + channel];
        if (h == 0.0f) continue;
        const double tau = (start_m + (hist.bin[e] + 0.5) * bw) / kSpeedOfLight;
        y += h * phi(delays[n] - tau);
      }
      out[n * npix + p] = static_cast<float>(y);
    }
  }
  return out;
}

double histogram_error_bound(double abs_weight_sum, double bw, double slope) {
  return abs_weight_sum * bw / (2.0 * kSpeedOfLight) * slope;
}

std::vector<double> coded_from_returns(const std::vector<double>& tau, const std::vector<double>& w,
                                       const CorrelationSpec& spec, const std::vector<double>& delays) {
  if (tau.size() != w.size()) throw std::invalid_argument("coded_from_returns: tau and w differ in length");
  std::vector<double> y(delays.size(), 0.0);
  for (std::size_t n = 0; n < delays.size(); ++n)
    for (std::size_t k = 0; k < tau.size(); ++k) y[n] += w[k] * phi_exact(spec, delays[n] - tau[k]);
  return y;
}

}  // namespace tof::sensor
