// Sampling and evaluation of the reflection models (sim/render/bsdf.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "sim/render/bsdf.h"
#include "sim/render/rng.h"
#include "tof/conventions.h"

namespace tof::render {
namespace {

glm::dvec3 dir_from_angles(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Microfacet normalisation: integral of D(h) cos(theta_h) over the hemisphere = 1
// (Walter et al. 2007, eq. 4), here 2 pi int_0^1 D(mu) mu dmu by the midpoint rule.
TEST(Ggx, DistributionIsNormalised) {
  for (double alpha : {0.05, 0.2, 0.5, 1.0}) {
    const int n = 400000;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      const double mu = (i + 0.5) / n;
      sum += ggx_d(mu, alpha) * mu;
    }
    EXPECT_NEAR(kTwoPi * sum / n, 1.0, 1e-3) << alpha;
  }
}

// Smith masking: the projected area of visible microfacets equals that of the macro surface,
// int G1(wo, h) max(0, wo.h) D(h) dh = cos(theta_o) (Heitz 2014, eq. 5), with
// G1 = 1 / (1 + Lambda(wo)) for GGX (no dependence on h in the upper region). Quadrature in
// (theta_h, phi_h).
TEST(Ggx, SmithMaskingConservesProjectedArea) {
  for (double alpha : {0.3, 0.8})
    for (double theta_o : {0.2, 1.0, 1.4}) {
      const glm::dvec3 wo = dir_from_angles(theta_o, 0.3);
      const int nt = 1000, np = 400;
      double sum = 0;
      for (int i = 0; i < nt; ++i)
        for (int j = 0; j < np; ++j) {
          const double th = (i + 0.5) / nt * kPi / 2, ph = (j + 0.5) / np * kTwoPi;
          const glm::dvec3 h = dir_from_angles(th, ph);
          sum += std::max(0.0, glm::dot(wo, h)) * ggx_d(h.z, alpha) * std::sin(th);
        }
      sum *= (kPi / 2 / nt) * (kTwoPi / np);
      const double g1 = 1.0 / (1.0 + ggx_lambda(wo.z, alpha));
      EXPECT_NEAR(g1 * sum, wo.z, 2e-3 * wo.z + 1e-4) << alpha << " " << theta_o;
    }
}

// The glTF BRDF is reciprocal: f(wo, wi) = f(wi, wo) (v.h = l.h; V and D symmetric).
TEST(Bsdf, Reciprocal) {
  const BsdfParams p{{0.8, 0.5, 0.2}, 0.3, 0.4, false};
  for (double a : {0.1, 0.7, 1.3})
    for (double b : {0.2, 1.0, 1.5}) {
      const glm::dvec3 wo = dir_from_angles(a, 0.4), wi = dir_from_angles(b, 2.5);
      const glm::dvec3 f1 = bsdf_eval(p, wo, wi), f2 = bsdf_eval(p, wi, wo);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(f1[c], f2[c], 1e-12 * (1 + f1[c]));
    }
}

struct Case {
  BsdfParams p;
  double theta_o;
  const char* name;
};

std::string case_name(const ::testing::TestParamInfo<Case>& i) { return i.param.name; }
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class BsdfSampling : public ::testing::TestWithParam<Case> {};
class BsdfSamplingWithDiffuse : public ::testing::TestWithParam<Case> {};

// Sampler and pdf agree: with wi drawn by bsdf_sample, E[1 / pdf(wi)] = the solid angle of
// the sampled support = 2 pi for any material with a diffuse lobe (the cosine lobe covers the
// hemisphere). 2e5 samples: standard error well below the 1.5 % tolerance.
TEST_P(BsdfSamplingWithDiffuse, InversePdfIntegratesHemisphere) {
  const Case c = GetParam();
  const glm::dvec3 wo = dir_from_angles(c.theta_o, 0.7);
  const int n = 200000;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const SampleStream rng(7, static_cast<std::uint64_t>(i), 0);
    const BsdfSample s = bsdf_sample(c.p, wo, rng.get(0), rng.get(1), rng.get(2));
    if (!s.valid) continue;
    EXPECT_NEAR(s.pdf, bsdf_pdf(c.p, wo, s.wi), 1e-9 * s.pdf);
    sum += 1.0 / s.pdf;
  }
  EXPECT_NEAR(sum / n / kTwoPi, 1.0, 0.015);
}

// Directional albedo two ways: E[weight] of bsdf_sample against a deterministic quadrature
// of int f(wo, wi) cos(theta_i) dwi (independent of the sampler). 1 % per channel.
TEST_P(BsdfSampling, WeightMatchesQuadratureAlbedo) {
  const Case c = GetParam();
  const glm::dvec3 wo = dir_from_angles(c.theta_o, 0.7);
  const int n = 200000;
  glm::dvec3 mc(0.0);
  for (int i = 0; i < n; ++i) {
    const SampleStream rng(11, static_cast<std::uint64_t>(i), 0);
    const BsdfSample s = bsdf_sample(c.p, wo, rng.get(0), rng.get(1), rng.get(2));
    if (s.valid) mc += s.weight;
  }
  mc /= n;
  // Quadrature in (mu = cos theta_i, phi), midpoint rule; fine enough for roughness >= 0.3.
  const int nm = 1500, np = 600;
  glm::dvec3 q(0.0);
  for (int i = 0; i < nm; ++i)
    for (int j = 0; j < np; ++j) {
      const double mu = (i + 0.5) / nm, ph = (j + 0.5) / np * kTwoPi;
      const double st = std::sqrt(1 - mu * mu);
      const glm::dvec3 wi(st * std::cos(ph), st * std::sin(ph), mu);
      q += bsdf_eval(c.p, wo, wi) * mu;
    }
  q *= (1.0 / nm) * (kTwoPi / np);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mc[k] / q[k], 1.0, 0.01) << k << " albedo " << q[k];
  if (c.p.lambertian) {  // Lambertian albedo = base colour (closed form)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(q[k], c.p.base_color[k], 1e-3);
  }
}

// Pearson chi-square test of bsdf_sample against bsdf_pdf (pbrt-v4 / Mitsuba style):
// 10 x 20 bins in (cos theta_i, phi), expected counts n * integral of pdf over the bin
// (8 x 8 midpoint rule per bin), bins with expected < 5 merged into one. The statistic is
// compared with the chi-square quantile for p = 1e-3 (Wilson-Hilferty approximation).
// Samples below the horizon (invalid) form their own cell: expected n * (1 - sum of bins).
TEST_P(BsdfSampling, ChiSquareAgainstPdf) {
  const Case c = GetParam();
  const glm::dvec3 wo = dir_from_angles(c.theta_o, 0.7);
  const int nt = 10, np = 20, n = 200000, sub = 8;
  std::vector<double> observed(nt * np + 1, 0.0), expected(nt * np + 1, 0.0);
  for (int i = 0; i < n; ++i) {
    const SampleStream rng(5, static_cast<std::uint64_t>(i), 0);
    const BsdfSample s = bsdf_sample(c.p, wo, rng.get(0), rng.get(1), rng.get(2));
    if (!s.valid) {
      observed[nt * np] += 1;
      continue;
    }
    double ph = std::atan2(s.wi.y, s.wi.x);
    if (ph < 0) ph += kTwoPi;
    const int bt = std::min(nt - 1, static_cast<int>(s.wi.z * nt));
    const int bp = std::min(np - 1, static_cast<int>(ph / kTwoPi * np));
    observed[bt * np + bp] += 1;
  }
  double inside = 0;
  for (int bt = 0; bt < nt; ++bt)
    for (int bp = 0; bp < np; ++bp) {
      double sum = 0;
      for (int a = 0; a < sub; ++a)
        for (int b = 0; b < sub; ++b) {
          const double mu = (bt + (a + 0.5) / sub) / nt, ph = (bp + (b + 0.5) / sub) / np * kTwoPi;
          const double st = std::sqrt(1 - mu * mu);
          sum += bsdf_pdf(c.p, wo, {st * std::cos(ph), st * std::sin(ph), mu});
        }
      const double integral = sum / (sub * sub) * (1.0 / nt) * (kTwoPi / np);
      expected[bt * np + bp] = n * integral;
      inside += integral;
    }
  expected[nt * np] = n * std::max(0.0, 1.0 - inside);
  double chi2 = 0, pool_o = 0, pool_e = 0;
  int dof = -1;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    if (expected[k] < 5) {
      pool_o += observed[k];
      pool_e += expected[k];
      continue;
    }
    chi2 += (observed[k] - expected[k]) * (observed[k] - expected[k]) / expected[k];
    ++dof;
  }
  if (pool_e >= 5) {
    chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
    ++dof;
  } else {
    EXPECT_LT(pool_o, 20) << "samples where the pdf says almost none";
  }
  ASSERT_GT(dof, 20);
  // Wilson-Hilferty: chi2_q(k) ~ k (1 - 2/(9k) + z sqrt(2/(9k)))^3, z(1 - 1e-3) = 3.090.
  const double k = dof, z = 3.090;
  const double limit = k * std::pow(1 - 2 / (9 * k) + z * std::sqrt(2 / (9 * k)), 3);
  EXPECT_LT(chi2, limit) << "dof " << dof;
  std::printf("[measured] chi2 %.1f dof %d limit %.1f\n", chi2, dof, limit);
}

const Case kDiffuseCases[] = {{{{0.5, 0.5, 0.5}, 0.0, 1.0, true}, 0.5, "lambertian"},
                              {{{0.8, 0.4, 0.2}, 0.0, 1.0, false}, 0.3, "dielectric_rough"},
                              {{{0.8, 0.4, 0.2}, 0.0, 0.5, false}, 1.2, "dielectric_grazing"},
                              {{{0.9, 0.6, 0.3}, 0.5, 0.4, false}, 0.8, "half_metal"}};
const Case kMetalCases[] = {{{{0.95, 0.64, 0.54}, 1.0, 0.5, false}, 0.6, "metal_r05"},
                            {{{0.95, 0.64, 0.54}, 1.0, 0.3, false}, 1.0, "metal_r03"}};

INSTANTIATE_TEST_SUITE_P(Materials, BsdfSamplingWithDiffuse, ::testing::ValuesIn(kDiffuseCases), case_name);
INSTANTIATE_TEST_SUITE_P(Materials, BsdfSampling, ::testing::ValuesIn(kDiffuseCases), case_name);
INSTANTIATE_TEST_SUITE_P(Metals, BsdfSampling, ::testing::ValuesIn(kMetalCases), case_name);

}  // namespace
}  // namespace tof::render
