// Smooth dielectric solids (KHR_materials_transmission + _ior + _volume with thickness > 0):
// exact Fresnel reflection at an interface, refraction, optical path n l inside, Beer-Lambert
// absorption, and the measured bias of straight-line NEE through a solid.
// Expected values: Fresnel's sine / tangent laws (Born & Wolf eq. 1.5.21-22), Lambertian
// point-source radiance rho/pi I cos / r^2, Beer-Lambert exp(-sigma l) with sigma =
// -ln(attenuationColor) / attenuationDistance (KHR_materials_volume), the paraxial image of a
// point source behind a slab (apparent distance z - d (1 - 1/n)), phasors per docs/conventions.md.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "sim/render/render.h"
#include "test_scenes.h"
#include "tof/conventions.h"

namespace tof::render::test {
namespace {

// Unpolarized reflectance of an interface from index 1 to n at incidence ti (sine/tangent laws).
double fresnel_reference(double ti, double n) {
  if (ti == 0) return std::pow((n - 1) / (n + 1), 2);
  const double tt = std::asin(std::sin(ti) / n);
  const double rs = std::pow(std::sin(ti - tt) / std::sin(ti + tt), 2);
  const double rp = std::pow(std::tan(ti - tt) / std::tan(ti + tt), 2);
  return 0.5 * (rs + rp);
}

int add_solid(scene::Scene& sc, double n, double att_distance, double att_color) {
  const int m = add_material(sc, glm::vec3(1.0f), 0.0f, 0.0f);
  scene::Transmission tr;
  tr.factor = 1.0f;
  tr.ior = static_cast<float>(n);
  tr.thin_walled = false;
  tr.thickness = 0.1f;
  tr.attenuation_distance = static_cast<float>(att_distance);
  tr.attenuation_color = glm::vec3(static_cast<float>(att_color));
  sc.materials[m].transmission = tr;
  return m;
}

std::complex<double> ret(double a, double range, double f) {  // docs/conventions.md phasor of a return
  return a * std::exp(std::complex<double>(0, -4 * kPi * f * range / kSpeedOfLight));
}

// Camera at angle theta from the normal of a glass block's top face (y = 0), looking at the
// origin; the reflected ray hits a Lambertian wall perpendicular to it at distance 1.5, lit by a
// point emitter at distance 0.75 in front of the wall on the reflected axis. The transmitted part
// is absorbed in the block (attenuation 1e-3 over 1 cm). Specular return = F(theta) rho/pi I / 0.75^2.
TEST(Dielectric, InterfaceReflectsFresnelFraction) {
  const double n = 1.5, rho = 0.8;
  for (double deg : {20.0, 45.0, 70.0}) {
    const double th = deg * kPi / 180;
    scene::Scene sc;
    const int mg = add_solid(sc, n, 0.01, 1e-3);
    add_box(sc, {-5, -2, -5}, {5, 0, 5}, mg);
    const int mw = add_material(sc, glm::vec3(static_cast<float>(rho)), 0.0f, 1.0f);
    const glm::dvec3 r(-std::sin(th), std::cos(th), 0);  // reflected direction
    const glm::dvec3 W = 1.5 * r, u(std::cos(th), std::sin(th), 0), v(0, 0, 1);
    add_quad(sc, glm::vec3(W - 0.3 * u - 0.3 * v), glm::vec3(0.6 * u), glm::vec3(0.6 * v), mw);
    const glm::dvec3 eye(2 * std::sin(th), 2 * std::cos(th), 0);
    RenderSettings s;
    s.width = s.height = 1;
    s.spp = 262144;
    s.max_bounces = 1;
    s.brdf = BrdfModel::Lambertian;
    s.path_classes = true;
    s.frequencies_hz = {20e6};
    const RenderResult res = render(sc, look_at(eye, {0, 0, 0}, 0.002), point_emitter(0.75 * r, 1.0), s);
    const double F = fresnel_reference(th, n);
    const double a = F * rho / kPi / (0.75 * 0.75);
    const double spec = res.steady[static_cast<int>(Channel::Specular)];
    // Bernoulli choice of the reflection with probability F: relative sigma sqrt((1-F)/(F spp)).
    const double sigma = std::sqrt((1 - F) / (F * s.spp));
    std::printf("[measured] interface %g deg: F %.5f, GT amp / closed form %.6f, rendered %.4f (sigma %.4f)\n", deg, F,
                res.gt.returns[1] / a, spec / a, sigma);
    ASSERT_EQ(res.gt.returns_count[0], 1);
    EXPECT_NEAR(res.gt.returns[1] / a, 1.0, 1e-3);  // deterministic tree: exact Fresnel
    EXPECT_NEAR(res.gt.returns[0], 0.5 * (2 + 1.5 + 0.75), 1e-5);
    EXPECT_NEAR(spec / a, 1.0, 4 * sigma);
    EXPECT_EQ(res.steady[static_cast<int>(Channel::Direct)], 0.0f);
  }
}

// Slab of index n = 1.5, thickness d = 0.5 m (z in [-1.5, -1]), attenuation colour 0.8 after
// 1 m, before a Lambertian wall at z = -3; camera and emitter at the origin (normal incidence).
struct SlabResult {
  RenderResult r;
  double range = 0, amp = 0;  // expected main return (straight-line NEE)
};
SlabResult render_slab(int size, int spp) {
  const double n = 1.5, d = 0.5, z = 3, rho = 0.7;
  scene::Scene sc;
  const int mg = add_solid(sc, n, 1.0, 0.8);
  add_box(sc, {-2, -2, -1.5}, {2, 2, -1.0}, mg);
  const int mw = add_material(sc, glm::vec3(static_cast<float>(rho)), 0.0f, 1.0f);
  add_quad(sc, {-4, -4, -3}, {8, 0, 0}, {0, 8, 0}, mw);
  RenderSettings s;
  s.width = s.height = size;
  s.spp = spp;
  s.seed = 3;
  s.max_bounces = 2;
  s.brdf = BrdfModel::Lambertian;
  s.path_classes = true;
  s.frequencies_hz = {50e6};
  SlabResult out;
  out.r = render(sc, look_at({0, 0, 0}, {0, 0, -1}, 0.004), point_emitter({0, 0, 0}, 1.0), s);
  const double T = 1 - std::pow((n - 1) / (n + 1), 2);  // one interface, normal incidence
  // Range: (z + (n - 1) d) exactly (optical path 2 (z - d) + 2 n d, halved).
  out.range = z + (n - 1) * d;
  // Four interface transmissions, Beer-Lambert 0.8^(2 d / 1 m), straight-line 1 / z^2.
  out.amp = std::pow(T, 4) * std::pow(0.8, 2 * d) * rho / kPi / (z * z);
  return out;
}

TEST(Dielectric, SlabShiftsRangeByNMinus1D) {
  const SlabResult one = render_slab(1, 1);
  ASSERT_GE(one.r.gt.returns_count[0], 1);
  // Main return = the largest; the others are internal reflections (weaker by F^2 = 1.6e-3).
  int best = 0;
  for (int q = 0; q < one.r.gt.returns_count[0]; ++q)
    if (one.r.gt.returns[2 * q + 1] > one.r.gt.returns[2 * best + 1]) best = q;
  std::printf("[measured] slab: GT range %.7f (expected %.7f), amp / closed form %.6f, %d returns\n",
              one.r.gt.returns[2 * best], one.range, one.r.gt.returns[2 * best + 1] / one.amp,
              one.r.gt.returns_count[0]);
  EXPECT_NEAR(one.r.gt.returns[2 * best], one.range, 2e-6);  // float storage of 3.25
  EXPECT_NEAR(one.r.gt.returns[2 * best + 1] / one.amp, 1.0, 1e-4);
  // Internal-reflection return: two more passes of n d: range + n d, amplitude x F^2.
  ASSERT_GE(one.r.gt.returns_count[0], 2);
  EXPECT_NEAR(one.r.gt.returns[2 * (best + 1)], one.range + 1.5 * 0.5, 2e-6);
  EXPECT_NEAR(one.r.gt.returns[2 * (best + 1) + 1] / one.amp, 0.04 * 0.04 * 0.8, 1e-4);

  // Rendered: specular phasor = sum of the GT returns' phasors (Monte Carlo), and its phase
  // gives the shifted range.
  const SlabResult sr = render_slab(4, 256);
  const std::size_t npix = 16;
  const int K = sr.r.gt.max_returns;
  std::complex<double> rendered = 0, gt = 0;
  for (std::size_t p = 0; p < npix; ++p) {
    rendered += std::complex<double>(sr.r.phasors[static_cast<int>(Channel::Specular) * npix + p]);
    for (int q = 0; q < sr.r.gt.returns_count[p]; ++q)
      gt += ret(sr.r.gt.returns[(p * K + q) * 2 + 1], sr.r.gt.returns[(p * K + q) * 2], 50e6);
  }
  rendered /= static_cast<double>(npix);
  gt /= static_cast<double>(npix);
  // Phase range, unwrapped by one unambiguous range c / (2 f) = 2.998 m.
  const double range = -std::arg(rendered) * kSpeedOfLight / (4 * kPi * 50e6) + kSpeedOfLight / (2 * 50e6);
  std::printf("[measured] slab: |rendered - GT| / |GT| = %.4f, phase range %.5f m\n",
              std::abs(rendered - gt) / std::abs(gt), range);
  EXPECT_LT(std::abs(rendered - gt), 0.02 * std::abs(gt));
  // The internal-reflection return (x 1.3e-3, 1.57 rad later) moves the phase by <= 0.7 mm.
  EXPECT_NEAR(range, sr.range, 1e-3);
}

// Transmission at oblique incidence: the camera looks at angle theta through a glass plate
// (n = 1.5, d = 0.5 m, y in [-0.5, 0]) onto a Lambertian floor at y = -1.5, lit by an emitter
// 0.5 m above the floor point the refracted-and-exited ray reaches (found here by Snell's law).
// GT main return: amplitude (1 - F(theta))^2 rho/pi I / 0.5^2 (F by the sine / tangent laws, the
// same F at the exit by reciprocity), range (2 + n d / cos(theta_t) + 1 / cos(theta) + 0.5) / 2.
TEST(Dielectric, PlateTransmitsFresnelFractionAndRefracts) {
  const double n = 1.5, d = 0.5, rho = 0.6;
  for (double deg : {20.0, 45.0, 70.0}) {
    const double th = deg * kPi / 180, tt = std::asin(std::sin(th) / n);
    const double x_exit = -d * std::tan(tt), x_floor = x_exit - std::tan(th);
    scene::Scene sc;
    const int mg = add_solid(sc, n, 1e30, 1.0);
    add_box(sc, {-8, -0.5f, -8}, {8, 0, 8}, mg);
    const int mw = add_material(sc, glm::vec3(static_cast<float>(rho)), 0.0f, 1.0f);
    add_quad(sc, {-8, -1.5f, -8}, {0, 0, 16}, {16, 0, 0}, mw);
    RenderSettings s;
    s.width = s.height = 1;
    s.spp = 4096;
    s.max_bounces = 1;
    s.brdf = BrdfModel::Lambertian;
    s.path_classes = true;
    const glm::dvec3 eye(2 * std::sin(th), 2 * std::cos(th), 0);
    const RenderResult r = render(sc, look_at(eye, {0, 0, 0}, 0.002), point_emitter({x_floor, -1.0, 0}, 1.0), s);
    const double F = fresnel_reference(th, n);
    const double a = (1 - F) * (1 - F) * rho / kPi / 0.25;
    const double range = 0.5 * (2 + n * d / std::cos(tt) + 1 / std::cos(th) + 0.5);
    int best = 0;
    for (int q = 0; q < r.gt.returns_count[0]; ++q)
      if (r.gt.returns[2 * q + 1] > r.gt.returns[2 * best + 1]) best = q;
    const double spec = r.steady[static_cast<int>(Channel::Specular)];
    std::printf(
        "[measured] plate %g deg: 1-F %.5f, GT amp / closed form %.6f, range error %.2e m, "
        "rendered / closed form %.4f\n",
        deg, 1 - F, r.gt.returns[2 * best + 1] / a, r.gt.returns[2 * best] - range, spec / a);
    EXPECT_NEAR(r.gt.returns[2 * best + 1] / a, 1.0, 1e-3);
    // Ray spawning offsets the origin by integer ulps (Waechter & Binder), which at oblique
    // refraction moves the path by up to ~3e-5 m here: 0.1 mm tolerance (0.3 ps).
    EXPECT_NEAR(r.gt.returns[2 * best], range, 1e-4);
    // Rendered: the main path plus internal reflections (each x F^2, displaced on the floor):
    // between a and a / (1 - F^2); Bernoulli noise of the choices ~ sqrt(F / spp).
    EXPECT_GT(spec / a, 1.0 - 4 * std::sqrt(2 * F / s.spp));
    EXPECT_LT(spec / a, 1.0 / (1 - F * F) + 4 * std::sqrt(2 * F / s.spp));
  }
}

// Straight-line NEE through a solid ignores refraction: at normal incidence the true irradiance
// behind a slab is I T^2 / (z - d (1 - 1/n))^2 (paraxial image of the source), not I T^2 / z^2.
// Measured bias of the renderer's return against that reference: ((z - d (1 - 1/n)) / z)^2 - 1.
TEST(Dielectric, StraightLineNeeBiasAgainstParaxialSlab) {
  const SlabResult one = render_slab(1, 1);
  const double n = 1.5, d = 0.5, z = 3;
  const double truth = one.amp * std::pow(z / (z - d * (1 - 1 / n)), 2);
  double amp = 0;
  for (int q = 0; q < one.r.gt.returns_count[0]; ++q) amp = std::max<double>(amp, one.r.gt.returns[2 * q + 1]);
  const double bias = amp / truth - 1;
  std::printf("[measured] straight-line NEE through slab (n 1.5, d 0.5, z 3): bias %.4f\n", bias);
  EXPECT_NEAR(bias, std::pow((z - d * (1 - 1 / n)) / z, 2) - 1, 1e-4);
}

// KHR_materials_diffuse_transmission (Lambertian translucent sheet, docs/materials.md): a point
// emitter 1 m behind the sheet gives radiance dt mean(colour) / pi I cos / r^2 on the camera
// side; in front it gives (1 - dt) base / pi I / r^2 (Lambertian closed forms, narrow field).
TEST(DiffuseTransmission, LambertianSplitFrontAndBack) {
  const double dt = 0.6, base = 0.5;
  const glm::vec3 col(1.0f, 0.5f, 0.25f);
  scene::Scene sc;
  const int m = add_material(sc, glm::vec3(static_cast<float>(base)), 0.0f, 1.0f);
  sc.materials[m].diffuse_transmission = scene::DiffuseTransmission{static_cast<float>(dt), col};
  add_quad(sc, {-2, -2, -1}, {4, 0, 0}, {0, 4, 0}, m);
  RenderSettings s;
  s.width = s.height = 4;
  s.spp = 4;
  s.max_bounces = 2;
  s.brdf = BrdfModel::Lambertian;
  s.path_classes = true;
  const scene::Camera cam = look_at({0, 0, 0}, {0, 0, -1}, 0.004);
  const RenderResult back = render(sc, cam, point_emitter({0, 0, -2}, 1.0), s);
  const RenderResult front = render(sc, cam, point_emitter({0, 0, 0}, 1.0), s);
  const double mean_col = (1.0 + 0.5 + 0.25) / 3;
  for (int p = 0; p < 16; ++p) {
    EXPECT_NEAR(back.steady[16 * static_cast<int>(Channel::Direct) + p] / (dt * mean_col / kPi), 1.0, 1e-3);
    EXPECT_NEAR(front.steady[16 * static_cast<int>(Channel::Direct) + p] / ((1 - dt) * base / kPi), 1.0, 1e-3);
  }
  std::printf("[measured] diffuse transmission: back / closed form %.6f, front / closed form %.6f\n",
              back.steady[16] / (dt * mean_col / kPi), front.steady[16] / ((1 - dt) * base / kPi));
}

}  // namespace
}  // namespace tof::render::test
