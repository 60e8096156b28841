// Fluorescence (TOF_materials_fluorescence): Lambertian re-emission with an
// exponentially distributed delay of mean tau. Expected values: the Fourier transform of the
// delay density (1/tau) exp(-t/tau), 1 / (1 + j 2 pi f tau), so the phase lags the geometric
// phase by atan(2 pi f tau) (thesis ch. 6, h-hat(omega) with rho = 0); the histogram mass of bin
// [a, b) of delay is exp(-a/tau) - exp(-b/tau); the re-emitted radiance is QY (1 - base) / pi
// I cos / r^2 (docs/materials.md).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "sim/render/render.h"
#include "test_scenes.h"
#include "tof/conventions.h"

namespace tof::render::test {
namespace {

constexpr double kTau = 32e-9;  // thesis ch. 6: CdSe-CdS quantum dots
constexpr double kQy = 0.6, kBase = 0.2, kDist = 2.0;

scene::Scene fluorescent_plane() {
  scene::Scene sc;
  const int m = add_material(sc, glm::vec3(static_cast<float>(kBase)), 0.0f, 1.0f);
  sc.materials[m].fluorescence = scene::Fluorescence{kTau, kQy};
  add_quad(sc, {-4, -4, -kDist}, {8, 0, 0}, {0, 8, 0}, m);
  return sc;
}

RenderSettings settings() {
  RenderSettings s;
  s.width = s.height = 4;
  s.spp = 64;
  s.seed = 5;
  s.max_bounces = 1;
  s.brdf = BrdfModel::Lambertian;
  s.path_classes = true;
  return s;
}

TEST(Fluorescence, PhasorLagsByAtanOmegaTau) {
  const scene::Scene sc = fluorescent_plane();
  RenderSettings s = settings();
  s.frequencies_hz = {1e6, 5e6, 20e6, 80e6};
  const RenderResult r = render(sc, look_at({0, 0, 0}, {0, 0, -1}, 0.01), point_emitter({0, 0, 0}, 1.0), s);
  const std::size_t npix = 16, F = s.frequencies_hz.size();
  const int ch = static_cast<int>(Channel::Fluorescence);
  const double a_fl = kQy * (1 - kBase) / kPi / (kDist * kDist);  // pixel-centre radiance
  for (std::size_t f = 0; f < F; ++f) {
    const double fr = s.frequencies_hz[f], wt = kTwoPi * fr * kTau;
    double worst = 0;
    for (std::size_t p = 0; p < npix; ++p) {
      const std::complex<double> m(r.phasors[(ch * F + f) * npix + p]);
      // Remove the geometric phase of the pixel-centre one-bounce path (2 x GT range).
      const double geo = 4 * kPi * fr * r.gt.range[p] / kSpeedOfLight;
      const double lag = -std::arg(m * std::polar(1.0, geo));
      worst = std::max(worst, std::abs(lag / std::atan(wt) - 1));
      EXPECT_NEAR(lag / std::atan(wt), 1.0, 5e-3) << fr << " " << p;
      // |M| = a / sqrt(1 + (omega tau)^2) (narrow field: cos and r within 1e-4 of the centre).
      EXPECT_NEAR(std::abs(m) * std::sqrt(1 + wt * wt) / a_fl, 1.0, 2e-3);
    }
    std::printf("[measured] fluorescence %g MHz: atan(w tau) %.4f rad, worst relative lag error %.2e\n", fr * 1e-6,
                std::atan(wt), worst);
  }
  // Elastic part in the direct channel: base / pi I / r^2; channels partition the total.
  for (std::size_t p = 0; p < npix; ++p) {
    EXPECT_NEAR(r.steady[static_cast<int>(Channel::Direct) * npix + p] / (kBase / kPi / 4), 1.0, 2e-3);
    EXPECT_NEAR(r.steady[p], r.steady[npix + p] + r.steady[ch * npix + p], 1e-6 * r.steady[p]);
  }
  EXPECT_GT(r.stats.fluorescence_events, 0u);
}

// Histogram of the fluorescence channel: bins of 4 ns of delay from the 2 d path; Pearson
// chi-square of the bin masses against exp(-a/tau) - exp(-b/tau) (each sample has the same weight
// within 1e-4, so masses / weight are counts).
TEST(Fluorescence, HistogramIsExponential) {
  const scene::Scene sc = fluorescent_plane();
  RenderSettings s = settings();
  s.spp = 1024;
  s.steady = true;
  s.transient.enabled = true;
  const double bw = kSpeedOfLight * 4e-9;
  const int bins = 40;  // 160 ns = 5 tau
  s.transient.start_m = 2 * kDist - 1e-3;
  s.transient.bin_width_m = bw;
  s.transient.bins = bins;
  const RenderResult r = render(sc, look_at({0, 0, 0}, {0, 0, -1}, 0.01), point_emitter({0, 0, 0}, 1.0), s);
  const std::size_t npix = 16;
  const int ch = static_cast<int>(Channel::Fluorescence);
  std::vector<double> h(bins, 0.0);
  const std::vector<float> transient = r.transient.dense();
  double total = 0;
  for (std::size_t p = 0; p < npix; ++p) {
    for (int b = 0; b < bins; ++b) h[b] += transient[(ch * npix + p) * bins + b];
    total += r.steady[ch * npix + p];
  }
  const double N = static_cast<double>(npix) * s.spp;  // one fluorescent NEE sample each
  double chi2 = 0;
  const double t0 = 1e-3 / kSpeedOfLight;  // start offset of bin 0 before the 2 d path
  for (int b = 0; b < bins; ++b) {
    const double a = std::max(0.0, b * 4e-9 - t0), e = (b + 1) * 4e-9 - t0;
    const double pb = std::exp(-a / kTau) - std::exp(-e / kTau);
    const double ob = h[b] / total * N;
    chi2 += (ob - N * pb) * (ob - N * pb) / (N * pb);
  }
  // Tail beyond 5 tau counted out of range: fraction exp(-160/32) = 6.7e-3.
  const double tail = r.stats.transient_out_of_range / N;
  std::printf("[measured] fluorescence histogram: chi2 %.1f (dof %d), tail %.4f (expected %.4f)\n", chi2, bins - 1,
              tail, std::exp(-160e-9 / kTau));
  EXPECT_LT(chi2, (bins - 1) + 5 * std::sqrt(2.0 * (bins - 1)));
  EXPECT_NEAR(tail, std::exp(-160e-9 / kTau), 4 * std::sqrt(std::exp(-5.0) / N));
}

}  // namespace
}  // namespace tof::render::test
