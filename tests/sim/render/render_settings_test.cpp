// Render settings validation and the transient histogram axis rule (sim/render/render.h,
// render_detail.h), split from render_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/render/render.h"
#include "sim/render/render_detail.h"
#include "test_scenes.h"
#include "tof/conventions.h"

namespace tof::render {
namespace {

using test::add_material;
using test::add_quad;

// A large plane z = -2 facing +z (towards a camera at the origin looking down -z).
scene::Scene plane_scene(glm::vec3 base, float metallic, float roughness) {
  scene::Scene s;
  const int m = add_material(s, base, metallic, roughness);
  add_quad(s, {-20, -20, -2.0f}, {40, 0, 0}, {0, 40, 0}, m);
  return s;
}

// The plane plus a perpendicular side wall, so that both channels are populated.
scene::Scene plane_and_wall() {
  scene::Scene s = plane_scene(glm::vec3(0.7f), 0.0f, 0.8f);
  const int m = add_material(s, glm::vec3(0.8f, 0.6f, 0.4f), 0.0f, 1.0f);
  add_quad(s, {0.8f, -3, -4}, {0, 6, 0}, {0, 0, 4}, m);  // x = 0.8, normal a x b = -x
  return s;
}

RenderSettings small(int w, int h, int spp) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.spp = spp;
  s.threads = 2;
  return s;
}

// --- Validation ------------------------------------------------------------------------------

// Each bad field throws std::invalid_argument naming the field.
TEST(Validation, NamesTheBadField) {
  auto expect_bad = [](RenderSettings s, const std::string& field) {
    try {
      validate(s);
      ADD_FAILURE() << "no error for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  RenderSettings ok;
  EXPECT_NO_THROW(validate(ok));
  RenderSettings s = ok;
  s.width = 0;
  expect_bad(s, "width");
  s = ok;
  s.height = -3;
  expect_bad(s, "height");
  s = ok;
  s.spp = 0;
  expect_bad(s, "spp");
  s = ok;
  s.max_bounces = 0;
  expect_bad(s, "max_bounces");
  s = ok;
  s.threads = -1;
  expect_bad(s, "threads");
  s = ok;
  s.tile_size = 0;
  expect_bad(s, "tile_size");
  s = ok;
  s.frequencies_hz = {20e6, 0.0};
  expect_bad(s, "frequencies_hz[1]");
  s.frequencies_hz = {std::nan("")};
  expect_bad(s, "frequencies_hz[0]");
  s.frequencies_hz = {INFINITY};
  expect_bad(s, "frequencies_hz[0]");
  s = ok;
  s.transient.bin_width_m = std::nan("");
  expect_bad(s, "transient.bin_width_m");
  s = ok;
  s.transient.start_m = INFINITY;
  expect_bad(s, "transient.start_m");
  s = ok;
  s.transient.bins = kMaxBins + 1;
  expect_bad(s, "transient.bins");
  // render() validates too, before touching the scene.
  const scene::Scene sc = plane_scene(glm::vec3(0.5f), 0.0f, 1.0f);
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, 0.8);
  s = ok;
  s.spp = -1;
  EXPECT_THROW(render(sc, cam, make_camera_emitter(cam, {}), s), std::invalid_argument);
}

// --- Histogram axis rule -------------------------------------------------------------------

// Bounds [0,1]^3, camera at (0.5, 0.5, 3) and emitter at (0.5, 0.5, 2): the nearest path
// length is 2 + 1 = 3 m; the farthest is |cam - (0,0,0)| + |em - (0,0,0)| + (N - 1) sqrt(3)
// (geometry of the box). Default width c * 10 ps unless span / 1024 is larger.
TEST(TransientAxis, DefaultRuleFromBounds) {
  const scene::Bounds b{glm::dvec3(0.0), glm::dvec3(1.0)};
  const glm::dvec3 cam(0.5, 0.5, 3), em(0.5, 0.5, 2);
  RenderSettings s;
  s.max_bounces = 1;
  const TransientAxis a = transient_axis(b, cam, em, s);
  const double lmax = std::sqrt(0.5 + 9.0) + std::sqrt(0.5 + 4.0);
  EXPECT_NEAR(a.start_m, 3.0, 1e-12);
  EXPECT_NEAR(a.bin_width_m, kSpeedOfLight * 10e-12, 1e-15);
  EXPECT_GE(a.start_m + a.bins * a.bin_width_m, lmax);
  EXPECT_LT(a.start_m + (a.bins - 2) * a.bin_width_m, lmax);
  s.max_bounces = 6;  // span ~ 14.3 m > 1024 * 3 mm: width = span / 1024
  const TransientAxis c = transient_axis(b, cam, em, s);
  EXPECT_NEAR(c.bin_width_m, (lmax + 5 * std::sqrt(3.0) - 3.0) / kMaxDefaultBins, 1e-12);
  EXPECT_LE(c.bins, kMaxDefaultBins + 1);
  s.transient.start_m = 0;
  s.transient.bins = 10;  // explicit count: width = span / bins
  const TransientAxis d = transient_axis(b, cam, em, s);
  EXPECT_EQ(d.bins, 10);
  EXPECT_NEAR(d.start_m, 0.0, 0);
  EXPECT_NEAR(d.bin_width_m, (lmax + 5 * std::sqrt(3.0)) / 10, 1e-12);
}

TEST(TransientAxis, PilotQuantileFromSamples) {
  // Weights 1 at L = 1.000, 1.001, ..., 1.999 m (1000 samples) plus one 1e-5 share far out at
  // 50 m: the 0.9999 quantile is the last unit sample, L = 1.999 (cumulative 999 / (1000 +
  // 0.01) < 0.9999 at L = 1.998). End = 1.999 + 0.05 (1.999 - 1) + 2 x 2.998 mm.
  TransientAxis geo;
  geo.start_m = 1.0;
  geo.bin_width_m = 0.1;
  geo.bins = 1000;  // geometric end 101 m
  std::vector<render::PathSample> v;
  for (int i = 999; i >= 0; --i) v.push_back({1.0 + 0.001 * i, 1.0});
  v.push_back({50.0, 0.01});
  const TransientAxis a = render::pilot_transient_axis(geo, v);
  const double base = kSpeedOfLight * 10e-12, end = 1.999 + 0.05 * 0.999 + 2 * base;
  EXPECT_EQ(a.start_m, 1.0);
  EXPECT_NEAR(a.bin_width_m, base, 1e-15);  // span ~1.06 m < 1024 x 3 mm
  EXPECT_EQ(a.bins, static_cast<int>(std::ceil((end - 1.0) / base)));
  // The end never passes the geometric one; no light leaves the geometric axis.
  geo.bins = 10;  // ends at 2 m
  EXPECT_NEAR(render::pilot_transient_axis(geo, v).bins * base + 1.0, 2.0, base);
  EXPECT_EQ(render::pilot_transient_axis(geo, {}).bins, 10);
  // A long tail widens the bins to at most kMaxDefaultBins.
  geo.bins = 1000;
  v.push_back({90.0, 1e6});
  const TransientAxis w = render::pilot_transient_axis(geo, v);
  EXPECT_LE(w.bins, kMaxDefaultBins + 1);
  EXPECT_GT(w.start_m + w.bins * w.bin_width_m, 90.0);
}

TEST(Transient, PilotAxisHoldsTheLightInFewerBins) {
  // The corner scene with 6 bounces: the geometric axis spans max_bounces diagonals; the pilot's
  // axis keeps 10 ps bins and loses at most ~1e-4 of the energy (its quantile; measured below),
  // identically for 1 and 2 threads.
  const scene::Scene s = plane_and_wall();
  const scene::Camera cam = test::look_at({0, 0, 0}, {0.2, 0, -1}, 0.9);
  const scene::Emitter em = make_camera_emitter(cam, {glm::dvec3(0.05, 0, 0)});
  RenderSettings st = small(8, 8, 32);
  st.max_bounces = 6;
  st.transient.enabled = true;
  const RenderResult r = render(s, cam, em, st);
  RenderSettings geo = st;
  geo.transient.start_m = r.axis.start_m;  // explicit: the geometric rule
  const RenderResult g = render(s, cam, em, geo);
  EXPECT_LT(r.axis.bins * r.axis.bin_width_m, g.axis.bins * g.axis.bin_width_m);
  EXPECT_LE(r.axis.bin_width_m, g.axis.bin_width_m);
  double total = 0;
  for (std::size_t p = 0; p < 64; ++p) total += r.steady[p];
  const double lost = r.stats.transient_out_of_range_weight / total;
  std::printf("pilot axis: %d bins of %.4g m (geometric %d of %.4g m), energy outside %.3g\n", r.axis.bins,
              r.axis.bin_width_m, g.axis.bins, g.axis.bin_width_m, lost);
  EXPECT_LT(lost, 1e-3);  // 10 x the pilot's 1e-4 quantile: room for the pilot's sampling error
  RenderSettings one = st;
  one.threads = 1;
  const RenderResult r1 = render(s, cam, em, one);
  EXPECT_EQ(r1.axis.bins, r.axis.bins);
  EXPECT_EQ(r1.axis.bin_width_m, r.axis.bin_width_m);
  EXPECT_EQ(r1.transient, r.transient);
}

}  // namespace
}  // namespace tof::render
