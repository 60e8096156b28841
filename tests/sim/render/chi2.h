// Pearson chi-square goodness-of-fit of a direction sampler against its pdf on the whole sphere,
// after Mitsuba 3's chi2 test (mitsuba/python/chi2.py): a histogram of sampled directions over
// a (theta, phi) grid, expected counts n * (numerical integral of the pdf over each cell), cells
// with expected count < 5 pooled into one, p-value from the chi-square survival function.
#pragma once

#include <cstdint>
#include <functional>

#include <glm/glm.hpp>

namespace tof::render::test {

// Regularized upper incomplete gamma Q(a, x) = Gamma(a, x) / Gamma(a), a > 0, x >= 0: series
// for x < a + 1 (then Q = 1 - P) and the modified-Lentz continued fraction otherwise
// (Press et al., Numerical Recipes 3rd ed., sec. 6.2, gser / gcf), relative accuracy ~1e-14.
double gamma_q(double a, double x);

// Chi-square survival function: P(X >= chi2) for X ~ chi-square with dof degrees of freedom,
// = Q(dof / 2, chi2 / 2).
double chi2_survival(double chi2, int dof);

// Per-case significance of m tests at family-wise level alpha (Sidak): 1 - (1 - alpha)^(1/m).
double sidak_level(double alpha, int m);

// A sampler: sample(u0, u1, u2, w) returns false for an invalid sample, else the direction w;
// pdf(w) its solid-angle density (1/sr).
struct DirectionSampler {
  std::function<bool(double, double, double, glm::dvec3&)> sample;
  std::function<double(const glm::dvec3&)> pdf;
};

struct Chi2Result {
  double chi2 = 0;
  int dof = 0;
  double p_value = 0;
  double pdf_integral = 0;    // numerical integral of pdf over the sphere
  double valid_fraction = 0;  // fraction of valid samples
  int pooled = 0;             // cells pooled (expected < 5)
};

// n samples with the uniforms of SampleStream(seed, i, 0) dims 0..2; grid of n_theta x n_phi
// cells uniform in theta in [0, pi] and phi in [0, 2 pi) (z = cos theta), each integrated by a
// sub x sub midpoint rule of pdf(w) sin(theta).
Chi2Result chi2_sphere(const DirectionSampler& s, int n, std::uint64_t seed, int n_theta = 32, int n_phi = 64,
                       int sub = 24);

}  // namespace tof::render::test
