// Analytic tests of the transient path tracer. Scenes are built by hand
// (test_scenes.h). Every expected value states its source.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <ostream>
#include <stdexcept>
#include <string>

#include "sim/render/render.h"
#include "sim/render/render_detail.h"
#include "test_scenes.h"
#include "tof/conventions.h"

namespace tof::render {
namespace {

using test::add_material;
using test::add_quad;

constexpr double kPlaneZ = -2.0;

// A large plane z = -2 facing +z (towards a camera at the origin looking down -z).
scene::Scene plane_scene(glm::vec3 base, float metallic, float roughness) {
  scene::Scene s;
  const int m = add_material(s, base, metallic, roughness);
  add_quad(s, {-20, -20, static_cast<float>(kPlaneZ)}, {40, 0, 0}, {0, 40, 0}, m);
  return s;
}

// Independent pinhole model of the test (row 0 = top, col 0 = left, camera looks -z, +y up,
// camera_to_world = identity): the unit-less direction through film point (x, y) in pixels.
glm::dvec3 film_dir(double x, double y, int W, int H, double yfov) {
  const double ty = std::tan(0.5 * yfov), tx = ty * W / H;
  return {(2.0 * x / W - 1.0) * tx, (1.0 - 2.0 * y / H) * ty, -1.0};
}

// Where the ray from the origin along d meets the plane z = kPlaneZ.
glm::dvec3 on_plane(const glm::dvec3& d) { return d * (kPlaneZ / d.z); }

RenderSettings small(int w, int h, int spp) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.spp = spp;
  s.threads = 2;
  return s;
}

std::size_t px(const RenderResult& r, int row, int col) { return static_cast<std::size_t>(row) * r.width + col; }

// The emitter's offset from the camera centre (camera frame), named for test output.
struct Baseline {
  glm::dvec3 b;
  const char* name;
  operator glm::dvec3() const { return b; }
};
void PrintTo(const Baseline& b, std::ostream* os) { *os << b.name; }
std::string baseline_name(const ::testing::TestParamInfo<Baseline>& i) { return i.param.name; }

// --- Direct range on a plane facing the camera ----------------------------------------

class PlaneRange : public ::testing::TestWithParam<Baseline> {};

// Ground-truth range = (|e - x| + |x - camera|) / 2 with x the pixel-centre ray's hit on
// the plane (geometry of the test scene, docs/conventions.md "range = L / 2"); distance = |x|,
// depth = 2 m. Exact to 0.1 mm.
TEST_P(PlaneRange, GroundTruthMatchesGeometry) {
  const glm::dvec3 baseline = GetParam().b;
  const scene::Scene s = plane_scene(glm::vec3(0.5f), 0.0f, 1.0f);
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, 0.8);
  const scene::Emitter em = make_camera_emitter(cam, {baseline});
  RenderSettings st = small(8, 6, 1);
  st.max_bounces = 1;
  const RenderResult r = render(s, cam, em, st);
  for (int row = 0; row < 6; ++row)
    for (int col = 0; col < 8; ++col) {
      const glm::dvec3 x = on_plane(film_dir(col + 0.5, row + 0.5, 8, 6, 0.8));
      const double range = 0.5 * (glm::length(baseline - x) + glm::length(x));
      EXPECT_NEAR(r.gt.range[px(r, row, col)], range, 1e-4) << row << "," << col;
      EXPECT_NEAR(r.gt.distance[px(r, row, col)], glm::length(x), 1e-4);
      EXPECT_NEAR(r.gt.depth[px(r, row, col)], -kPlaneZ, 1e-4);
      EXPECT_NEAR(r.gt.normal[3 * px(r, row, col) + 2], 1.0, 1e-6);
      EXPECT_EQ(r.gt.object_id[px(r, row, col)], 0);
      EXPECT_EQ(r.gt.material_id[px(r, row, col)], 0);
    }
  // Image orientation: row 0 is the top (+y), column 0 the left (-x) as the camera sees it.
  EXPECT_GT(on_plane(film_dir(0.5, 0.5, 8, 6, 0.8)).y, 0.0);
}

// Direct range from the phasor phase: phi = -arg M_direct(f), range = c phi / (4 pi f)
// (docs/conventions.md). 10 MHz: unambiguous range 15 m, no wrap at 2 m. A 1 mrad field of view
// makes the range spread over a pixel footprint < 1e-5 m, so the footprint-averaged phasor
// has the centre's range to 0.1 mm.
TEST_P(PlaneRange, PhasorPhaseGivesRange) {
  const glm::dvec3 baseline = GetParam().b;
  const double f = 10e6, yfov = 1e-3;
  const scene::Scene s = plane_scene(glm::vec3(0.5f), 0.0f, 1.0f);
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, yfov);
  const scene::Emitter em = make_camera_emitter(cam, {baseline});
  RenderSettings st = small(4, 4, 16);
  st.max_bounces = 1;
  st.frequencies_hz = {f};
  const RenderResult r = render(s, cam, em, st);
  const std::size_t npix = 16;
  double worst = 0;
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < 4; ++col) {
      const glm::dvec3 x = on_plane(film_dir(col + 0.5, row + 0.5, 4, 4, yfov));
      const double range = 0.5 * (glm::length(baseline - x) + glm::length(x));
      const std::complex<double> m(r.phasors[(1 * 1 + 0) * npix + px(r, row, col)]);
      ASSERT_GT(std::abs(m), 0.0);
      double phi = -std::arg(m);
      if (phi < 0) phi += kTwoPi;
      EXPECT_NEAR(kSpeedOfLight * phi / (4 * kPi * f), range, 1e-4) << row << "," << col;
      worst = std::max(worst, std::abs(kSpeedOfLight * phi / (4 * kPi * f) - range));
      // Only one scattering event: the inter-reflection channel is empty, Total = Direct.
      EXPECT_EQ(std::abs(std::complex<double>(r.phasors[(2 * 1 + 0) * npix + px(r, row, col)])), 0.0);
    }
  std::printf("[measured] phasor range: max |error| %.3g m\n", worst);
}

INSTANTIATE_TEST_SUITE_P(Emitter, PlaneRange,
                         ::testing::Values(Baseline{glm::dvec3(0.0), "at_camera"},
                                           Baseline{glm::dvec3(0.1, 0.05, 0.0), "with_baseline"}),
                         baseline_name);

// --- Radiance on the plane ---------------------------------------------------------------

// Closed form of the pixel value: the box-filter mean over the pixel footprint of
// L(x) = I * f * cos(theta_i) / |e - x|^2 (point source, thesis ch. 2 radiometry), here
// f = rho / pi (Lambertian). The footprint mean is taken by a 32 x 32 midpoint rule.
// intensity(d) is the emitter's radiant intensity towards unit direction d (from the emitter).
template <class Intensity, class Brdf>
double expected_pixel_i(int row, int col, int W, int H, double yfov, const glm::dvec3& e, Intensity intensity,
                        Brdf brdf) {
  double sum = 0;
  const int n = 32;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const glm::dvec3 d = film_dir(col + (j + 0.5) / n, row + (i + 0.5) / n, W, H, yfov);
      const glm::dvec3 x = on_plane(d);
      const glm::dvec3 to_e = e - x;
      const double r = glm::length(to_e);
      const glm::dvec3 wi = to_e / r, wo = -glm::normalize(d), nrm(0, 0, 1);
      sum += intensity(-wi) * brdf(wo, wi, nrm) * glm::dot(wi, nrm) / (r * r);
    }
  return sum / (n * n);
}

template <class Brdf>
double expected_pixel(int row, int col, int W, int H, double yfov, const glm::dvec3& e, double I, Brdf brdf) {
  return expected_pixel_i(
      row, col, W, H, yfov, e, [I](const glm::dvec3&) { return I; }, brdf);
}

class PlaneRadiance : public ::testing::TestWithParam<Baseline> {};

// Lambertian plane (rho = 0.5) lit by a 2 W/sr point source: radiance I rho / pi cos / r^2
// within 1 % at 1024 spp in every pixel.
TEST_P(PlaneRadiance, LambertianFollowsCosineOverRSquared) {
  const glm::dvec3 baseline = GetParam().b;
  const double rho = 0.5, I = 2.0, yfov = 0.8;
  const scene::Scene s = plane_scene(glm::vec3(static_cast<float>(rho)), 0.0f, 1.0f);
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, yfov);
  CameraEmitterSettings es;
  es.baseline_m = baseline;
  es.intensity_w_sr = I;
  const scene::Emitter em = make_camera_emitter(cam, es);
  RenderSettings st = small(8, 8, 1024);
  st.max_bounces = 1;
  st.brdf = BrdfModel::Lambertian;
  const RenderResult r = render(s, cam, em, st);
  auto lambert = [&](const glm::dvec3&, const glm::dvec3&, const glm::dvec3&) { return rho / kPi; };
  double worst = 0;
  for (int row = 0; row < 8; ++row)
    for (int col = 0; col < 8; ++col) {
      const double want = expected_pixel(row, col, 8, 8, yfov, baseline, I, lambert);
      worst = std::max(worst, std::abs(r.steady[px(r, row, col)] / want - 1.0));
      EXPECT_NEAR(r.steady[px(r, row, col)] / want, 1.0, 0.01) << row << "," << col;
      EXPECT_EQ(r.steady[64 + px(r, row, col)], r.steady[px(r, row, col)]);  // Total = Direct
      EXPECT_EQ(r.steady[128 + px(r, row, col)], 0.0f);
    }
  std::printf("[measured] Lambertian plane: max relative radiance error %.5f\n", worst);
}

// The glTF metallic-roughness BRDF (rough dielectric: base 0.6, metallic 0, roughness 0.5)
// against the glTF 2.0 spec Appendix B formulas written out here:
// f = (1 - F) base / pi + F D V, F = 0.04 + 0.96 (1 - v.h)^5, D = a^2 / (pi ((n.h)^2 (a^2-1)+1)^2),
// V = 0.5 / (n.l sqrt((n.v)^2 (1-a^2) + a^2) + n.v sqrt((n.l)^2 (1-a^2) + a^2)), a = roughness^2.
TEST_P(PlaneRadiance, GltfDielectricFollowsSpecFormula) {
  const glm::dvec3 baseline = GetParam().b;
  const double base = 0.6, rough = 0.5, I = 1.0, yfov = 0.8;
  const scene::Scene s = plane_scene(glm::vec3(static_cast<float>(base)), 0.0f, static_cast<float>(rough));
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, yfov);
  const scene::Emitter em = make_camera_emitter(cam, {baseline});
  RenderSettings st = small(8, 8, 1024);
  st.max_bounces = 1;
  const RenderResult r = render(s, cam, em, st);
  auto gltf = [&](const glm::dvec3& v, const glm::dvec3& l, const glm::dvec3& n) {
    const glm::dvec3 h = glm::normalize(v + l);
    const double a = rough * rough, a2 = a * a;
    const double nh = glm::dot(n, h), nl = glm::dot(n, l), nv = glm::dot(n, v), vh = glm::dot(v, h);
    const double F = 0.04 + 0.96 * std::pow(1 - vh, 5);
    const double D = a2 / (kPi * std::pow(nh * nh * (a2 - 1) + 1, 2));
    const double V = 0.5 / (nl * std::sqrt(nv * nv * (1 - a2) + a2) + nv * std::sqrt(nl * nl * (1 - a2) + a2));
    return (1 - F) * base / kPi + F * D * V;
  };
  double worst = 0;
  for (int row = 0; row < 8; ++row)
    for (int col = 0; col < 8; ++col) {
      const double want = expected_pixel(row, col, 8, 8, yfov, baseline, I, gltf);
      worst = std::max(worst, std::abs(r.steady[px(r, row, col)] / want - 1.0));
      EXPECT_NEAR(r.steady[px(r, row, col)] / want, 1.0, 0.01) << row << "," << col;
    }
  std::printf("[measured] glTF dielectric plane: max relative radiance error %.5f\n", worst);
}

INSTANTIATE_TEST_SUITE_P(Emitter, PlaneRadiance,
                         ::testing::Values(Baseline{glm::dvec3(0.0), "at_camera"},
                                           Baseline{glm::dvec3(0.3, -0.1, 0.0), "with_baseline"}),
                         baseline_name);

// --- Histogram against steady image and exact phasors ------------------------------------

// The plane plus a perpendicular side wall, so that both channels are populated.
scene::Scene plane_and_wall() {
  scene::Scene s = plane_scene(glm::vec3(0.7f), 0.0f, 0.8f);
  const int m = add_material(s, glm::vec3(0.8f, 0.6f, 0.4f), 0.0f, 1.0f);
  add_quad(s, {0.8f, -3, -4}, {0, 6, 0}, {0, 0, 4}, m);  // x = 0.8, normal a x b = -x
  return s;
}

// Sum over bins = steady image (both sum the same contributions; conservation of the
// histogram, nothing outside the default axis), and the phasor from bin centres,
// M_hist = sum_b h_b exp(-j 2 pi f (start + (b + 1/2) width) / c), differs from the exact
// phasor by at most sum_b h_b * 2 pi f (width / 2) / c, since |exp(ja) - exp(jb)| <= |a - b|.
TEST(Transient, HistogramMatchesSteadyAndPhasors) {
  const scene::Scene s = plane_and_wall();
  const scene::Camera cam = test::look_at({0, 0, 0}, {0.2, 0, -1}, 0.9);
  const scene::Emitter em = make_camera_emitter(cam, {glm::dvec3(0.05, 0, 0)});
  RenderSettings st = small(8, 8, 32);
  st.max_bounces = 3;
  st.frequencies_hz = {20e6, 300e6};
  st.transient.enabled = true;
  st.transient.start_m = 0;  // an explicit start: the geometric end, which bounds every path
  const RenderResult r = render(s, cam, em, st);
  ASSERT_GT(r.axis.bins, 0);
  EXPECT_EQ(r.stats.transient_out_of_range, 0u);
  const int T = r.axis.bins, F = 2;
  const std::size_t npix = 64;
  const std::vector<float> transient = r.transient.dense();
  double checked_indirect = 0, worst = 0;
  for (int c = 0; c < kNumChannels; ++c)
    for (std::size_t p = 0; p < npix; ++p) {
      double sum = 0;
      for (int b = 0; b < T; ++b) sum += transient[(c * npix + p) * T + b];
      const double steady = r.steady[c * npix + p];
      EXPECT_NEAR(sum, steady, 1e-5 * steady + 1e-12) << c << " " << p;
      if (c == 2) checked_indirect += steady;
      for (int f = 0; f < F; ++f) {
        const double k = kTwoPi * st.frequencies_hz[f] / kSpeedOfLight;
        std::complex<double> mh(0);
        for (int b = 0; b < T; ++b) {
          const double L = r.axis.start_m + (b + 0.5) * r.axis.bin_width_m;
          mh += double(transient[(c * npix + p) * T + b]) * std::polar(1.0, -k * L);
        }
        const std::complex<double> exact(r.phasors[(c * F + f) * npix + p]);
        const double bound = sum * k * r.axis.bin_width_m / 2;
        if (bound > 0) worst = std::max(worst, std::abs(mh - exact) / bound);
        EXPECT_LE(std::abs(mh - exact), bound * (1 + 1e-4) + 1e-6 * sum) << c << " " << p << " " << f;
      }
    }
  EXPECT_GT(checked_indirect, 0.0);  // the wall does inter-reflect
  std::printf("[measured] histogram phasor: max |M_hist - M| / bound = %.3f (bin %.4f m)\n", worst, r.axis.bin_width_m);
}

// --- Corner of two walls --------------------------------------------------------------------

// A floor y = -1 and a back wall z = -4. Any inter-reflection path e -> x2 -> x1 -> camera is
// at least as long as e -> x1 -> camera (triangle inequality), so in every pixel the first
// non-empty inter-reflection bin is never earlier than the first direct bin.
TEST(Transient, CornerInterReflectionNeverEarlier) {
  scene::Scene s;
  const int m = add_material(s, glm::vec3(0.8f), 0.0f, 1.0f);
  add_quad(s, {-5, -1, 0}, {10, 0, 0}, {0, 0, -4}, m);  // floor, normal (10,0,0)x(0,0,-4) = +y
  add_quad(s, {-5, -1, -4}, {10, 0, 0}, {0, 6, 0}, m);  // back wall, normal +z
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, -0.6, -4}, 0.9);
  const scene::Emitter em = make_camera_emitter(cam, {glm::dvec3(0.1, 0, 0)});
  RenderSettings st = small(8, 8, 64);
  st.max_bounces = 2;
  st.transient.enabled = true;
  st.transient.bin_width_m = 0.002;
  const RenderResult r = render(s, cam, em, st);
  const int T = r.axis.bins;
  const std::size_t npix = 64;
  const std::vector<float> transient = r.transient.dense();
  EXPECT_EQ(r.stats.transient_out_of_range, 0u);
  for (std::size_t p = 0; p < npix; ++p) {
    auto first = [&](int c) {
      for (int b = 0; b < T; ++b)
        if (transient[(c * npix + p) * T + b] > 0) return b;
      return -1;
    };
    const int d = first(1), i = first(2);
    ASSERT_GE(d, 0) << p;
    ASSERT_GE(i, 0) << p;  // every pixel has an inter-reflection (the test is not vacuous)
    EXPECT_GE(i, d) << p;
    // The centre ray's one-bounce path length 2 * GT range lies inside the footprint's span
    // of direct path lengths (it is their median for a path length linear across the pixel;
    // all 64 samples on one side has probability 2^-63).
    int last = d;
    for (int b = 0; b < T; ++b)
      if (transient[(1 * npix + p) * T + b] > 0) last = b;
    EXPECT_LE(r.axis.start_m + d * r.axis.bin_width_m, 2.0 * r.gt.range[p]) << p;
    EXPECT_GE(r.axis.start_m + (last + 1) * r.axis.bin_width_m, 2.0 * r.gt.range[p]) << p;
  }
}

// --- Closed diffuse enclosure -------------------------------------------------------------

// An inward-facing sphere (icosphere, 5120 faces) of Lambertian albedo rho with an isotropic
// point source of intensity I anywhere inside (off-centre here, so that the first-bounce
// radiosity is far from uniform). In a sphere the form factor from any surface element
// to dA is dA / A, so from the second bounce on the radiosity is uniform:
// B_n = rho^(n-1) * rho * Phi / A with Phi = 4 pi I, and every pixel sees radiance
// L_n = B_n / pi = rho^n 4 I / A for n >= 2 (exact for a sphere; the tessellation changes it
// by ~0.1 %). Checked: the inter-reflection channel at max_bounces 2 and 3 (no Russian
// roulette) against rho^2 and rho^2 + rho^3 times 4 I / A, and the ratio of successive
// increments = rho.
TEST(Enclosure, SphereMatchesAlbedoSeries) {
  const double rho = 0.6, I = 1.0;
  scene::Scene s;
  const int m = add_material(s, glm::vec3(static_cast<float>(rho)), 0.0f, 1.0f);
  test::add_inward_icosphere(s, {0, 0, 0}, 1.0f, 4, m);
  const double A = test::mesh_area(s.meshes[0]);
  const scene::Camera cam = test::look_at({0.2, 0.1, 0.3}, {-1, -0.2, -0.5}, 1.2);
  const scene::Emitter em = test::point_emitter({0.4, -0.3, 0.2}, I);  // off-centre on purpose
  RenderSettings st = small(16, 16, 1024);
  st.rr_start = 10;
  st.brdf = BrdfModel::Lambertian;
  auto mean_indirect = [&](int bounces) {
    st.max_bounces = bounces;
    const RenderResult r = render(s, cam, em, st);
    double sum = 0;
    for (int p = 0; p < 256; ++p) sum += r.steady[2 * 256 + p];
    return sum / 256;
  };
  const double l2 = mean_indirect(2), l3 = mean_indirect(3);
  const double unit = 4 * I / A;
  // 1024 spp x 256 pixels: standard error of the means ~0.35 %; tolerances ~4 sigma.
  EXPECT_NEAR(l2 / (rho * rho * unit), 1.0, 0.015);
  EXPECT_NEAR(l3 / ((rho * rho + rho * rho * rho) * unit), 1.0, 0.015);
  EXPECT_NEAR((l3 - l2) / l2, rho, 0.01);
  std::printf("[measured] sphere: L2/expected %.5f, L3/expected %.5f, increment ratio %.5f (rho %.2f)\n",
              l2 / (rho * rho * unit), l3 / ((rho * rho + rho * rho * rho) * unit), (l3 - l2) / l2, rho);
}

// --- Determinism -----------------------------------------------------------------------------

// Counter-based RNG and per-pixel accumulation: bit-identical results at 1 and 2 threads
// (and for a different tile size, which changes the schedule but not the per-pixel order).
TEST(Determinism, BitIdenticalAcrossThreadCounts) {
  const scene::Scene s = plane_and_wall();
  const scene::Camera cam = test::look_at({0, 0, 0}, {0.2, 0, -1}, 0.9);
  const scene::Emitter em = make_camera_emitter(cam, {glm::dvec3(0.05, 0, 0)});
  RenderSettings st = small(12, 10, 8);
  st.max_bounces = 4;
  st.rr_start = 2;
  st.frequencies_hz = {30e6};
  st.transient.enabled = true;
  st.tile_size = 4;
  st.seed = 1234;
  st.threads = 1;
  const RenderResult a = render(s, cam, em, st);
  st.threads = 2;
  const RenderResult b = render(s, cam, em, st);
  st.tile_size = 5;
  const RenderResult c = render(s, cam, em, st);
  for (const RenderResult* o : {&b, &c}) {
    ASSERT_EQ(a.steady.size(), o->steady.size());
    EXPECT_EQ(0, std::memcmp(a.steady.data(), o->steady.data(), a.steady.size() * sizeof(float)));
    ASSERT_EQ(a.phasors.size(), o->phasors.size());
    EXPECT_EQ(0, std::memcmp(a.phasors.data(), o->phasors.data(), a.phasors.size() * sizeof(std::complex<float>)));
    EXPECT_EQ(a.transient, o->transient);
    EXPECT_EQ(a.stats.shadow_rays, o->stats.shadow_rays);
    EXPECT_EQ(a.stats.extension_rays, o->stats.extension_rays);
  }
  // A different seed gives a different image (the seed is used).
  st.seed = 99;
  const RenderResult d = render(s, cam, em, st);
  EXPECT_NE(0, std::memcmp(a.steady.data(), d.steady.data(), a.steady.size() * sizeof(float)));
}

// Progress reports reach the pixel count exactly once at the end.
TEST(Progress, ReportsEveryTile) {
  const scene::Scene s = plane_scene(glm::vec3(0.5f), 0.0f, 1.0f);
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, 0.8);
  RenderSettings st = small(10, 7, 1);
  st.tile_size = 4;  // 3 x 2 tiles
  std::atomic<int> calls{0};
  std::atomic<std::int64_t> last{0};
  render(s, cam, make_camera_emitter(cam, {}), st, [&](std::int64_t done, std::int64_t total) {
    ++calls;
    EXPECT_EQ(total, 70);
    std::int64_t prev = last.load();
    while (done > prev && !last.compare_exchange_weak(prev, done)) {
    }
  });
  EXPECT_EQ(calls.load(), 6);
  EXPECT_EQ(last.load(), 70);
}

// --- Emitter profiles and textures -----------------------------------------------------------

// Spot profiles (scene.h, KHR_lights_punctual): a spot at the camera along -z, outer cone
// 0.25 rad. Lambertian plane radiance I(theta) rho / pi cos / r^2 (footprint quadrature) in
// pixels wholly inside the cone (2048 spp; 1 %, but 3 % for KhrSpot whose t^2 falloff goes
// from 0 to ~0.3 across a pixel next to the cone edge, so its per-pixel noise is larger),
// exactly 0 in pixels wholly outside. Profiles:
// Uniform I = 3; CosinePower I = 3 cos^4 theta; KhrSpot (inner 0.02 rad)
// I = 3 t^2, t = clamp((cos theta - cos outer) / (cos inner - cos outer), 0, 1).
struct SpotCase {
  scene::Emitter::Profile profile;
  const char* name;
};
void PrintTo(const SpotCase& c, std::ostream* os) { *os << c.name; }
class SpotProfile : public ::testing::TestWithParam<SpotCase> {};

TEST_P(SpotProfile, ConeAndProfile) {
  const double rho = 0.5, yfov = 0.6, cone = 0.25, inner = 0.02;
  const scene::Scene s = plane_scene(glm::vec3(static_cast<float>(rho)), 0.0f, 1.0f);
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, yfov);
  scene::Emitter em;
  em.type = scene::Emitter::Type::Spot;
  em.direction = {0, 0, -1};
  em.intensity = 3.0;
  em.profile = GetParam().profile;
  em.outer_cone = cone;
  em.inner_cone = inner;
  em.exponent = 4;
  RenderSettings st = small(8, 8, 2048);
  st.max_bounces = 1;
  st.brdf = BrdfModel::Lambertian;
  const RenderResult r = render(s, cam, em, st);
  auto lambert = [&](const glm::dvec3&, const glm::dvec3&, const glm::dvec3&) { return rho / kPi; };
  auto spot = [&](const glm::dvec3& d) {
    const double c = -d.z;  // cosine to the axis (0, 0, -1)
    if (c < std::cos(cone)) return 0.0;
    switch (GetParam().profile) {
      case scene::Emitter::Profile::Uniform: return 3.0;
      case scene::Emitter::Profile::CosinePower: return 3.0 * std::pow(c, 4);
      case scene::Emitter::Profile::KhrSpot: {
        const double t = std::clamp((c - std::cos(cone)) / (std::cos(inner) - std::cos(cone)), 0.0, 1.0);
        return 3.0 * t * t;
      }
    }
    return 0.0;
  };
  int inside = 0, outside = 0;
  double worst = 0;
  for (int row = 0; row < 8; ++row)
    for (int col = 0; col < 8; ++col) {
      // Cosines of the footprint's corners to the axis (emitter at the camera).
      double cmin = 1, cmax = -1;
      for (int k = 0; k < 4; ++k) {
        const glm::dvec3 d = glm::normalize(film_dir(col + (k & 1), row + (k >> 1), 8, 8, yfov));
        cmin = std::min(cmin, -d.z);
        cmax = std::max(cmax, -d.z);
      }
      const double v = r.steady[px(r, row, col)];
      if (cmin > std::cos(cone)) {
        ++inside;
        const double rel = v / expected_pixel_i(row, col, 8, 8, yfov, {0, 0, 0}, spot, lambert) - 1;
        worst = std::max(worst, std::abs(rel));
        const bool steep = GetParam().profile == scene::Emitter::Profile::KhrSpot;
        EXPECT_NEAR(rel, 0.0, steep ? 0.03 : 0.01) << row << "," << col;
      } else if (cmax < std::cos(cone)) {
        ++outside;
        EXPECT_EQ(v, 0.0f) << row << "," << col;
      }
    }
  EXPECT_GT(inside, 0);
  EXPECT_GT(outside, 0);
  std::printf("[measured] spot %s: %d pixels inside, max relative error %.4f; %d outside\n", GetParam().name, inside,
              worst, outside);
}

INSTANTIATE_TEST_SUITE_P(Emitter, SpotProfile,
                         ::testing::Values(SpotCase{scene::Emitter::Profile::Uniform, "uniform"},
                                           SpotCase{scene::Emitter::Profile::CosinePower, "cosine_power"},
                                           SpotCase{scene::Emitter::Profile::KhrSpot, "khr_spot"}),
                         [](const ::testing::TestParamInfo<SpotCase>& i) { return std::string(i.param.name); });

// make_camera_emitter: at the camera centre plus the camera-frame baseline, along the view
// axis (render.h contract), for a rotated camera: position = c2w (b, 1), direction = c2w (0,0,-1).
TEST(Emitter, CameraEmitterFollowsCameraFrame) {
  const scene::Camera cam = test::look_at({1, 2, 3}, {1, 2, 2}, 0.8);  // looks along -z
  const scene::Camera rot = test::look_at({1, 2, 3}, {2, 2, 3}, 0.8);  // looks along +x
  CameraEmitterSettings es;
  es.baseline_m = {0.1, 0.2, 0.0};
  const scene::Emitter a = make_camera_emitter(cam, es), b = make_camera_emitter(rot, es);
  EXPECT_NEAR(glm::length(a.position - glm::dvec3(1.1, 2.2, 3)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(a.direction - glm::dvec3(0, 0, -1)), 0.0, 1e-12);
  // Looking along +x with +y up, camera right is +z.
  EXPECT_NEAR(glm::length(b.position - glm::dvec3(1, 2.2, 3.1)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(b.direction - glm::dvec3(1, 0, 0)), 0.0, 1e-12);
}

// An oblique camera with a non-square image: GT distance at each pixel centre equals the
// ray-plane intersection for the ray built from glm::lookAt's frame (right = column 0,
// up = column 1, view = -column 2) and aspect W/H (square pixels) whatever the camera's own
// aspect_ratio, which is overridden with a warning (docs/conventions.md).
TEST(GroundTruth, ObliqueCameraAndAspect) {
  const scene::Scene s = plane_scene(glm::vec3(0.5f), 0.0f, 1.0f);
  for (double aspect : {0.0, 1.5}) {
    scene::Camera cam = test::look_at({1, 0.5, 3}, {0, 0, kPlaneZ}, 0.7);
    cam.aspect_ratio = aspect;
    RenderSettings st = small(8, 4, 1);
    const RenderResult r = render(s, cam, make_camera_emitter(cam, {}), st);
    const glm::dvec3 o(cam.camera_to_world[3]), right(cam.camera_to_world[0]), up(cam.camera_to_world[1]),
        view = -glm::dvec3(cam.camera_to_world[2]);
    const double a = 8.0 / 4.0, ty = std::tan(0.35);
    EXPECT_EQ(r.warnings.size(), aspect > 0 ? 1u : 0u);
    for (int row = 0; row < 4; ++row)
      for (int col = 0; col < 8; ++col) {
        const double nx = 2 * (col + 0.5) / 8 - 1, ny = 1 - 2 * (row + 0.5) / 4;
        const glm::dvec3 d = glm::normalize(nx * a * ty * right + ny * ty * up + view);
        const double t = (kPlaneZ - o.z) / d.z;
        EXPECT_NEAR(r.gt.distance[px(r, row, col)], t, 1e-4) << aspect << " " << row << "," << col;
        EXPECT_NEAR(r.gt.depth[px(r, row, col)], t * glm::dot(d, view), 1e-4);
      }
  }
}

// A scene without geometry renders to zeros with -1 ids (no crash, no NaN).
TEST(GroundTruth, EmptySceneIsBlack) {
  const scene::Scene s;
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, 0.8);
  RenderSettings st = small(4, 4, 2);
  st.frequencies_hz = {20e6};
  st.transient.enabled = true;
  const RenderResult r = render(s, cam, make_camera_emitter(cam, {}), st);
  for (float v : r.steady) EXPECT_EQ(v, 0.0f);
  for (auto v : r.phasors) EXPECT_EQ(std::abs(v), 0.0f);
  for (int id : r.gt.object_id) EXPECT_EQ(id, -1);
  EXPECT_GT(r.axis.bins, 0);
}

// Ground-truth base colour = factor x Texture::sample(uv) at the pixel centre's hit, with the
// quad's uv affine in the hit point: uv = ((x + 20) / 40, (y + 20) / 40) (add_quad's uvs).
TEST(GroundTruth, BaseColourSamplesTexture) {
  scene::Scene s = plane_scene(glm::vec3(0.5f, 1.0f, 0.25f), 0.0f, 1.0f);
  scene::Texture tex;
  tex.width = 2;
  tex.height = 2;
  tex.rgba = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1, 1, 1, 1, 1};
  s.textures.push_back(tex);
  s.materials[0].base_color_texture = 0;
  const double yfov = 1.0;
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, yfov);
  RenderSettings st = small(6, 6, 1);
  st.max_bounces = 1;
  const RenderResult r = render(s, cam, make_camera_emitter(cam, {}), st);
  double spread = 0;
  for (int row = 0; row < 6; ++row)
    for (int col = 0; col < 6; ++col) {
      const glm::dvec3 x = on_plane(film_dir(col + 0.5, row + 0.5, 6, 6, yfov));
      const glm::vec2 uv((x.x + 20) / 40, (x.y + 20) / 40);
      const glm::vec3 want = glm::vec3(0.5f, 1.0f, 0.25f) * glm::vec3(tex.sample(uv));
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(r.gt.base_color[3 * px(r, row, col) + c], want[c], 1e-5) << row << "," << col;
        spread = std::max(spread, std::abs(double(want[c]) - r.gt.base_color[c]));
      }
    }
  EXPECT_GT(spread, 0.0);  // the texture does vary over the image
}

// A pixel whose centre ray misses holds 0 / -1 in the ground truth and 0 radiance.
TEST(GroundTruth, MissIsZeroAndMinusOne) {
  scene::Scene s;
  const int m = add_material(s, glm::vec3(0.5f), 0.0f, 1.0f);
  add_quad(s, {-20, -20, -2}, {20, 0, 0}, {0, 40, 0}, m);  // left half of the view only
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, 0.8);
  RenderSettings st = small(8, 4, 4);
  const RenderResult r = render(s, cam, make_camera_emitter(cam, {}), st);
  for (int row = 0; row < 4; ++row) {
    EXPECT_EQ(r.gt.object_id[px(r, row, 1)], 0);
    EXPECT_EQ(r.gt.object_id[px(r, row, 6)], -1);
    EXPECT_EQ(r.gt.material_id[px(r, row, 6)], -1);
    EXPECT_EQ(r.gt.distance[px(r, row, 6)], 0.0f);
    EXPECT_EQ(r.gt.range[px(r, row, 6)], 0.0f);
    EXPECT_EQ(r.steady[px(r, row, 6)], 0.0f);
    EXPECT_GT(r.steady[px(r, row, 1)], 0.0f);
  }
}

// --- Shadows ----------------------------------------------------------------------------------

// An occluder square at z = -1 (x in [0, 0.4], y in [-0.3, 0.3]) between the plane and an
// emitter at baseline (0.6, 0, 0). Its shadow on the plane z = -2 is the projection from e:
// x in [-0.6, 0.2], y in [-0.6, 0.6] (similar triangles). In pixels whose footprint sees the
// plane and lies wholly in or wholly out of the shadow (tested on a 32 x 32 grid), the direct
// radiance is exactly 0 in the shadow and the Lambertian closed form outside it.
TEST(Shadows, OccluderCastsExactShadow) {
  const double rho = 0.5, yfov = 0.8;
  scene::Scene s = plane_scene(glm::vec3(static_cast<float>(rho)), 0.0f, 1.0f);
  const int m = add_material(s, glm::vec3(0.5f), 0.0f, 1.0f);
  add_quad(s, {0.0f, -0.3f, -1.0f}, {0.4f, 0, 0}, {0, 0.6f, 0}, m);
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, yfov);
  const glm::dvec3 e(0.6, 0, 0);
  const scene::Emitter em = make_camera_emitter(cam, {e});
  RenderSettings st = small(16, 16, 256);
  st.max_bounces = 2;
  st.brdf = BrdfModel::Lambertian;
  const RenderResult r = render(s, cam, em, st);
  auto in_rect = [](const glm::dvec3& p) { return p.x >= 0.0 && p.x <= 0.4 && p.y >= -0.3 && p.y <= 0.3; };
  int shadowed = 0, lit = 0;
  for (int row = 0; row < 16; ++row)
    for (int col = 0; col < 16; ++col) {
      int blocked = 0, sees_occluder = 0;
      const int n = 32;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const glm::dvec3 d = film_dir(col + (j + 0.5) / n, row + (i + 0.5) / n, 16, 16, yfov);
          if (in_rect(d * (-1.0 / d.z))) ++sees_occluder;
          const glm::dvec3 x = on_plane(d);
          const double t = (-1.0 - x.z) / (e.z - x.z);
          if (in_rect(x + t * (e - x))) ++blocked;
        }
      if (sees_occluder > 0) continue;
      const double v = r.steady[256 + px(r, row, col)];  // direct channel
      if (blocked == n * n) {
        ++shadowed;
        EXPECT_EQ(v, 0.0f) << row << "," << col;
      } else if (blocked == 0) {
        ++lit;
        auto lambert = [&](const glm::dvec3&, const glm::dvec3&, const glm::dvec3&) { return rho / kPi; };
        EXPECT_NEAR(v / expected_pixel(row, col, 16, 16, yfov, e, 1.0, lambert), 1.0, 0.01);
      }
    }
  EXPECT_GT(shadowed, 5);
  EXPECT_GT(lit, 5);
}

// A closed cube [-1, 1]^3 of Lambertian albedo rho, inward faces, an isotropic point source
// inside: all emitted power Phi = 4 pi I lands on the walls, and the power leaving the walls
// after the n-th scattering is rho^n Phi (energy conservation). The camera, also inside,
// measures it: six 90-degree views (a cube map) see every wall point once, and the power
// leaving is the integral of pi L over the walls, sum over pixels of pi L(pixel) dA(pixel)
// with dA = Omega(pixel) r^2 / cos(theta_s) (pixel solid angle Omega in closed form, GT
// distance r and normal at the pixel centre; midpoint rule, O(pixel^2) error). Checked: direct
// = rho Phi, inter-reflection at max_bounces 3 = (rho^2 + rho^3) Phi.
TEST(Enclosure, BoxConservesEnergyPerBounce) {
  const double rho = 0.5, I = 1.0, phi = 4 * kPi * I;
  scene::Scene s;
  const int m = add_material(s, glm::vec3(static_cast<float>(rho)), 0.0f, 1.0f);
  // Inward faces (a x b points into the cube).
  add_quad(s, {-1, -1, -1}, {2, 0, 0}, {0, 2, 0}, m);  // z = -1, +z
  add_quad(s, {-1, -1, 1}, {0, 2, 0}, {2, 0, 0}, m);   // z = +1, -z
  add_quad(s, {-1, -1, -1}, {0, 0, 2}, {2, 0, 0}, m);  // y = -1, +y
  add_quad(s, {-1, 1, -1}, {2, 0, 0}, {0, 0, 2}, m);   // y = +1, -y
  add_quad(s, {-1, -1, -1}, {0, 2, 0}, {0, 0, 2}, m);  // x = -1, +x
  add_quad(s, {1, -1, -1}, {0, 0, 2}, {0, 2, 0}, m);   // x = +1, -x
  const scene::Emitter em = test::point_emitter({0.3, -0.2, 0.4}, I);
  const glm::dvec3 eye(-0.2, 0.1, 0.1);
  const int N = 48;
  RenderSettings st = small(N, N, 32);
  st.max_bounces = 3;
  st.rr_start = 10;
  st.brdf = BrdfModel::Lambertian;
  // Pixel solid angle of a pinhole with tan(fov/2) = 1: rectangle [x1,x2]x[y1,y2] on the
  // plane at unit distance, Omega = sum of +-atan(x y / sqrt(1 + x^2 + y^2)) over corners.
  auto F = [](double x, double y) { return std::atan(x * y / std::sqrt(1 + x * x + y * y)); };
  const glm::dvec3 axes[6][2] = {{{0, 0, -1}, {0, 1, 0}}, {{0, 0, 1}, {0, 1, 0}}, {{1, 0, 0}, {0, 1, 0}},
                                 {{-1, 0, 0}, {0, 1, 0}}, {{0, 1, 0}, {0, 0, 1}}, {{0, -1, 0}, {0, 0, -1}}};
  double direct = 0, indirect = 0, omega_total = 0;
  for (const auto& ax : axes) {
    const glm::dvec3 f = ax[0], u = ax[1], r = glm::cross(f, u);
    scene::Camera cam;
    cam.camera_to_world = glm::dmat4(glm::dvec4(r, 0), glm::dvec4(u, 0), glm::dvec4(-f, 0), glm::dvec4(eye, 1));
    cam.yfov = kPi / 2;
    const RenderResult res = render(s, cam, em, st);
    for (int row = 0; row < N; ++row)
      for (int col = 0; col < N; ++col) {
        const double x1 = 2.0 * col / N - 1, x2 = 2.0 * (col + 1) / N - 1;
        const double y1 = 1 - 2.0 * (row + 1) / N, y2 = 1 - 2.0 * row / N;
        const double omega = F(x2, y2) - F(x1, y2) - F(x2, y1) + F(x1, y1);
        omega_total += omega;
        const std::size_t p = px(res, row, col);
        const double xc = 0.5 * (x1 + x2), yc = 0.5 * (y1 + y2);
        const glm::dvec3 d = glm::normalize(xc * r + yc * u + f);
        const glm::dvec3 n(res.gt.normal[3 * p], res.gt.normal[3 * p + 1], res.gt.normal[3 * p + 2]);
        const double dist = res.gt.distance[p];
        const double dA = omega * dist * dist / std::abs(glm::dot(n, d));
        direct += kPi * res.steady[N * N + p] * dA;
        indirect += kPi * res.steady[2 * N * N + p] * dA;
      }
  }
  EXPECT_NEAR(omega_total, 4 * kPi, 1e-9);  // the six views tile the sphere of directions
  // Measured ~0.1 % off; 1 % leaves room for the midpoint rule at the cube's edges.
  EXPECT_NEAR(direct / (rho * phi), 1.0, 0.01);
  EXPECT_NEAR(indirect / ((rho * rho + rho * rho * rho) * phi), 1.0, 0.01);
  std::printf("[measured] box: direct power / rho Phi = %.5f, inter-reflection / (rho^2+rho^3) Phi = %.5f\n",
              direct / (rho * phi), indirect / ((rho * rho + rho * rho * rho) * phi));
}

}  // namespace
}  // namespace tof::render
