// The BSDF lobes (sim/render/lobes.h, fluorescence.h) and their composition (surface_bsdf.h):
// each sampled lobe's pdf integrates to its probability of a valid sample, samples are
// distributed as the pdf (chi-square), a sample's weight is f |cos| / pdf with f = eval and
// pdf = pdf(); energy conservation and reciprocity; the smooth lobes' Fresnel split and
// directions. Expected values from the closed forms (Lambertian albedo, R + T = 1, Snell's law).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "chi2.h"
#include "sim/render/fluorescence.h"
#include "sim/render/lobes.h"
#include "sim/render/rng.h"
#include "sim/render/sampler.h"
#include "sim/render/surface_bsdf.h"
#include "tof/conventions.h"

namespace tof::render {
namespace {

using test::chi2_sphere;
using test::DirectionSampler;

glm::dvec3 dir(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Midpoint quadrature of g(w) over the sphere in (theta, phi).
glm::dvec3 sphere_integral(const std::function<glm::dvec3(const glm::dvec3&)>& g, int nt = 360, int np = 720) {
  glm::dvec3 sum(0.0);
  const double dt = kPi / nt, dp = kTwoPi / np;
  for (int i = 0; i < nt; ++i) {
    const double th = (i + 0.5) * dt;
    for (int j = 0; j < np; ++j) sum += g(dir(th, (j + 0.5) * dp)) * std::sin(th);
  }
  return sum * dt * dp;
}

constexpr int kSamples = 200000;
constexpr double kLevel = 1e-3;  // per-test chi-square significance

// The checks shared by every sampled lobe: sample -> (wi, weight, pdf) agrees with eval and
// pdf; the pdf integrates to the fraction of valid samples; chi-square fit.
template <class Lobe, class Sample>
void check_sampled_lobe(const Lobe& lobe, const glm::dvec3& wo, const Sample& sample, const char* what) {
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const SampleStream r(3, static_cast<std::uint64_t>(i), 0);
    const BsdfSample s = sample(r.get(0), r.get(1), r.get(2));
    if (!s.valid) continue;
    ++checked;
    const double pdf = lobe.pdf(wo, s.wi);
    EXPECT_NEAR(s.pdf, pdf, 1e-9 * pdf) << what;
    const glm::dvec3 w = glm::dvec3(lobe.eval(wo, s.wi)) * (std::abs(s.wi.z) / pdf);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.weight[c], w[c], 1e-9 * (1.0 + w[c])) << what;
  }
  EXPECT_GT(checked, 1000) << what;
  DirectionSampler ds;
  ds.sample = [&](double u0, double u1, double u2, glm::dvec3& w) {
    const BsdfSample s = sample(u0, u1, u2);
    w = s.wi;
    return s.valid;
  };
  ds.pdf = [&](const glm::dvec3& w) { return lobe.pdf(wo, w); };
  const test::Chi2Result r = chi2_sphere(ds, kSamples, 11);
  EXPECT_NEAR(r.pdf_integral, r.valid_fraction, 5e-3) << what;
  EXPECT_GT(r.p_value, kLevel) << what << " chi2 " << r.chi2 << " dof " << r.dof;
}

TEST(Lobes, DiffuseTransmissionIsALambertianBackLobe) {
  DiffuseTransmissionLobe l;
  l.rgb = {0.3, 0.5, 0.7};
  const glm::dvec3 wo = glm::normalize(glm::dvec3(0.3, -0.2, 0.9));
  check_sampled_lobe(
      l, wo, [&](double, double u1, double u2) { return l.sample(wo, u1, u2); }, "diffuse transmission");
  // Albedo int f |cos| = rgb, all of it on the back side; pdf integrates to 1.
  const glm::dvec3 a = sphere_integral([&](const glm::dvec3& w) { return l.eval(wo, w) * std::abs(w.z); });
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], l.rgb[c], 1e-4);
  const glm::dvec3 p = sphere_integral([&](const glm::dvec3& w) { return glm::dvec3(l.pdf(wo, w)); });
  EXPECT_NEAR(p.x, 1.0, 1e-4);
  // Symmetric under wo <-> -wi (both on their own side).
  const glm::dvec3 wi = glm::normalize(glm::dvec3(-0.5, 0.1, -0.6));
  EXPECT_EQ(l.eval(wo, wi), l.eval(-wi, -wo));
}

TEST(Lobes, FluorescentLobeReemitsItsAlbedo) {
  scene::Material m;
  m.fluorescence = scene::Fluorescence{2e-9, 0.8};
  const glm::dvec3 base(0.2, 0.4, 0.3);
  const FluorescentLobe l = fluorescent_lobe(m, base);
  EXPECT_NEAR(l.albedo, 0.8 * (1.0 - 0.3), 1e-15);  // quantum yield x absorbed share 1 - mean(base)
  EXPECT_EQ(l.tau, 2e-9);
  const glm::dvec3 wo = glm::normalize(glm::dvec3(-0.4, 0.3, 0.5));
  check_sampled_lobe(
      l, wo, [&](double, double u1, double u2) { return l.sample(wo, u1, u2); }, "fluorescent");
  const glm::dvec3 a = sphere_integral([&](const glm::dvec3& w) { return glm::dvec3(l.eval(wo, w) * std::abs(w.z)); });
  EXPECT_NEAR(a.x, l.albedo, 1e-4);
  EXPECT_FALSE(l.sample(glm::dvec3(0, 0, -1), 0.3, 0.4).valid);  // no emission from behind
  EXPECT_EQ(l.eval_scaled(wo, glm::dvec3(0, 0, 1), 0.5), 0.5 * l.albedo / kPi);
  // The exponential delay: mean c tau over the inverse CDF.
  double mean = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) mean += fluorescence_delay_m(l.tau, (i + 0.5) / n);
  EXPECT_NEAR(mean / n, kSpeedOfLight * l.tau, 2e-3 * kSpeedOfLight * l.tau);
}

TEST(Lobes, MetallicRoughnessSamplesAgreeConservesEnergyAndIsReciprocal) {
  struct Case {
    double metallic, roughness;
  };
  for (const Case& k : {Case{0.0, 0.5}, Case{0.5, 0.3}, Case{1.0, 0.7}}) {
    MetallicRoughnessLobe l;
    l.p.base_color = glm::dvec3(1.0);  // white: the albedo bounds energy conservation
    l.p.metallic = k.metallic;
    l.p.roughness = k.roughness;
    const glm::dvec3 wo = glm::normalize(glm::dvec3(0.5, 0.1, 0.7));
    check_sampled_lobe(
        l, wo, [&](double u0, double u1, double u2) { return l.sample(wo, u0, u1, u2); }, "metallic-roughness");
    const glm::dvec3 a = sphere_integral([&](const glm::dvec3& w) { return l.eval(wo, w) * std::abs(w.z); });
    for (int c = 0; c < 3; ++c) EXPECT_LE(a[c], 1.0 + 1e-3) << k.metallic << " " << k.roughness;
    EXPECT_GT(a.x, 0.5);
    for (int i = 0; i < 50; ++i) {
      const SampleStream r(9, static_cast<std::uint64_t>(i), 0);
      const glm::dvec3 w1 = dir(0.5 * kPi * r.get(0), kTwoPi * r.get(1));
      const glm::dvec3 w2 = dir(0.5 * kPi * r.get(2), kTwoPi * r.get(3));
      const glm::dvec3 f12 = l.eval(w1, w2), f21 = l.eval(w2, w1);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(f12[c], f21[c], 1e-12 * (1.0 + f12[c]));
    }
  }
}

TEST(Lobes, RoughDielectricSamplesAgreeWithEvalAndPdf) {
  for (bool thin : {false, true}) {
    RoughDielectric l;
    l.alpha = 0.3;
    l.eta = 1.5;
    l.thin = thin;
    const glm::dvec3 wo = glm::normalize(glm::dvec3(0.4, 0.0, 0.8));
    check_sampled_lobe(
        l, wo, [&](double u0, double u1, double u2) { return l.sample(wo, u0, u1, u2); },
        thin ? "rough sheet" : "rough interface");
  }
}

// Smooth interface n1 = 1 -> n2 = 1.5: the reflected and refracted weights sum to 1 (no
// absorption), the refracted direction obeys Snell's law, the reflected one the mirror law;
// from inside beyond the critical angle everything is reflected.
TEST(Lobes, SpecularInterfaceSplitsByFresnelAndSnell) {
  SpecularLobe l;
  l.kind = SpecularLobe::Kind::Interface;
  l.weight = 1.0;
  l.ior = 1.5;
  l.medium = 0;
  const glm::dvec3 n(0, 0, 1);
  for (double th : {0.0, 0.4, 0.9, 1.3}) {
    const glm::dvec3 wo = dir(th, 0.7);
    const DeltaBranch r = l.branch(wo, n, n, true, -1, 1.0);
    const DeltaBranch t = l.branch(wo, n, n, false, -1, 1.0);
    EXPECT_NEAR(r.weight.x + t.weight.x, 1.0, 1e-12) << th;
    EXPECT_NEAR(r.weight.x, l.reflectance(wo.z, -1, 1.0), 1e-15);
    EXPECT_NEAR(glm::length(r.wi - glm::dvec3(-wo.x, -wo.y, wo.z)), 0.0, 1e-12);
    const double sin_t = std::sqrt(1.0 - t.wi.z * t.wi.z);
    EXPECT_NEAR(1.0 * std::sin(th), 1.5 * sin_t, 1e-12) << th;
    EXPECT_LT(t.wi.z, 0.0);
    EXPECT_EQ(t.medium_after, 0);
    EXPECT_TRUE(t.through);
    // The straight shadow-ray crossing has the same transmittance and enters the medium.
    int cur = -1;
    EXPECT_NEAR(l.straight_transmittance(wo.z, cur, 1.0).x, t.weight.x, 1e-15);
    EXPECT_EQ(cur, 0);
  }
  // Inside (cur = 0, n_cur = 1.5) at 60 degrees > asin(1 / 1.5) = 41.8 degrees: TIR.
  const glm::dvec3 wo = dir(60.0 * kPi / 180.0, 0.0);
  EXPECT_EQ(l.reflectance(wo.z, 0, 1.5), 1.0);
  EXPECT_EQ(l.branch(wo, glm::dvec3(0, 0, 1), glm::dvec3(0, 0, 1), false, 0, 1.5).weight, glm::dvec3(0.0));
}

// Thin sheet: R_slab + (1 - R_slab) = 1 for a clear sheet, the transmitted part tinted and
// undeviated; mirror: the glTF metal Fresnel, base at normal incidence, 1 at grazing.
TEST(Lobes, SheetAndMirrorBranches) {
  SpecularLobe s;
  s.kind = SpecularLobe::Kind::ThinSheet;
  s.weight = 1.0;
  s.ior = 1.5;
  const glm::dvec3 n(0, 0, 1), wo = dir(0.6, 1.0);
  const DeltaBranch r = s.branch(wo, n, n, true, -1, 1.0);
  const DeltaBranch t = s.branch(wo, n, n, false, -1, 1.0);
  EXPECT_NEAR(r.weight.x + t.weight.x, 1.0, 1e-12);
  EXPECT_EQ(t.wi, -wo);
  s.base = {0.5, 1.0, 0.25};
  const DeltaBranch tt = s.branch(wo, n, n, false, -1, 1.0);
  EXPECT_NEAR(tt.weight.x, 0.5 * t.weight.x, 1e-15);
  EXPECT_NEAR(tt.weight.z, 0.25 * t.weight.z, 1e-15);

  SpecularLobe m;
  m.kind = SpecularLobe::Kind::Mirror;
  m.weight = 1.0;
  m.base = {0.9, 0.6, 0.3};
  EXPECT_TRUE(m.reflects_only());
  EXPECT_EQ(m.shadow_weight(), 0.0);  // a mirror blocks shadow rays
  const DeltaBranch b0 = m.branch(n, n, n, true, -1, 1.0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(b0.weight[c], m.base[c], 1e-15);
  const DeltaBranch bg = m.branch(dir(0.5 * kPi - 1e-4, 0.0), n, n, true, -1, 1.0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(bg.weight[c], 1.0, 1e-3);
}

// The composite as the integrator uses it: BRDF + diffuse transmission + fluorescence
// (+ a rough sheet). Its samples follow its pdf, and the mean sample weight
// estimates the albedo int f_total |cos| of eval + the fluorescent lobe.
void check_composite(bool rough) {
  {
    SurfaceBsdf b;
    b.brdf.p.base_color = {0.6, 0.5, 0.4};
    b.brdf.p.metallic = 0.2;
    b.brdf.p.roughness = 0.5;
    b.brdf.p.diffuse_scale = 1.0 - 0.4;
    b.diffuse_t.rgb = 0.4 * (1.0 - 0.2) * glm::dvec3(0.9, 0.8, 0.7);
    b.fluor.albedo = 0.2;
    b.fluor.tau = 1e-9;
    if (rough) {
      b.rough_t = 0.5;
      b.rough.alpha = 0.4;
      b.rough.thin = true;
      b.rough.eta = 1.5;
    }
    const glm::dvec3 ng(0, 0, 1);
    const Frame frame(ng);
    const glm::dvec3 wo = glm::normalize(glm::dvec3(0.2, 0.3, 0.8));
    const char* what = rough ? "with rough sheet" : "plain";
    auto f_total = [&](const glm::dvec3& wi) {
      const bool through = wi.z < 0;
      int cur_after = -1;
      return b.eval(wo, wi, through, -1, 1.0, cur_after) +
             glm::dvec3(b.fluorescent_eval(wo, wi, through, 1.0) * b.fluorescent_share());
    };
    const glm::dvec3 albedo = sphere_integral([&](const glm::dvec3& w) { return f_total(w) * std::abs(w.z); });
    const glm::dvec3 pdf_int = sphere_integral([&](const glm::dvec3& w) { return glm::dvec3(b.pdf(wo, w, -1, 1.0)); });

    Sampler sampler(5);
    std::uint64_t next = 0;
    auto draw = [&]() {
      sampler.start_pixel_sample(next++, 0);
      return b.sample(wo, frame, ng, VertexSampler(sampler, 1, 0), -1, 1.0, true);
    };
    glm::dvec3 sum(0.0), sum2(0.0);
    const int n = kSamples;
    int valid = 0;
    for (int i = 0; i < n; ++i) {
      const ScatterSample s = draw();
      if (!s.valid) continue;
      ++valid;
      const glm::dvec3 w = s.weight;
      sum += w;
      sum2 += w * w;
    }
    for (int c = 0; c < 3; ++c) {
      const double mean = sum[c] / n, sd = std::sqrt(std::max(sum2[c] / n - mean * mean, 0.0) / n);
      EXPECT_NEAR(mean, albedo[c], 5.0 * sd + 2e-3) << what << " channel " << c;
      EXPECT_LT(albedo[c], 1.0) << what;
    }
    EXPECT_NEAR(pdf_int.x, static_cast<double>(valid) / n, 1e-2) << what;

    next = 0;
    DirectionSampler ds;
    ds.sample = [&](double, double, double, glm::dvec3& w) {
      const ScatterSample s = draw();
      w = s.wi;
      return s.valid;
    };
    ds.pdf = [&](const glm::dvec3& w) { return b.pdf(wo, w, -1, 1.0); };
    const test::Chi2Result r = chi2_sphere(ds, kSamples, 13);
    EXPECT_GT(r.p_value, kLevel) << what << " chi2 " << r.chi2 << " dof " << r.dof;
  }
}

TEST(SurfaceBsdfTest, SampleWeightsEstimateTheIntegralOfEval) { check_composite(false); }
// With a rough sheet of weight t = 0.5: (1 - t) f_rest + t f_rough, sampled with the same
// probabilities, so neither branch's weight carries a 1 / t or 1 / (1 - t).
TEST(SurfaceBsdfTest, RoughMixtureSampleWeightsEstimateTheIntegralOfEval) { check_composite(true); }

}  // namespace
}  // namespace tof::render
