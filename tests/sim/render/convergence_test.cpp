// Convergence order of the pixel estimate (sim/render/sampler.h): on a scene whose pixel
// integral is known in closed form, the error of the pixel mean falls at least as N^-0.75 with
// the Owen-scrambled Sobol sampler and as N^-0.5 with independent samples.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/render/render.h"
#include "tests/sim/render/test_scenes.h"
#include "tof/conventions.h"

namespace tof::render {
namespace {

// Lambertian plane z = -d facing a pinhole camera at the origin, lit by a point source of
// intensity I at the camera. The film point (x, y) of a pixel maps linearly to the direction
// (a, b, -1), a = (2x / W - 1) tan_x, b = (1 - 2y / H) tan_y, so the radiance it sees is
// L(a, b) = I rho / (pi d^2) (1 + a^2 + b^2)^(-3/2) (cos theta_i = 1 / n, r = d n, n = |(a, b, 1)|).
// Since d^2/da db atan(a b / sqrt(1 + a^2 + b^2)) = (1 + a^2 + b^2)^(-3/2), the pixel's box-filtered
// mean is I rho / (pi d^2) [F(a1, b1) - F(a0, b1) - F(a1, b0) + F(a0, b0)] / ((a1 - a0)(b1 - b0)).
double plane_pixel_mean(int col, int row, int W, int H, double tan_x, double tan_y, double k) {
  auto F = [](double a, double b) { return std::atan(a * b / std::sqrt(1 + a * a + b * b)); };
  const double a0 = (2.0 * col / W - 1) * tan_x, a1 = (2.0 * (col + 1) / W - 1) * tan_x;
  const double b0 = (1 - 2.0 * (row + 1) / H) * tan_y, b1 = (1 - 2.0 * row / H) * tan_y;
  return k * (F(a1, b1) - F(a0, b1) - F(a1, b0) + F(a0, b0)) / ((a1 - a0) * (b1 - b0));
}

// Least-squares slope of log(err) over log(N).
double loglog_slope(const std::vector<int>& n, const std::vector<double>& err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double m = static_cast<double>(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    const double x = std::log(n[i]), y = std::log(err[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

// RMS relative error of the pixel means over the image, for each spp.
std::vector<double> pixel_mean_errors(RenderSampler sampler, const std::vector<int>& spps) {
  constexpr int W = 4, H = 3;
  constexpr double d = 2.0, rho = 0.5, I = 10.0, yfov = 1.8;  // yfov ~103 degrees: the integrand varies
  scene::Scene sc;
  const int m = test::add_material(sc, glm::vec3(static_cast<float>(rho)), 0.0f, 1.0f);
  test::add_quad(sc, {-20, -20, static_cast<float>(-d)}, {40, 0, 0}, {0, 40, 0}, m);  // normal +z
  const scene::Camera cam = test::look_at({0, 0, 0}, {0, 0, -1}, yfov);
  const scene::Emitter em = test::point_emitter({0, 0, 0}, I);
  const double tan_y = std::tan(0.5 * yfov), tan_x = tan_y * W / H, k = I * rho / (kPi * d * d);
  std::vector<double> out;
  for (int spp : spps) {
    RenderSettings s;
    s.width = W;
    s.height = H;
    s.spp = spp;
    s.seed = 11;
    s.max_bounces = 1;
    s.brdf = BrdfModel::Lambertian;
    s.max_returns = 0;
    s.sampler = sampler;
    const RenderResult r = render(sc, cam, em, s);
    double e2 = 0;
    for (int row = 0; row < H; ++row)
      for (int col = 0; col < W; ++col) {
        const double exact = plane_pixel_mean(col, row, W, H, tan_x, tan_y, k);
        const double rel = (r.steady[row * W + col] - exact) / exact;
        e2 += rel * rel;
      }
    out.push_back(std::sqrt(e2 / (W * H)));
  }
  return out;
}

TEST(Convergence, SobolPixelMeanErrorFallsFasterThanIndependent) {
  const std::vector<int> spps{16, 64, 256, 1024, 4096};
  const std::vector<double> sobol = pixel_mean_errors(RenderSampler::Sobol, spps);
  const std::vector<double> indep = pixel_mean_errors(RenderSampler::Independent, spps);
  for (std::size_t i = 0; i < spps.size(); ++i)
    std::printf("[measured] %4d spp: RMS relative error of the pixel mean sobol %.3e, independent %.3e\n", spps[i],
                sobol[i], indep[i]);
  const double ks = loglog_slope(spps, sobol), ki = loglog_slope(spps, indep);
  std::printf("[measured] error ~ N^%.3f (sobol), N^%.3f (independent)\n", ks, ki);
  EXPECT_LE(ks, -0.75);
  // Independent samples: the central limit rate; 12 pixels give the RMS to ~20 %, so the slope
  // over 2.4 decades to about +-0.1.
  EXPECT_NEAR(ki, -0.5, 0.15);
  EXPECT_LT(sobol.back(), indep.back());
}

}  // namespace
}  // namespace tof::render
