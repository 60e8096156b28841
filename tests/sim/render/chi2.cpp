#include "chi2.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim/render/rng.h"
#include "tof/conventions.h"

namespace tof::render::test {

double gamma_q(double a, double x) {
  if (!(x > 0)) return 1.0;
  const double log_pre = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    // P(a, x) = e^-x x^a / Gamma(a) sum_n x^n / (a (a+1) ... (a+n)) (NR gser).
    double ap = a, del = 1.0 / a, sum = del;
    for (int i = 0; i < 100000; ++i) {
      ap += 1.0;
      del *= x / ap;
      sum += del;
      if (std::abs(del) < std::abs(sum) * 1e-16) break;
    }
    return 1.0 - sum * std::exp(log_pre);
  }
  // Q(a, x) = e^-x x^a / Gamma(a) * 1 / (x + 1 - a - 1 (1 - a) / (x + 3 - a - ...)) (NR gcf).
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < 1e-16) break;
  }
  return std::exp(log_pre) * h;
}

double chi2_survival(double chi2, int dof) { return gamma_q(0.5 * dof, 0.5 * chi2); }

double sidak_level(double alpha, int m) { return 1.0 - std::pow(1.0 - alpha, 1.0 / m); }

Chi2Result chi2_sphere(const DirectionSampler& s, int n, std::uint64_t seed, int n_theta, int n_phi, int sub) {
  const int cells = n_theta * n_phi;
  std::vector<double> observed(cells, 0.0), expected(cells, 0.0);
  int valid = 0;
  for (int i = 0; i < n; ++i) {
    const SampleStream rng(seed, static_cast<std::uint64_t>(i), 0);
    glm::dvec3 w;
    if (!s.sample(rng.get(0), rng.get(1), rng.get(2), w)) continue;
    ++valid;
    const double th = std::acos(std::clamp(w.z, -1.0, 1.0));
    double ph = std::atan2(w.y, w.x);
    if (ph < 0) ph += kTwoPi;
    const int bt = std::min(n_theta - 1, static_cast<int>(th / kPi * n_theta));
    const int bp = std::min(n_phi - 1, static_cast<int>(ph / kTwoPi * n_phi));
    observed[bt * n_phi + bp] += 1;
  }
  Chi2Result r;
  r.valid_fraction = static_cast<double>(valid) / n;
  const double dth = kPi / n_theta, dph = kTwoPi / n_phi;
  for (int bt = 0; bt < n_theta; ++bt)
    for (int bp = 0; bp < n_phi; ++bp) {
      double sum = 0;
      for (int a = 0; a < sub; ++a) {
        const double th = (bt + (a + 0.5) / sub) * dth;
        const double st = std::sin(th), ct = std::cos(th);
        for (int b = 0; b < sub; ++b) {
          const double ph = (bp + (b + 0.5) / sub) * dph;
          sum += s.pdf({st * std::cos(ph), st * std::sin(ph), ct}) * st;
        }
      }
      const double integral = sum * dth * dph / (sub * sub);
      expected[bt * n_phi + bp] = n * integral;
      r.pdf_integral += integral;
    }
  double pool_o = 0, pool_e = 0;
  int used = 0;
  for (int k = 0; k < cells; ++k) {
    if (expected[k] < 5.0) {
      pool_o += observed[k];
      pool_e += expected[k];
      ++r.pooled;
      continue;
    }
    r.chi2 += (observed[k] - expected[k]) * (observed[k] - expected[k]) / expected[k];
    ++used;
  }
  if (pool_e > 0) {
    // The pooled cell (Mitsuba: merged low-expectation cells); an observation where the pdf
    // says none at all gives chi2 = inf, i.e. p = 0.
    r.chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
    ++used;
  } else if (pool_o > 0) {
    r.chi2 = INFINITY;
  }
  r.dof = used - 1;
  r.p_value = std::isfinite(r.chi2) ? chi2_survival(r.chi2, r.dof) : 0.0;
  return r;
}

}  // namespace tof::render::test
