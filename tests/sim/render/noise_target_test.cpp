// The noise-target render (sim/render/noise_target.h): the frame-noise estimator on hand-made
// halves, and a render that stops at its target on a scene whose binned transient is known
// independently of the renderer (deterministic quadrature of the pixel footprint).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/render/noise_target.h"
#include "sim/render/render.h"
#include "tests/sim/render/test_scenes.h"
#include "tof/conventions.h"

namespace tof::render {
namespace {

// One channel, `pixels` pixels, `bins` bins; every pixel p < lit holds value(p) at bin `bin`.
SparseTransient one_bin(std::size_t pixels, int bins, std::size_t lit, std::uint32_t bin,
                        double (*value)(std::size_t)) {
  std::vector<float> dense(pixels * static_cast<std::size_t>(bins), 0.0f);
  for (std::size_t p = 0; p < lit; ++p) dense[p * bins + bin] = static_cast<float>(value(p));
  return SparseTransient::from_dense(1, pixels, bins, dense.data());
}

TEST(NoiseTarget, FrameNoiseIsTheRmsHalfDifferenceOverTheMean) {
  // 16 pixels with a = 1.2, b = 0.8 in bin 1: v = 1, e = 0.2 on every lit pixel, so r = 0.2.
  const auto a = one_bin(20, 4, 16, 1, [](std::size_t) { return 1.2; });
  const auto b = one_bin(20, 4, 16, 1, [](std::size_t) { return 0.8; });
  const FrameNoise fn = frame_noise(a, b, 0, 1, 90);
  ASSERT_EQ(fn.counted, 1);
  EXPECT_EQ(fn.lit[1], 16);
  EXPECT_NEAR(fn.noise, 0.2, 1e-6);
  EXPECT_NEAR(fn.per_window[1], 0.2, 1e-6);
  EXPECT_TRUE(std::isnan(fn.per_window[0]));
  // Windows of 2 bins: bins 0-1 are one window, same values.
  EXPECT_NEAR(frame_noise(a, b, 0, 2, 90).noise, 0.2, 1e-6);
  // 15 lit pixels are fewer than min_lit_pixels (16): nothing counted, the noise is NaN.
  const auto a15 = one_bin(20, 4, 15, 1, [](std::size_t) { return 1.2; });
  const auto b15 = one_bin(20, 4, 15, 1, [](std::size_t) { return 0.8; });
  const FrameNoise none = frame_noise(a15, b15, 0, 1, 90);
  EXPECT_EQ(none.counted, 0);
  EXPECT_TRUE(std::isnan(none.noise));
  // Unequal errors: e = +-0.1 on 8 pixels and +-0.3 on the other 8 (v = 1): r = sqrt(0.05).
  const auto ua = one_bin(16, 2, 16, 0, [](std::size_t p) { return p < 8 ? 1.1 : 1.3; });
  const auto ub = one_bin(16, 2, 16, 0, [](std::size_t p) { return p < 8 ? 0.9 : 0.7; });
  EXPECT_NEAR(frame_noise(ua, ub, 0, 1, 90).noise, std::sqrt(0.05), 1e-6);
  // A pixel only one half saw (a = 2, b = 0): v = 1, e = 1.
  const auto oa = one_bin(16, 1, 16, 0, [](std::size_t) { return 2.0; });
  const auto ob = one_bin(16, 1, 0, 0, [](std::size_t) { return 0.0; });
  EXPECT_NEAR(frame_noise(oa, ob, 0, 1, 90).noise, 1.0, 1e-6);
}

TEST(NoiseTarget, PercentileIsWeightedByTheWindowsEnergy) {
  // Window 0: v = 10 on 16 pixels, e = 1 (r = 0.1); window 1: v = 1, e = 0.5 (r = 0.5). Window 0
  // holds 10/11 = 91 % of the energy: the 90th energy percentile is 0.1, the 95th 0.5.
  std::vector<float> da(16 * 2), db(16 * 2);
  for (int p = 0; p < 16; ++p) da[p * 2] = 11, db[p * 2] = 9, da[p * 2 + 1] = 1.5f, db[p * 2 + 1] = 0.5f;
  const auto a = SparseTransient::from_dense(1, 16, 2, da.data()), b = SparseTransient::from_dense(1, 16, 2, db.data());
  EXPECT_NEAR(frame_noise(a, b, 0, 1, 90).noise, 0.1, 1e-6);
  EXPECT_NEAR(frame_noise(a, b, 0, 1, 95).noise, 0.5, 1e-6);
  // Up to 90 % of the energy only window 0 lies inside the fraction: window 1 is not counted.
  const FrameNoise head = frame_noise(a, b, 0, 1, 95, 0.9);
  EXPECT_EQ(head.counted, 1);
  EXPECT_EQ(head.last_window, 0);
  EXPECT_NEAR(head.noise, 0.1, 1e-6);
}

TEST(NoiseTarget, WindowSumsAddTheChannelsBinsOfEachWindow) {
  // 2 channels, 2 pixels, 5 bins; windows of 2 bins: [0, 1], [2, 3], [4].
  const float d[] = {1, 2, 0, 4, 5, /* pixel 1 */ 0, 0, 3, 0, 0,
                     // channel 1
                     9, 9, 9, 9, 9, 0, 7, 0, 0, 0};
  const auto t = SparseTransient::from_dense(2, 2, 5, d);
  const SparseTransient w = window_sums(t, 0, 2);
  w.check("window_sums");
  EXPECT_EQ(w.bins, 3);
  const std::vector<float> dense = w.dense();
  const std::vector<float> want{3, 4, 5, 0, 3, 0};
  EXPECT_EQ(dense, want);
  // Pixel 1's bin 1 holds light only in channel 1: window 0 gets an entry of 0 in channel 0.
  const SparseTransient w1 = window_sums(t, 1, 2);
  EXPECT_EQ(w1.dense(), (std::vector<float>{18, 18, 9, 7, 0, 0}));
}

TEST(NoiseTarget, WeightedSumMergesRowsBinForBin) {
  const float da[] = {1, 0, 2, 0, 0, 3};  // 2 pixels x 3 bins
  const float db[] = {0, 4, 2, 5, 0, 0};
  const auto a = SparseTransient::from_dense(1, 2, 3, da), b = SparseTransient::from_dense(1, 2, 3, db);
  const SparseTransient s = SparseTransient::weighted_sum(a, 0.25, b, 0.75);
  s.check("weighted_sum");
  const std::vector<float> d = s.dense();
  for (int i = 0; i < 6; ++i) EXPECT_FLOAT_EQ(d[i], 0.25f * da[i] + 0.75f * db[i]) << i;
}

// Lambertian plane z = -D facing a pinhole camera at the origin, a point source of intensity I
// at the camera. The film point (x, y) looks along (a, b, -1), a = (2x / W - 1) tan_x,
// b = (1 - 2y / H) tan_y; with n = |(a, b, 1)| the surface is at distance D n, the path length
// is L = 2 D n and the radiance I rho / (pi D^2) n^-3. The reference histogram of a pixel is the
// midpoint rule over a G x G grid of its footprint (the box filter the renderer estimates).
struct PlaneScene {
  static constexpr int W = 32, H = 24;
  static constexpr double D = 2.0, rho = 0.5, I = 10.0, yfov = 1.2;
  static constexpr double start = 3.9, width = 0.1;
  static constexpr int bins = 24;
  scene::Scene sc;
  scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, yfov);
  scene::Emitter em = test::point_emitter({0, 0, 0}, I);
  PlaneScene() {
    const int m = test::add_material(sc, glm::vec3(static_cast<float>(rho)), 0.0f, 1.0f);
    test::add_quad(sc, {-20, -20, static_cast<float>(-D)}, {40, 0, 0}, {0, 40, 0}, m);
  }
  RenderSettings settings() const {
    RenderSettings s;
    s.width = W;
    s.height = H;
    s.max_bounces = 1;
    s.brdf = BrdfModel::Lambertian;
    s.max_returns = 0;
    s.transient.enabled = true;
    s.transient.start_m = start;
    s.transient.bin_width_m = width;
    s.transient.bins = bins;
    return s;
  }
  // (W H, bins) reference histogram.
  std::vector<double> reference(int G = 256) const {
    const double tan_y = std::tan(0.5 * yfov), tan_x = tan_y * W / H, k = I * rho / (kPi * D * D);
    std::vector<double> ref(static_cast<std::size_t>(W) * H * bins, 0.0);
    for (int row = 0; row < H; ++row)
      for (int col = 0; col < W; ++col)
        for (int i = 0; i < G; ++i)
          for (int j = 0; j < G; ++j) {
            const double x = col + (i + 0.5) / G, y = row + (j + 0.5) / G;
            const double a = (2 * x / W - 1) * tan_x, b = (1 - 2 * y / H) * tan_y;
            const double n = std::sqrt(1 + a * a + b * b);
            const int t = static_cast<int>(std::floor((2 * D * n - start) / width));
            if (t >= 0 && t < bins)
              ref[(static_cast<std::size_t>(row) * W + col) * bins + t] += k / (n * n * n) / (G * G);
          }
    return ref;
  }
};

// The same statistic as frame_noise, with the true error (v - reference) in place of e.
// The same statistic as frame_noise, with the true error (v - reference) in place of e: the
// windows up to `energy_fraction` of the energy with enough lit pixels, their noise weighted by
// their energy.
double true_frame_noise(const std::vector<float>& v, const std::vector<double>& ref, std::size_t pixels, int bins,
                        double percentile, double energy_fraction) {
  std::vector<double> energy(bins, 0.0), noise(bins, NAN);
  std::vector<int> lit(bins, 0);
  for (int t = 0; t < bins; ++t) {
    double se2 = 0;
    for (std::size_t p = 0; p < pixels; ++p) {
      const double x = v[p * bins + t];
      if (!(x > 0)) continue;
      ++lit[t];
      energy[t] += x;
      se2 += (x - ref[p * bins + t]) * (x - ref[p * bins + t]);
    }
    noise[t] = std::sqrt(lit[t] * se2) / energy[t];
  }
  double total = 0;
  for (double e : energy) total += e;
  std::vector<std::pair<double, double>> counted;
  double cum = 0, counted_energy = 0;
  for (int t = 0; t < bins && cum < energy_fraction * total; ++t) {
    cum += energy[t];
    if (lit[t] >= min_lit_pixels(pixels)) counted.emplace_back(noise[t], energy[t]), counted_energy += energy[t];
  }
  std::sort(counted.begin(), counted.end());
  double acc = 0;
  for (const auto& [r, e] : counted)
    if ((acc += e) >= percentile / 100.0 * counted_energy) return r;
  return NAN;
}

void stops_at_the_target(RenderSampler sampler, double P) {
  const PlaneScene ps;
  RenderSettings s = ps.settings();
  s.sampler = sampler;
  s.spp = 8;
  s.seed = 5;
  NoiseTargetSettings t;
  t.relative_noise = P;
  t.channel = "total";
  NoiseTargetReport rep;
  const RenderResult r = render_to_noise_target(ps.sc, ps.cam, ps.em, s, t, rep);
  const std::vector<double> ref = ps.reference();
  const std::vector<float> dense = r.transient.dense();
  const std::size_t npix = static_cast<std::size_t>(PlaneScene::W) * PlaneScene::H;
  const std::vector<float> total(dense.begin(), dense.begin() + static_cast<std::ptrdiff_t>(npix * PlaneScene::bins));
  const double truth = true_frame_noise(total, ref, npix, PlaneScene::bins, t.percentile, t.energy_fraction);
  std::printf("[measured] %s: target %.3g reached %d at %d spp in %zu passes; estimate %.4g, true %.4g\n",
              sampler == RenderSampler::Sobol ? "sobol" : "independent", P, rep.reached, rep.spp, rep.passes.size(),
              rep.noise, truth);
  ASSERT_TRUE(rep.reached) << rep.stop;
  EXPECT_EQ(rep.stop, "target");
  EXPECT_GE(rep.passes.size(), 2u);  // the first pass (8 spp) is far from the target
  EXPECT_LE(rep.noise, P);
  EXPECT_GT(rep.passes[rep.passes.size() - 2].noise, P);  // it stopped at the first pass meeting it
  // The true noise of the result is at the target: the estimate is unbiased for the variance,
  // the final pass lands within a factor ~1.1 below P, and the estimate of a percentile over
  // 24 windows of ~50 pixels each scatters by ~15 %.
  EXPECT_LE(truth, 1.3 * P);
  EXPECT_GE(truth, 0.5 * P);
  EXPECT_EQ(rep.spp, static_cast<int>(r.stats.samples / npix));
}

TEST(NoiseTarget, StopsAtTheTargetOnAnAnalyticTransientIndependent) {
  stops_at_the_target(RenderSampler::Independent, 0.05);
}

TEST(NoiseTarget, StopsAtTheTargetOnAnAnalyticTransientSobol) { stops_at_the_target(RenderSampler::Sobol, 0.02); }

TEST(NoiseTarget, SameSeedSameResultWhateverTheThreads) {
  const PlaneScene ps;
  RenderSettings s = ps.settings();
  s.spp = 4;
  NoiseTargetSettings t;
  t.relative_noise = 0.1;
  t.channel = "total";
  NoiseTargetReport r1, r2;
  s.threads = 1;
  s.tile_size = 8;
  const RenderResult a = render_to_noise_target(ps.sc, ps.cam, ps.em, s, t, r1);
  s.threads = 2;
  s.tile_size = 5;
  const RenderResult b = render_to_noise_target(ps.sc, ps.cam, ps.em, s, t, r2);
  EXPECT_EQ(a.transient, b.transient);
  EXPECT_EQ(a.steady, b.steady);
  EXPECT_EQ(r1.spp, r2.spp);
  EXPECT_EQ(r1.noise, r2.noise);
}

TEST(NoiseTarget, CapsAndBadSettingsSaySo) {
  const PlaneScene ps;
  RenderSettings s = ps.settings();
  s.spp = 4;
  NoiseTargetSettings t;
  t.relative_noise = 1e-4;
  t.channel = "total";
  t.max_spp = 32;
  NoiseTargetReport rep;
  const RenderResult r = render_to_noise_target(ps.sc, ps.cam, ps.em, s, t, rep);
  EXPECT_FALSE(rep.reached);
  EXPECT_EQ(rep.stop, "max_spp");
  EXPECT_EQ(rep.spp, 32);
  EXPECT_NE(noise_target_summary(t, rep).find("not reached"), std::string::npos);
  // The inter-reflection channel of a one-bounce render holds no light: the run says so.
  t.channel = "";
  const RenderResult dark = render_to_noise_target(ps.sc, ps.cam, ps.em, s, t, rep);
  EXPECT_EQ(rep.channel, "inter_reflection");
  EXPECT_EQ(rep.stop, "no light");
  EXPECT_EQ(rep.passes.size(), 1u);
  t.channel = "subsurface";  // not in the legacy layout
  EXPECT_THROW(render_to_noise_target(ps.sc, ps.cam, ps.em, s, t, rep), std::invalid_argument);
  t.channel = "total";
  t.relative_noise = 0;
  EXPECT_THROW(t.validate(), std::invalid_argument);
  t.relative_noise = 0.1;
  t.max_spp = 2;  // below the first pass's 4 spp
  EXPECT_THROW(render_to_noise_target(ps.sc, ps.cam, ps.em, s, t, rep), std::invalid_argument);
}

}  // namespace
}  // namespace tof::render
