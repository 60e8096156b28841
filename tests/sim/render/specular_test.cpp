// Delta materials (thin smooth sheets, perfect mirrors), path-class channels and the
// discrete-return ground truth. Expected values are closed forms:
// Fresnel's sine and tangent laws, the thin-slab sum R + T^2 R / (1 - R^2) = 2R / (1 + R),
// the Lambertian point-source radiance rho/pi I cos / r^2, and phasors exp(-j 2 pi f L / c)
// (docs/conventions.md). Narrow fields of view make the pixel-centre closed forms hold within 1e-3.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "sim/render/bsdf.h"
#include "sim/render/render.h"
#include "test_scenes.h"
#include "tof/conventions.h"

namespace tof::render::test {
namespace {

// Fresnel's sine / tangent laws (Born & Wolf eq. 1.5.21-22), an independent form of the
// reflectances of an interface from index 1 to n at incidence angle ti.
void fresnel_sine_tangent(double ti, double n, double& rs, double& rp) {
  if (ti == 0) {
    rs = rp = std::pow((n - 1) / (n + 1), 2);
    return;
  }
  const double tt = std::asin(std::sin(ti) / n);
  rs = std::pow(std::sin(ti - tt) / std::sin(ti + tt), 2);
  rp = std::pow(std::tan(ti - tt) / std::tan(ti + tt), 2);
}

TEST(Fresnel, MatchesSineTangentLawsAndThinSlabSum) {
  for (double n : {1.33, 1.5, 2.4}) {
    for (double deg : {0.0, 20.0, 45.0, 70.0, 85.0}) {
      const double ti = deg * kPi / 180;
      double rs = 0, rp = 0, es = 0, ep = 0;
      const double r = fresnel_dielectric(std::cos(ti), n, &rs, &rp);
      fresnel_sine_tangent(ti, n, es, ep);
      EXPECT_NEAR(rs, es, 1e-12) << n << " " << deg;
      EXPECT_NEAR(rp, ep, 1e-12) << n << " " << deg;
      EXPECT_NEAR(r, 0.5 * (es + ep), 1e-12);
      // Incoherent thin slab, each polarization: R + T^2 R sum_k R^(2k) = 2R / (1 + R).
      auto slab = [](double R) { return R + (1 - R) * (1 - R) * R / (1 - R * R); };
      EXPECT_NEAR(thin_slab_reflectance(std::cos(ti), n), 0.5 * (slab(es) + slab(ep)), 1e-12);
    }
    // Brewster angle tan(theta_B) = n: rp = 0.
    double rs = 0, rp = 0;
    fresnel_dielectric(std::cos(std::atan(n)), n, &rs, &rp);
    EXPECT_NEAR(rp, 0.0, 1e-14);
  }
  // Normal incidence, n = 1.5: R = 0.04, slab 2R / (1 + R) = 0.08 / 1.04.
  EXPECT_NEAR(thin_slab_reflectance(1.0, 1.5), 0.08 / 1.04, 1e-12);
}

// A thin sheet (transmission 0.8, base 0.5) at z = -1 in front of a Lambertian wall (0.7) at
// z = -3, both facing the camera at the origin.
scene::Scene thin_sheet_before_wall() {
  scene::Scene sc;
  const int ms = add_material(sc, glm::vec3(0.5f), 0.0f, 1.0f);
  scene::Transmission tr;
  tr.factor = 0.8f;
  sc.materials[ms].transmission = tr;
  const int mw = add_material(sc, glm::vec3(0.7f), 0.0f, 1.0f);
  add_quad(sc, {-2, -2, -1}, {4, 0, 0}, {0, 4, 0}, ms);
  add_quad(sc, {-4, -4, -3}, {8, 0, 0}, {0, 8, 0}, mw);
  return sc;
}

RenderSettings narrow_settings(int spp) {
  RenderSettings s;
  s.width = 8;
  s.height = 8;
  s.spp = spp;
  s.seed = 7;
  s.max_bounces = 3;
  s.brdf = BrdfModel::Lambertian;
  s.frequencies_hz = {50e6};
  s.path_classes = true;
  return s;
}

double channel_mean(const RenderResult& r, Channel c) {
  const std::size_t npix = static_cast<std::size_t>(r.width) * r.height;
  double sum = 0;
  for (std::size_t p = 0; p < npix; ++p) sum += r.steady[static_cast<int>(c) * npix + p];
  return sum / npix;
}

std::complex<double> phasor_mean(const RenderResult& r, Channel c) {
  const std::size_t npix = static_cast<std::size_t>(r.width) * r.height;
  const std::size_t F = r.frequencies_hz.size();
  std::complex<double> sum = 0;
  for (std::size_t p = 0; p < npix; ++p)
    sum += std::complex<double>(r.phasors[(static_cast<int>(c) * F + 0) * npix + p]);
  return sum / static_cast<double>(npix);
}

std::complex<double> ret(double a, double range, double f) {  // docs/conventions.md phasor of a return
  return a * std::exp(std::complex<double>(0, -4 * kPi * f * range / kSpeedOfLight));
}

// Channels partition: total = direct + inter_reflection + specular, inter_reflection =
// bounce_2 + bounce_3 + bounce_4plus, per pixel, within float rounding.
void expect_partition(const RenderResult& r) {
  const std::size_t npix = static_cast<std::size_t>(r.width) * r.height;
  auto st = [&](Channel c, std::size_t p) { return static_cast<double>(r.steady[static_cast<int>(c) * npix + p]); };
  for (std::size_t p = 0; p < npix; ++p) {
    const double tot = st(Channel::Total, p);
    EXPECT_NEAR(tot, st(Channel::Direct, p) + st(Channel::Indirect, p) + st(Channel::Specular, p), 1e-6 * tot + 1e-30);
    EXPECT_NEAR(st(Channel::Indirect, p),
                st(Channel::Bounce2, p) + st(Channel::Bounce3, p) + st(Channel::Bounce4Plus, p), 1e-6 * tot + 1e-30);
  }
}

// A thin sheet (t, n, grey rho_s) at z = -1 in front of a Lambertian wall (rho_w) at z = -3;
// camera and point emitter (I = 1 W/sr) at the origin looking along -z.
TEST(Specular, SheetBeforeWallChannelsAndReturns) {
  const double t = 0.8, n = 1.5, rho_s = 0.5, rho_w = 0.7, f = 50e6;
  scene::Scene sc;
  const int ms = add_material(sc, glm::vec3(rho_s), 0.0f, 1.0f);
  scene::Transmission tr;
  tr.factor = static_cast<float>(t);
  tr.ior = static_cast<float>(n);
  sc.materials[ms].transmission = tr;
  const int mw = add_material(sc, glm::vec3(rho_w), 0.0f, 1.0f);
  add_quad(sc, {-2, -2, -1}, {4, 0, 0}, {0, 4, 0}, ms);
  add_quad(sc, {-4, -4, -3}, {8, 0, 0}, {0, 8, 0}, mw);
  const RenderSettings s = narrow_settings(512);
  const RenderResult r = render(sc, look_at({0, 0, 0}, {0, 0, -1}, 0.02), point_emitter({0, 0, 0}, 1.0), s);

  // Sheet's own (non-delta) return: (1 - t) rho_s / pi * I / 1^2.
  const double a1 = (1 - t) * rho_s / kPi;
  // Wall through the sheet twice: (t (1 - R_slab) rho_s)^2 rho_w / pi * I / 3^2,
  // R_slab = 2R / (1 + R), R = ((n - 1) / (n + 1))^2 = 0.04.
  const double R = std::pow((n - 1) / (n + 1), 2), Ts = 1 - 2 * R / (1 + R);
  const double a2 = std::pow(t * Ts * rho_s, 2) * rho_w / kPi / 9.0;
  std::printf("[measured] sheet/wall: direct/a1 %.5f specular/a2 %.5f bounce_2 %.3g (a2 %.4g)\n",
              channel_mean(r, Channel::Direct) / a1, channel_mean(r, Channel::Specular) / a2,
              channel_mean(r, Channel::Bounce2), a2);
  EXPECT_NEAR(channel_mean(r, Channel::Direct) / a1, 1.0, 1e-3);
  // Specular: Bernoulli choice at the sheet, p = t Ts = 0.74, 32768 samples: sigma ~ 0.33 %.
  EXPECT_NEAR(channel_mean(r, Channel::Specular) / a2, 1.0, 0.015);
  EXPECT_GT(channel_mean(r, Channel::Bounce2), 0.0);  // wall <-> sheet inter-reflections
  expect_partition(r);
  EXPECT_GT(r.stats.specular_events, 0u);
  EXPECT_GT(r.stats.sheet_shadow_hits, 0u);

  // Phasors: direct = a1 exp(-j 4 pi f 1 / c), specular = a2 exp(-j 4 pi f 3 / c).
  EXPECT_LT(std::abs(phasor_mean(r, Channel::Direct) - ret(a1, 1.0, f)), 2e-3 * a1);
  EXPECT_LT(std::abs(phasor_mean(r, Channel::Specular) - ret(a2, 3.0, f)), 0.015 * a2);

  // Ground truth: two returns per pixel at ranges ~1 and ~3, amplitudes a1 and a2
  // (deterministic), and the sum of their phasors matches direct + specular.
  ASSERT_EQ(r.gt.max_returns, s.max_returns);
  const int K = r.gt.max_returns;
  std::complex<double> gt_sum = 0;
  const std::size_t npix = 64;
  for (std::size_t p = 0; p < npix; ++p) {
    ASSERT_EQ(r.gt.returns_count[p], 2) << p;
    const float* q = &r.gt.returns[p * K * 2];
    EXPECT_NEAR(q[0], 1.0, 1e-4);
    EXPECT_NEAR(q[2], 3.0, 3e-4);
    EXPECT_NEAR(q[1] / a1, 1.0, 1e-3);
    EXPECT_NEAR(q[3] / a2, 1.0, 1e-3);
    EXPECT_EQ(q[4], 0.0f);  // unused slot
    gt_sum += ret(q[1], q[0], f) + ret(q[3], q[2], f);
  }
  gt_sum /= static_cast<double>(npix);
  const std::complex<double> rendered = phasor_mean(r, Channel::Direct) + phasor_mean(r, Channel::Specular);
  std::printf("[measured] sheet/wall: |rendered - sum a_k exp(-j 4 pi f r_k / c)| / a2 = %.4f\n",
              std::abs(rendered - gt_sum) / a2);
  EXPECT_LT(std::abs(rendered - gt_sum), 0.015 * a2 + 2e-3 * a1);
}

// Periscope: a 45 degree reflector at z = -1 turns the view ray to +x, onto a Lambertian wall
// at x = 2 lit directly by the co-located emitter. Specular = W * rho_w / pi * cos_w / r^2 with
// wall point (2, 0, -1): r^2 = 5, cos_w = 2 / sqrt(5); path length L = 1 + 2 + sqrt(5).
void periscope(bool mirror) {
  const double rho_w = 0.6, base = 0.9, t = 0.5, n = 1.5, f = 50e6;
  scene::Scene sc;
  int mr = 0;
  if (mirror) {
    mr = add_material(sc, glm::vec3(base), 1.0f, 0.0f);
  } else {
    mr = add_material(sc, glm::vec3(base), 0.0f, 1.0f);
    scene::Transmission tr;
    tr.factor = static_cast<float>(t);
    tr.ior = static_cast<float>(n);
    sc.materials[mr].transmission = tr;
  }
  const int mw = add_material(sc, glm::vec3(rho_w), 0.0f, 1.0f);
  const float h = static_cast<float>(std::sqrt(0.5));
  add_quad(sc, glm::vec3(-h, -1, -1 + h), {2 * h, 0, -2 * h}, {0, 2, 0}, mr);
  add_quad(sc, {2, -2, -3}, {0, 4, 0}, {0, 0, 4}, mw);
  RenderSettings s = narrow_settings(mirror ? 16 : 2048);
  s.brdf = mirror ? BrdfModel::Gltf : BrdfModel::Lambertian;  // Lambertian mode has no mirrors
  const RenderResult r = render(sc, look_at({0, 0, 0}, {0, 0, -1}, 0.02), point_emitter({0, 0, 0}, 1.0), s);
  const double c45 = std::sqrt(0.5);
  const double W = mirror ? base + (1 - base) * std::pow(1 - c45, 5)  // glTF metal Fresnel
                          : t * thin_slab_reflectance(c45, n);
  double wall = rho_w / kPi * (2 / std::sqrt(5.0)) / 5.0;
  if (mirror) {
    // glTF-model wall: its radiance seen from the mirror image of the camera, (-1, 0, -1)
    // looking along +x, rendered directly (direct channel, no mirror in that scene).
    scene::Scene virt;
    const int mv = add_material(virt, glm::vec3(rho_w), 0.0f, 1.0f);
    add_quad(virt, {2, -2, -3}, {0, 4, 0}, {0, 0, 4}, mv);
    const RenderResult rv = render(virt, look_at({-1, 0, -1}, {2, 0, -1}, 0.02), point_emitter({0, 0, 0}, 1.0), s);
    wall = channel_mean(rv, Channel::Direct);
  }
  const double a = W * wall;
  // Sheet: Bernoulli p = t R_slab ~ 0.045, 131072 samples: sigma ~ 1.3 %.
  const double tol = mirror ? 2e-3 : 0.05;
  std::printf("[measured] %s periscope: specular / closed form %.5f\n", mirror ? "mirror" : "sheet",
              channel_mean(r, Channel::Specular) / a);
  EXPECT_NEAR(channel_mean(r, Channel::Specular) / a, 1.0, tol);
  EXPECT_LT(std::abs(phasor_mean(r, Channel::Specular) - ret(a, 0.5 * (3 + std::sqrt(5.0)), f)), tol * a);
  if (mirror)
    EXPECT_EQ(channel_mean(r, Channel::Direct), 0.0);  // a mirror has no diffuse part
  else
    EXPECT_NEAR(channel_mean(r, Channel::Direct) / ((1 - t) * base / kPi * c45), 1.0, 1e-3);
  expect_partition(r);
  // Ground truth of the centre pixels: the wall return at (3 + sqrt 5) / 2 with amplitude a.
  const int K = r.gt.max_returns;
  const std::size_t p = 4 * 8 + 4;
  const int cnt = r.gt.returns_count[p];
  ASSERT_EQ(cnt, mirror ? 1 : 2);
  const float* q = &r.gt.returns[(p * K + (cnt - 1)) * 2];
  EXPECT_NEAR(q[0], 0.5 * (3 + std::sqrt(5.0)), 1e-3);
  EXPECT_NEAR(q[1] / a, 1.0, 1e-2);
}

TEST(Specular, MirrorPeriscope) { periscope(true); }
TEST(Specular, SheetPeriscopeReflectsThinSlabFraction) { periscope(false); }

// A scene without sheets or mirrors never enters the delta code: no delta events, no sheet
// shadow hits, an empty specular channel; its single return is the direct one-bounce return.
TEST(Specular, OpaqueSceneHasNoDeltaEvents) {
  scene::Scene sc;
  const int mw = add_material(sc, glm::vec3(0.7f), 0.0f, 0.5f);
  const int mg = add_material(sc, glm::vec3(0.9f), 1.0f, 0.3f);  // glossy metal, not a mirror
  add_quad(sc, {-4, -4, -3}, {8, 0, 0}, {0, 8, 0}, mw);
  add_quad(sc, {-4, -4, -3}, {8, 0, 0}, {0, 0, 4}, mg);  // floor
  RenderSettings s = narrow_settings(8);
  s.brdf = BrdfModel::Gltf;
  const RenderResult r = render(sc, look_at({0, 0, 0}, {0, 0, -3}, 0.02), point_emitter({0, 0, 0}, 1.0), s);
  EXPECT_EQ(r.stats.specular_events, 0u);
  EXPECT_EQ(r.stats.sheet_shadow_hits, 0u);
  EXPECT_EQ(r.stats.medium_events, 0u);        // no media: free-flight code never entered
  EXPECT_EQ(r.stats.fluorescence_events, 0u);  // no fluorescence: its lobe never entered
  EXPECT_EQ(channel_mean(r, Channel::Specular), 0.0);
  EXPECT_EQ(channel_mean(r, Channel::Subsurface), 0.0);
  EXPECT_EQ(channel_mean(r, Channel::Fluorescence), 0.0);
  expect_partition(r);
  const int K = r.gt.max_returns;
  for (std::size_t p = 0; p < 64; ++p) {
    ASSERT_EQ(r.gt.returns_count[p], 1);
    EXPECT_NEAR(r.gt.returns[p * K * 2], r.gt.range[p], 1e-6);  // same one-bounce path
  }
}

// Delta paths are as deterministic as the rest: bit-identical for any thread count and tile
// size; return_depth 0 keeps only the first surface's own return; settings are validated.
TEST(Specular, DeterministicDepthAndValidation) {
  const scene::Scene sc = thin_sheet_before_wall();
  const scene::Camera cam = look_at({0, 0, 0}, {0, 0, -1}, 1.0);
  const scene::Emitter em = point_emitter({0.05, 0, 0}, 1.0);
  RenderSettings s = narrow_settings(4);
  s.brdf = BrdfModel::Gltf;
  const RenderResult a = render_thread_invariant(sc, cam, em, s);
  s.return_depth = 0;
  const RenderResult c = render(sc, cam, em, s);
  for (std::size_t p = 0; p < 64; ++p) {
    EXPECT_EQ(a.gt.returns_count[p], 2);
    EXPECT_EQ(c.gt.returns_count[p], 1);
  }
  s.max_returns = 256;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s.max_returns = 4;
  s.return_depth = -1;
  EXPECT_THROW(validate(s), std::invalid_argument);
}

// Every feature at once (sheet, glass solid, scattering medium with a refractive boundary,
// fluorescent wall, inter-reflections): the five classes partition the total per pixel within
// float rounding for steady, phasors and histogram, inter_reflection = sum of the bounce
// channels, and the output is bit-identical for 1 and 2 threads and another tile size.
TEST(Specular, AllClassesPartitionAndDeterminism) {
  scene::Scene sc;
  const int ms = add_material(sc, glm::vec3(0.5f), 0.0f, 1.0f);
  scene::Transmission tr;
  tr.factor = 0.8f;
  sc.materials[ms].transmission = tr;
  sc.materials[ms].diffuse_transmission = scene::DiffuseTransmission{0.5f, glm::vec3(0.9f)};
  const int mg = add_material(sc, glm::vec3(1.0f), 0.0f, 0.0f);
  scene::Transmission solid;
  solid.factor = 1.0f;
  solid.thin_walled = false;
  solid.thickness = 0.2f;
  solid.attenuation_distance = 0.5f;
  solid.attenuation_color = glm::vec3(0.9f, 0.8f, 0.7f);
  sc.materials[mg].transmission = solid;
  const int mm = add_material(sc, glm::vec3(1.0f), 0.0f, 1.0f);
  sc.materials[mm].ior = 1.4f;
  sc.materials[mm].subsurface = scene::Subsurface{50.0, 1.0, 0.5};
  const int mf = add_material(sc, glm::vec3(0.3f), 0.0f, 1.0f);
  sc.materials[mf].fluorescence = scene::Fluorescence{10e-9, 0.8};
  add_quad(sc, {-2, -2, -1}, {2, 0, 0}, {0, 4, 0}, ms);         // sheet over the left half
  add_box(sc, {0.1f, -0.5f, -2.0f}, {0.6f, 0.0f, -1.5f}, mg);   // glass block
  add_box(sc, {-0.6f, 0.1f, -2.2f}, {-0.1f, 0.6f, -1.7f}, mm);  // scattering block
  add_quad(sc, {-4, -4, -3}, {8, 0, 0}, {0, 8, 0}, mf);         // fluorescent wall
  add_quad(sc, {-4, -1, -3}, {8, 0, 0}, {0, 0, 3}, mf);         // floor
  const scene::Camera cam = look_at({0, 0, 0}, {0, 0, -2}, 0.9);
  const scene::Emitter em = point_emitter({0.05, 0, 0}, 1.0);
  RenderSettings s = narrow_settings(16);
  s.brdf = BrdfModel::Gltf;
  s.max_bounces = 6;
  s.frequencies_hz = {20e6, 80e6};
  s.transient.enabled = true;
  s.transient.bins = 64;
  const RenderResult a = render_thread_invariant(sc, cam, em, s);
  EXPECT_GT(a.stats.medium_events, 0u);
  EXPECT_GT(a.stats.fluorescence_events, 0u);
  for (Channel c : {Channel::Direct, Channel::Specular, Channel::Indirect, Channel::Subsurface, Channel::Fluorescence})
    EXPECT_GT(channel_mean(a, c), 0.0) << channel_name(c);
  test::expect_channels_partition(a, 7);
}

// Configurable inter-reflection classes: {2, 4} gives bounce_2to3 and bounce_4plus, the same
// paths as the default {2, 3, 4} (same seed), so bounce_2to3 = bounce_2 + bounce_3 and
// bounce_4plus is identical; subsurface / fluorescence follow the bounce channels.
TEST(Specular, ConfigurableBounceClasses) {
  scene::Scene sc;
  const int mw = add_material(sc, glm::vec3(0.8f), 0.0f, 1.0f);
  add_quad(sc, {-1, -1, -2}, {2, 0, 0}, {0, 2, 0}, mw);
  add_quad(sc, {-1, -1, -2}, {0, 0, 2}, {0, 2, 0}, mw);
  add_quad(sc, {-1, -1, -2}, {2, 0, 0}, {0, 0, 2}, mw);
  RenderSettings s = narrow_settings(8);
  s.max_bounces = 6;
  const scene::Camera cam = look_at({0.2, 0.2, 0}, {-1, -1, -2}, 0.5);
  const RenderResult a = render(sc, cam, point_emitter({0.2, 0.2, 0}, 1.0), s);
  s.bounce_classes = {2, 4};
  const RenderResult b = render(sc, cam, point_emitter({0.2, 0.2, 0}, 1.0), s);
  ASSERT_EQ(b.channels, (std::vector<std::string>{"total", "direct", "inter_reflection", "specular", "bounce_2to3",
                                                  "bounce_4plus", "subsurface", "fluorescence"}));
  EXPECT_EQ(channel_index(s, Channel::Subsurface), 6);
  EXPECT_EQ(channel_index(s, Channel::Bounce4Plus), -1);
  const std::size_t n = 64;
  double b23 = 0, b4 = 0;
  for (std::size_t p = 0; p < n; ++p) {
    EXPECT_EQ(a.steady[p], b.steady[p]);
    EXPECT_NEAR(b.steady[4 * n + p], a.steady[4 * n + p] + a.steady[5 * n + p], 1e-6 * a.steady[p]);
    EXPECT_EQ(b.steady[5 * n + p], a.steady[6 * n + p]);
    EXPECT_NEAR(b.steady[2 * n + p], b.steady[4 * n + p] + b.steady[5 * n + p], 1e-6 * a.steady[p]);
    b23 += b.steady[4 * n + p];
    b4 += b.steady[5 * n + p];
  }
  EXPECT_GT(b23, 0.0);
  EXPECT_GT(b4, 0.0);
  s.bounce_classes = {3, 4};
  EXPECT_THROW(validate(s), std::invalid_argument);
  s.bounce_classes = {2, 2};
  EXPECT_THROW(validate(s), std::invalid_argument);
  s.bounce_classes = {};
  EXPECT_THROW(validate(s), std::invalid_argument);
}

// Legacy 3-channel layout (path_classes = false): total, direct, inter_reflection with the
// specular returns counted in direct; same paths, so direct = direct + specular of the
// path-class layout (same seed) within float rounding, and inter_reflection is identical.
TEST(Specular, LegacyLayoutMergesSpecularIntoDirect) {
  const scene::Scene sc = thin_sheet_before_wall();
  RenderSettings s = narrow_settings(4);
  const scene::Camera cam = look_at({0, 0, 0}, {0, 0, -1}, 0.5);
  const RenderResult a = render(sc, cam, point_emitter({0, 0, 0}, 1.0), s);
  s.path_classes = false;
  const RenderResult b = render(sc, cam, point_emitter({0, 0, 0}, 1.0), s);
  ASSERT_EQ(a.channels.size(), static_cast<std::size_t>(kNumPathClassChannels));
  ASSERT_EQ(b.channels, (std::vector<std::string>{"total", "direct", "inter_reflection"}));
  ASSERT_EQ(b.steady.size(), 3u * 64);
  for (std::size_t p = 0; p < 64; ++p) {
    EXPECT_EQ(b.steady[p], a.steady[p]);  // total: same sum in double
    EXPECT_NEAR(b.steady[64 + p], a.steady[64 + p] + a.steady[3 * 64 + p], 1e-6 * a.steady[p]);
    EXPECT_EQ(b.steady[2 * 64 + p], a.steady[2 * 64 + p]);
  }
}

}  // namespace
}  // namespace tof::render::test
