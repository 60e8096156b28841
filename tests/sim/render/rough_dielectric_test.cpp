// Rough dielectric (sim/render/rough_dielectric.h): smooth limit against
// Fresnel's sine / tangent laws and the thin-slab sum, basic-radiance reciprocity, energy
// conservation (white furnace), and renders of rough sheets and slabs. The sampler itself is
// chi-square tested in chi2_test.cpp. Hemispherical integrals here are deterministic
// quadratures of rough_dielectric_eval (no sampling code involved).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>

#include "sim/render/bsdf.h"
#include "sim/render/render.h"
#include "sim/render/rough_dielectric.h"
#include "test_scenes.h"
#include "tof/conventions.h"

namespace tof::render::test {
namespace {

glm::dvec3 dir_from_angles(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Unpolarized reflectance at incidence ti from index 1 into relative index n (n < 1 allowed,
// 1 beyond the critical angle): Fresnel's sine / tangent laws (Born & Wolf eq. 1.5.21-22).
double fresnel_reference(double ti, double n, double* rs_out = nullptr, double* rp_out = nullptr) {
  double rs, rp;
  if (ti == 0) {
    rs = rp = std::pow((n - 1) / (n + 1), 2);
  } else if (std::sin(ti) / n >= 1) {
    rs = rp = 1;
  } else {
    const double tt = std::asin(std::sin(ti) / n);
    rs = std::pow(std::sin(ti - tt) / std::sin(ti + tt), 2);
    rp = std::pow(std::tan(ti - tt) / std::tan(ti + tt), 2);
  }
  if (rs_out) *rs_out = rs;
  if (rp_out) *rp_out = rp;
  return 0.5 * (rs + rp);
}

// Thin non-absorbing slab: per polarization R + T^2 R / (1 - R^2), T = 1 - R, averaged.
double slab_reference(double ti, double n) {
  double rs, rp;
  fresnel_reference(ti, n, &rs, &rp);
  auto slab = [](double R) { return R + (1 - R) * (1 - R) * R / (1 - R * R); };
  return 0.5 * (slab(rs) + slab(rp));
}

// int f(wo, wi) |cos_i| dwi over the hemisphere sign(wi.z) = side, by a log-polar midpoint rule
// around the unit direction c (the lobe's peak): wi = cos r c + sin r (cos psi t1 + sin psi t2),
// r = r0 (e^s - 1) for s uniform in [0, ln(1 + pi / r0)] (dense near c, covering the sphere).
glm::dvec3 lobe_integral(const std::function<glm::dvec3(const glm::dvec3&)>& f, double alpha, const glm::dvec3& c,
                         int side) {
  const double r0 = alpha / 20;
  const int ns = 3000, npsi = 192;
  const double smax = std::log(1 + kPi / r0);
  const glm::dvec3 a = std::abs(c.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
  const glm::dvec3 t1 = glm::normalize(glm::cross(a, c)), t2 = glm::cross(c, t1);
  glm::dvec3 sum(0.0);
  for (int i = 0; i < ns; ++i) {
    const double s = (i + 0.5) / ns * smax, r = r0 * (std::exp(s) - 1);
    const double jac = std::sin(r) * r0 * std::exp(s) * (smax / ns) * (kTwoPi / npsi);
    for (int j = 0; j < npsi; ++j) {
      const double ps = (j + 0.5) / npsi * kTwoPi;
      const glm::dvec3 wi = std::cos(r) * c + std::sin(r) * (std::cos(ps) * t1 + std::sin(ps) * t2);
      if (wi.z * side <= 0) continue;
      sum += f(wi) * (std::abs(wi.z) * jac);
    }
  }
  return sum;
}

struct Split {
  double R = 0, T = 0;
};
// Reflected and transmitted fractions seen from wo (mean over rgb for the tinted sheet).
Split split(const RoughDielectric& p, const glm::dvec3& wo) {
  const double up = wo.z > 0 ? 1 : -1;
  const glm::dvec3 refl(-wo.x, -wo.y, wo.z);
  // Transmission peak: Snell's law about the macro normal (relative index from wo's side).
  const double e = wo.z > 0 ? p.eta : 1 / p.eta, ci = std::abs(wo.z);
  glm::dvec3 trans = -wo;
  const double s2 = (1 - ci * ci) / (e * e);
  if (!p.thin && s2 < 1) trans = glm::normalize(-wo / e + (ci / e - std::sqrt(1 - s2)) * glm::dvec3(0, 0, up));
  auto f = [&](const glm::dvec3& wi) { return rough_dielectric_eval(p, wo, wi); };
  const glm::dvec3 r = lobe_integral(f, p.alpha, refl, static_cast<int>(up));
  const glm::dvec3 t = lobe_integral(f, p.alpha, trans, -static_cast<int>(up));
  return {(r.x + r.y + r.z) / 3, (t.x + t.y + t.z) / 3};
}

// Roughness 0.02 (alpha clamped to kMinAlpha = 1e-3): reflected and transmitted fractions equal
// the smooth interface's F and 1 - F (basic radiance: no n^2, docs/materials.md) entering
// (n = 1.5) and leaving (wo inside, relative 1 / 1.5, total internal reflection at 60 deg), and the
// smooth sheet's R_slab and (1 - R_slab) tint, within 1 %.
TEST(RoughDielectric, SmoothLimitMatchesFresnel) {
  const double n = 1.5;
  const RoughDielectric solid{rough_alpha(0.02), n, false, glm::dvec3(1.0)};
  for (double deg : {0.0, 30.0, 60.0, 80.0}) {
    const double th = deg * kPi / 180;
    const Split s = split(solid, dir_from_angles(th, 0.3));
    const double F = fresnel_reference(th, n);
    std::printf("[measured] rough 0.02 entering %2.0f deg: R %.6f (F %.6f, ratio %.5f) T %.6f (1-F %.6f, ratio %.5f)\n",
                deg, s.R, F, s.R / F, s.T, 1 - F, s.T / (1 - F));
    EXPECT_NEAR(s.R / F, 1.0, 0.01) << deg;
    EXPECT_NEAR(s.T / (1 - F), 1.0, 0.01) << deg;
  }
  for (double deg : {0.0, 20.0, 35.0, 60.0}) {
    const double th = deg * kPi / 180;
    const Split s = split(solid, dir_from_angles(kPi - th, 0.3));  // inside the glass
    const double F = fresnel_reference(th, 1 / n);
    std::printf("[measured] rough 0.02 leaving  %2.0f deg: R %.6f (F %.6f) T %.6f (1-F %.6f)\n", deg, s.R, F, s.T,
                1 - F);
    EXPECT_NEAR(s.R / F, 1.0, 0.01) << deg;
    if (F < 1) {
      EXPECT_NEAR(s.T / (1 - F), 1.0, 0.01) << deg;
    } else {
      EXPECT_LT(s.T, 1e-3) << deg;  // total internal reflection: only the lobe's tail crosses
    }
  }
  const RoughDielectric sheet{rough_alpha(0.02), n, true, glm::dvec3(0.9, 0.6, 0.3)};
  for (double deg : {0.0, 30.0, 60.0, 80.0}) {
    const double th = deg * kPi / 180;
    const Split s = split(sheet, dir_from_angles(th, 0.3));
    const double R = slab_reference(th, n), T = (1 - R) * 0.6;
    std::printf("[measured] rough 0.02 sheet    %2.0f deg: R %.6f (R_slab %.6f) T %.6f ((1-R_slab) mean tint %.6f)\n",
                deg, s.R, R, s.T, T);
    EXPECT_NEAR(s.R / R, 1.0, 0.01) << deg;
    EXPECT_NEAR(s.T / T, 1.0, 0.01) << deg;
  }
}

// Basic-radiance reciprocity (rough_dielectric.h, from Veach's f(i->o) / n_o^2 = f(o->i) / n_i^2):
// f~(wo, wi) / n_i^2 = f~(wi, wo) / n_o^2 with n = 1 above and eta below; reflection on either
// side and the thin sheet are symmetric.
TEST(RoughDielectric, BasicRadianceReciprocity) {
  for (double eta : {1.33, 1.5, 2.4}) {
    for (double alpha : {0.05, 0.3, 0.8}) {
      const RoughDielectric p{alpha, eta, false, glm::dvec3(1.0)};
      const RoughDielectric sheet{alpha, eta, true, glm::dvec3(0.8)};
      int nonzero = 0, pairs = 0;
      for (double a : {0.1, 0.6, 1.2})
        for (double b : {0.2, 0.9, 1.4}) {
          // Refraction pairs on opposite azimuths (where Snell's law sends light) and skewed.
          const glm::dvec3 up = dir_from_angles(a, 0.4);
          for (double phi : {0.4 + kPi, 2.9}) {
            const glm::dvec3 down = dir_from_angles(kPi - b, phi);
            const double f1 = rough_dielectric_eval(p, up, down).x;  // n_o = 1, n_i = eta
            const double f2 = rough_dielectric_eval(p, down, up).x;  // n_o = eta, n_i = 1
            ++pairs;
            if (f1 > 0) ++nonzero;
            EXPECT_NEAR(f1 / (eta * eta), f2, 1e-10 * f2) << eta << " " << alpha << " " << a << " " << b;
            EXPECT_EQ(f1 > 0, f2 > 0);
          }
          const glm::dvec3 down = dir_from_angles(kPi - b, 0.4 + kPi);
          const glm::dvec3 up2 = dir_from_angles(b, 2.0), down2 = dir_from_angles(kPi - a, 1.0);
          EXPECT_NEAR(rough_dielectric_eval(p, up, up2).x, rough_dielectric_eval(p, up2, up).x, 1e-12);
          EXPECT_NEAR(rough_dielectric_eval(p, down, down2).x, rough_dielectric_eval(p, down2, down).x, 1e-12);
          EXPECT_NEAR(rough_dielectric_eval(sheet, up, down).x, rough_dielectric_eval(sheet, down, up).x, 1e-12);
        }
      EXPECT_GE(nonzero, pairs / 3) << "too few refraction pairs with f > 0: " << eta << " " << alpha;
    }
  }
}

// White furnace: R + T <= 1 for every alpha and angle (single scattering loses energy to the
// masking term and to reflections below the horizon, never gains); the loss is printed.
// Independent cross-check of the sheet: with tint 1 its R + T = int D_wo(h) G1(wi) dh does not
// depend on the Fresnel split, so it is the single-scattering albedo of a perfect GGX
// conductor. The glTF metal BRDF (bsdf_eval, metallic 1, base 1: F = 1, height-correlated
// Smith V of the glTF spec) equals the separable form at normal incidence (Lambda(wo) = 0)
// and is larger elsewhere (1 / (1 + Lo + Li) >= 1 / ((1 + Lo)(1 + Li))).
TEST(RoughDielectric, WhiteFurnaceNeverGainsEnergy) {
  for (double alpha : {0.1, 0.25, 0.5, 1.0}) {
    for (double deg : {0.0, 45.0, 75.0}) {
      const double th = deg * kPi / 180;
      const RoughDielectric solid{alpha, 1.5, false, glm::dvec3(1.0)};
      const RoughDielectric sheet{alpha, 1.5, true, glm::dvec3(1.0)};
      const Split in = split(solid, dir_from_angles(th, 0.3));
      const Split out = split(solid, dir_from_angles(kPi - th, 0.3));
      const glm::dvec3 wo = dir_from_angles(th, 0.3);
      const Split sh = split(sheet, wo);
      BsdfParams metal;
      metal.base_color = glm::dvec3(1.0);
      metal.metallic = 1.0;
      metal.roughness = std::sqrt(alpha);
      const glm::dvec3 ec =
          lobe_integral([&](const glm::dvec3& wi) { return bsdf_eval(metal, wo, wi); }, alpha, {-wo.x, -wo.y, wo.z}, 1);
      std::printf(
          "[measured] furnace alpha %.2f %2.0f deg: loss entering %.4f, leaving %.4f, sheet %.4f "
          "(glTF conductor %.4f)\n",
          alpha, deg, 1 - in.R - in.T, 1 - out.R - out.T, 1 - sh.R - sh.T, 1 - ec.x);
      EXPECT_LE(in.R + in.T, 1.0 + 1e-3);
      EXPECT_LE(out.R + out.T, 1.0 + 1e-3);
      EXPECT_LE(sh.R + sh.T, 1.0 + 1e-3);
      EXPECT_GT(in.R + in.T, 0.5);
      if (deg == 0.0) {
        EXPECT_NEAR(sh.R + sh.T, ec.x, 1e-3);
      } else {
        EXPECT_LE(sh.R + sh.T, ec.x + 1e-3);
      }
    }
  }
}

// ---- renders ----------------------------------------------------------------------------

double mean_channel(const RenderResult& r, int c) {
  const std::size_t npix = static_cast<std::size_t>(r.width) * r.height;
  double s = 0;
  for (std::size_t p = 0; p < npix; ++p) s += r.steady[c * npix + p];
  return s / npix;
}

int add_sheet(scene::Scene& sc, double roughness, bool solid) {
  const int m = add_material(sc, glm::vec3(solid ? 1.0f : 0.5f), 0.0f, static_cast<float>(roughness));
  scene::Transmission tr;
  tr.factor = solid ? 1.0f : 0.8f;
  tr.ior = 1.5f;
  tr.thin_walled = !solid;
  tr.thickness = solid ? 0.5f : 0.0f;
  sc.materials[m].transmission = tr;
  return m;
}

// Sheet (z = -1) or slab (z in [-1.5, -1]) in front of a wall at z = -3, lit by a spot at
// z = -2 pointing at the wall (cone 1.2 rad: the sheet behind it is unlit), so the wall seen
// through the sheet is a one-way transmission. Camera at the origin along -z, narrow view.
RenderResult render_through(double roughness, bool solid, int max_bounces) {
  scene::Scene sc;
  const int ms = add_sheet(sc, roughness, solid);
  if (solid)
    add_box(sc, {-2, -2, -1.5f}, {2, 2, -1.0f}, ms);
  else
    add_quad(sc, {-2, -2, -1}, {4, 0, 0}, {0, 4, 0}, ms);
  add_quad(sc, {-4, -4, -3}, {8, 0, 0}, {0, 8, 0}, add_material(sc, glm::vec3(0.7f), 0.0f, 1.0f));
  scene::Emitter em;
  em.type = scene::Emitter::Type::Spot;
  em.position = {0, 0, -2};
  em.direction = {0, 0, -1};
  em.outer_cone = 1.2;
  RenderSettings s;
  s.width = s.height = 4;
  s.spp = 4096;
  s.seed = 5;
  s.max_bounces = max_bounces;
  s.rough_transmission = true;
  s.path_classes = true;
  s.frequencies_hz = {50e6};
  s.max_returns = 0;
  return render(sc, look_at({0, 0, 0}, {0, 0, -1}, 0.01), em, s);
}

// As roughness -> 0 the wall's return through a rough sheet (a bounce_2 path: the rough
// transmission is a scattering event) approaches the smooth sheet's (a specular path), same
// seed: the deviation decreases from roughness 0.3 to 0.1 to 0.02, and at 0.02 (alpha = 1e-3)
// it is within 1 % and the phase range within 1 mm. Why 1 %: the transmitted fraction differs
// from 1 - R_slab by < 1e-4 there (SmoothLimitMatchesFresnel); the GGX tail (D ~ alpha^2 /
// theta^4) sends a fraction ~ (alpha / delta)^2 of the light more than delta off the straight
// line, i.e. < 1e-4 beyond 0.1 rad, where the wall irradiance would differ by > 1 %; and the
// rough choice uses the smooth choice's random numbers, so the Monte Carlo noise (0.3 % on its
// own at 65536 samples) largely cancels. At roughness 0.1 the heavy tail already costs ~1 %.
// The slab (solid, two rough interfaces) keeps the optical path n l: phase range = (2.5 + 0.5 n
// + 1) / 2.
TEST(RoughDielectric, ThroughReturnApproachesSmooth) {
  for (bool solid : {false, true}) {
    const RenderResult smooth = render_through(0.0, solid, 1);
    const double a0 = mean_channel(smooth, 0);
    ASSERT_GT(a0, 0.0);
    EXPECT_EQ(mean_channel(smooth, 0), mean_channel(smooth, static_cast<int>(Channel::Specular)));
    double prev_dev = 1.0;
    for (double rough : {0.3, 0.1, 0.02}) {
      const RenderResult r = render_through(rough, solid, solid ? 3 : 2);
      EXPECT_EQ(r.stats.specular_events, 0u);  // no delta events: the sheet is rough
      const double a = mean_channel(r, 0);
      std::complex<double> z = 0;
      for (int p = 0; p < 16; ++p) z += std::complex<double>(r.phasors[p]);
      const double range = -std::arg(z) * kSpeedOfLight / (4 * kPi * 50e6) + kSpeedOfLight / (2 * 50e6);
      const double expected_range = solid ? 0.5 * (2.5 + 0.5 * 1.5 + 1.0) : 0.5 * (3.0 + 1.0);
      std::printf("[measured] through %s roughness %.2f: amplitude / smooth %.5f, phase range %.5f m (expected %.5f)\n",
                  solid ? "slab " : "sheet", rough, a / a0, range, expected_range);
      if (rough == 0.02) {
        EXPECT_NEAR(a / a0, 1.0, 0.01) << rough;
        EXPECT_NEAR(range, expected_range, 1e-3) << rough;
      }
      // Convergence: the deviation from the smooth sheet shrinks with the roughness.
      const double dev = std::abs(a / a0 - 1.0);
      EXPECT_LT(dev, prev_dev) << rough;
      prev_dev = dev;
      EXPECT_TRUE(std::isfinite(a));
    }
  }
}

// A rough sheet (roughness 0.1) between a co-located camera / emitter and a wall: renders
// without NaN, the channels add up to the total, results are bit-identical for 1 and 2 threads;
// shadow rays are blocked by the rough sheet (no sheet crossings). The wall's through-return is
// then only found by paths that scatter at the sheet towards the emitter (unbiased, noisy): its
// mean and spread are printed against the smooth sheet's closed form.
TEST(RoughDielectric, RoughSheetBeforeWallPartitionsAndIsDeterministic) {
  scene::Scene sc;
  add_quad(sc, {-2, -2, -1}, {4, 0, 0}, {0, 4, 0}, add_sheet(sc, 0.1, false));
  add_quad(sc, {-4, -4, -3}, {8, 0, 0}, {0, 8, 0}, add_material(sc, glm::vec3(0.7f), 0.0f, 1.0f));
  RenderSettings s;
  s.width = s.height = 8;
  s.spp = 64;
  s.max_bounces = 4;
  s.rough_transmission = true;
  s.path_classes = true;
  s.frequencies_hz = {50e6};
  s.transient.enabled = true;
  s.transient.bins = 64;
  const scene::Camera cam = look_at({0, 0, 0}, {0, 0, -1}, 0.02);
  const scene::Emitter em = point_emitter({0, 0, 0}, 1.0);
  const RenderResult a = render_thread_invariant(sc, cam, em, s);
  EXPECT_EQ(a.stats.sheet_shadow_hits, 0u);
  EXPECT_EQ(a.stats.specular_events, 0u);
  for (float v : a.steady) ASSERT_TRUE(std::isfinite(v));
  for (float v : a.transient.values) ASSERT_TRUE(std::isfinite(v));
  for (const auto& z : a.phasors) ASSERT_TRUE(std::isfinite(z.real()) && std::isfinite(z.imag()));
  test::expect_channels_partition(a, 5);
}

// A scene whose transmission materials are all smooth (roughness 0), or rendered with
// brdf = lambertian, or with rough_transmission off, never enters the rough code: bit-identical
// output with the flag on and off.
TEST(RoughDielectric, SmoothScenesUnchangedBitForBit) {
  for (int variant = 0; variant < 2; ++variant) {
    scene::Scene sc;
    add_quad(sc, {-2, -2, -1}, {4, 0, 0}, {0, 4, 0}, add_sheet(sc, variant == 0 ? 0.0 : 0.7, false));
    add_quad(sc, {-4, -4, -3}, {8, 0, 0}, {0, 8, 0}, add_material(sc, glm::vec3(0.7f), 0.0f, 1.0f));
    RenderSettings s;
    s.width = s.height = 4;
    s.spp = 16;
    s.path_classes = true;
    s.frequencies_hz = {50e6};
    s.brdf = variant == 0 ? BrdfModel::Gltf : BrdfModel::Lambertian;
    const scene::Camera cam = look_at({0, 0, 0}, {0, 0, -1}, 0.05);
    const scene::Emitter em = point_emitter({0, 0, 0}, 1.0);
    const RenderResult off = render(sc, cam, em, s);
    s.rough_transmission = true;
    const RenderResult on = render(sc, cam, em, s);
    EXPECT_EQ(off.steady, on.steady) << variant;
    EXPECT_EQ(off.phasors, on.phasors) << variant;
    EXPECT_EQ(off.gt.returns, on.gt.returns) << variant;
    EXPECT_GT(on.stats.specular_events, 0u) << variant;  // still the smooth (delta) sheet
  }
}

}  // namespace
}  // namespace tof::render::test
