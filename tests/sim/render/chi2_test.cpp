// Chi-square goodness of fit of every direction sampler of the renderer against its pdf on the
// whole sphere, Pearson statistic as in Mitsuba 3 (chi2.h), rejected at
// family-wise significance 0.01 with a Sidak correction over all kCases cases of this file.
// Per case also: the pdf integrates to the sampler's probability of a valid sample (binomial
// 4 sigma plus 2e-3 for the cell quadrature), and the sample weight equals f |cos| / pdf.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "chi2.h"
#include "sim/render/bsdf.h"
#include "sim/render/medium.h"
#include "sim/render/rough_dielectric.h"
#include "tof/conventions.h"

namespace tof::render::test {
namespace {

// Cases in this file: cosine 1 + VNDF 3 + glTF BSDF 6 + HG 5 + rough dielectric 9.
constexpr int kCases = 24;
constexpr int kSamples = 300000;

glm::dvec3 dir_from_angles(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Runs the test of one case; `weight_err` is the largest relative |weight - f|cos|/pdf| seen by
// the sampler (0 for samplers without a weight).
void check(const std::string& name, const DirectionSampler& s, std::uint64_t seed, const double* weight_err = nullptr) {
  const Chi2Result r = chi2_sphere(s, kSamples, seed);
  const double level = sidak_level(0.01, kCases);
  const double v = r.valid_fraction;
  std::printf("[measured] chi2 %-28s chi2 %8.1f dof %4d p %.4f | int pdf %.5f valid %.5f | pooled %d%s\n", name.c_str(),
              r.chi2, r.dof, r.p_value, r.pdf_integral, v, r.pooled,
              weight_err ? (" | max weight error " + std::to_string(*weight_err)).c_str() : "");
  EXPECT_GT(r.dof, 30) << name;
  EXPECT_GT(r.p_value, level) << name << ": chi2 " << r.chi2 << " dof " << r.dof;
  EXPECT_NEAR(r.pdf_integral, v, 4 * std::sqrt(v * (1 - v) / kSamples) + 2e-3) << name;
  if (weight_err) {
    EXPECT_LT(*weight_err, 1e-9) << name;
  }
}

double rel_err(const glm::dvec3& a, const glm::dvec3& b) {
  double e = 0;
  for (int c = 0; c < 3; ++c) e = std::max(e, std::abs(a[c] - b[c]) / std::max(1e-300, std::abs(b[c])));
  return e;
}

// The chi-square survival function against closed forms: dof 2: exp(-x/2); dof 1:
// erfc(sqrt(x/2)); dof 4: exp(-x/2)(1 + x/2) (Abramowitz & Stegun 26.4.4-5); both branches of
// gamma_q (series below a + 1, continued fraction above) are exercised.
TEST(Chi2, SurvivalFunctionMatchesClosedForms) {
  for (double x : {0.1, 0.5, 1.0, 2.0, 3.5, 7.0, 20.0, 60.0}) {
    EXPECT_NEAR(chi2_survival(x, 2), std::exp(-x / 2), 1e-13 * (1 + std::exp(-x / 2))) << x;
    EXPECT_NEAR(chi2_survival(x, 1) / std::erfc(std::sqrt(x / 2)), 1.0, 1e-10) << x;
    EXPECT_NEAR(chi2_survival(x, 4) / (std::exp(-x / 2) * (1 + x / 2)), 1.0, 1e-10) << x;
  }
  // Large dof: the median of chi-square(k) is ~ k (1 - 2 / (9k))^3 (Wilson-Hilferty).
  const double k = 2000;
  EXPECT_NEAR(chi2_survival(k * std::pow(1 - 2 / (9 * k), 3), 2000), 0.5, 2e-3);
  EXPECT_NEAR(sidak_level(0.01, 1), 0.01, 1e-15);
  EXPECT_NEAR(1 - std::pow(1 - sidak_level(0.01, 24), 24), 0.01, 1e-14);
}

// The chi-square test can fail: a sampler checked against a slightly wrong pdf (cosine lobe
// against cos^1.1 normalised) is rejected.
TEST(Chi2, RejectsAWrongPdf) {
  DirectionSampler s;
  s.sample = [](double, double u1, double u2, glm::dvec3& w) {
    w = sample_cosine_hemisphere(u1, u2);
    return true;
  };
  s.pdf = [](const glm::dvec3& w) { return w.z > 0 ? std::pow(w.z, 1.1) * 2.1 / kTwoPi : 0.0; };
  const Chi2Result r = chi2_sphere(s, kSamples, 3);
  std::printf("[measured] chi2 wrong pdf: chi2 %.1f dof %d p %.3g\n", r.chi2, r.dof, r.p_value);
  EXPECT_LT(r.p_value, 1e-6);
}

TEST(Chi2, CosineHemisphere) {
  DirectionSampler s;
  s.sample = [](double, double u1, double u2, glm::dvec3& w) {
    w = sample_cosine_hemisphere(u1, u2);
    return true;
  };
  s.pdf = [](const glm::dvec3& w) { return pdf_cosine_hemisphere(w); };
  check("cosine_hemisphere", s, 1);
}

// sample_ggx_vndf mapped to the mirror direction about h, against pdf_ggx_reflection;
// reflections below the horizon are invalid.
TEST(Chi2, GgxVisibleNormalReflection) {
  const double cases[3][2] = {{0.1, 0.4}, {0.5, 1.2}, {1.0, 0.8}};  // alpha, theta_o
  for (const auto& c : cases) {
    const double alpha = c[0];
    const glm::dvec3 wo = dir_from_angles(c[1], 0.7);
    DirectionSampler s;
    s.sample = [&](double, double u1, double u2, glm::dvec3& w) {
      const glm::dvec3 h = sample_ggx_vndf(wo, alpha, u1, u2);
      w = 2.0 * glm::dot(wo, h) * h - wo;
      return w.z > 0;
    };
    s.pdf = [&](const glm::dvec3& w) { return pdf_ggx_reflection(wo, w, alpha); };
    check("vndf_a" + std::to_string(alpha).substr(0, 4) + "_th" + std::to_string(c[1]).substr(0, 3), s, 2);
  }
}

// bsdf_sample against bsdf_pdf (glTF metallic-roughness), weight = bsdf_eval cos / pdf.
TEST(Chi2, GltfBsdf) {
  struct C {
    BsdfParams p;
    double theta_o;
    const char* name;
  };
  const C cases[] = {{{{0.5, 0.5, 0.5}, 0.0, 1.0, true}, 0.5, "bsdf_lambertian"},
                     {{{0.8, 0.4, 0.2}, 0.0, 1.0, false}, 0.3, "bsdf_dielectric_r1"},
                     {{{0.8, 0.4, 0.2}, 0.0, 0.5, false}, 1.2, "bsdf_dielectric_r05_grazing"},
                     {{{0.9, 0.6, 0.3}, 0.5, 0.4, false}, 0.8, "bsdf_half_metal_r04"},
                     {{{0.95, 0.64, 0.54}, 1.0, 0.5, false}, 0.6, "bsdf_metal_r05"},
                     {{{0.95, 0.64, 0.54}, 1.0, 0.35, false}, 1.3, "bsdf_metal_r035_grazing"}};
  for (const C& c : cases) {
    const glm::dvec3 wo = dir_from_angles(c.theta_o, 0.7);
    double werr = 0;
    DirectionSampler s;
    s.sample = [&](double u0, double u1, double u2, glm::dvec3& w) {
      const BsdfSample b = bsdf_sample(c.p, wo, u0, u1, u2);
      if (!b.valid) return false;
      w = b.wi;
      werr = std::max(werr, std::abs(b.pdf - bsdf_pdf(c.p, wo, w)) / b.pdf);
      werr = std::max(werr, rel_err(b.weight, bsdf_eval(c.p, wo, w) * (w.z / b.pdf)));
      return true;
    };
    s.pdf = [&](const glm::dvec3& w) { return bsdf_pdf(c.p, wo, w); };
    check(c.name, s, 4, &werr);
  }
}

// Henyey-Greenstein: hg_sample around an oblique travel direction against hg_phase (the
// renderer's weight phase / pdf is 1, so the pdf is the phase function itself).
TEST(Chi2, HenyeyGreenstein) {
  const glm::dvec3 dir = glm::normalize(glm::dvec3(0.3, -0.5, 0.8));
  for (double g : {-0.8, -0.3, 0.0, 0.4, 0.85}) {
    DirectionSampler s;
    s.sample = [&](double, double u1, double u2, glm::dvec3& w) {
      w = hg_sample(dir, g, u1, u2);
      return true;
    };
    s.pdf = [&](const glm::dvec3& w) { return hg_phase(glm::dot(dir, w), g); };
    check("hg_g" + std::to_string(g).substr(0, 5), s, 6);
  }
}

// Rough dielectric (rough_dielectric.h): reflection + transmission on the sphere; solids seen
// from above (entering, eta = n) and from below (leaving, wo.z < 0, with total internal
// reflection beyond the critical angle), and thin sheets.
TEST(Chi2, RoughDielectric) {
  struct C {
    RoughDielectric p;
    double theta_o;
    const char* name;
  };
  const glm::dvec3 w1(1.0);
  const C cases[] = {{{0.1, 1.5, false, w1}, 0.3, "rough_enter_n15_a01"},
                     {{0.3, 1.5, false, w1}, 1.0, "rough_enter_n15_a03"},
                     {{0.6, 1.33, false, w1}, 0.7, "rough_enter_n133_a06"},
                     {{0.2, 2.4, false, w1}, 1.3, "rough_enter_n24_a02_grazing"},
                     {{0.15, 1.5, false, w1}, kPi - 0.3, "rough_leave_n15_a015"},
                     {{0.4, 1.5, false, w1}, kPi - 0.9, "rough_leave_n15_a04_tir"},
                     {{0.25, 1.33, false, w1}, kPi - 0.6, "rough_leave_n133_a025"},
                     {{0.1, 1.5, true, {0.9, 0.7, 0.5}}, 0.4, "rough_sheet_a01"},
                     {{0.5, 1.5, true, {0.9, 0.7, 0.5}}, 1.1, "rough_sheet_a05"}};
  for (const C& c : cases) {
    const glm::dvec3 wo = dir_from_angles(c.theta_o, 0.7);
    double werr = 0;
    DirectionSampler s;
    s.sample = [&](double u0, double u1, double u2, glm::dvec3& w) {
      const BsdfSample b = rough_dielectric_sample(c.p, wo, u0, u1, u2);
      if (!b.valid) return false;
      w = b.wi;
      werr = std::max(werr, std::abs(b.pdf - rough_dielectric_pdf(c.p, wo, w)) / b.pdf);
      werr = std::max(werr, rel_err(b.weight, rough_dielectric_eval(c.p, wo, w) * (std::abs(w.z) / b.pdf)));
      return true;
    };
    s.pdf = [&](const glm::dvec3& w) { return rough_dielectric_pdf(c.p, wo, w); };
    check(c.name, s, 8, &werr);
  }
}

}  // namespace
}  // namespace tof::render::test
