// Subsurface scattering (TOF_materials_subsurface) and the Henyey-Greenstein
// phase function. Expected values: the plane albedo of a semi-infinite isotropically scattering
// medium with a matched boundary, R(mu0) = 1 - H(mu0) sqrt(1 - albedo) (Chandrasekhar 1960,
// Radiative Transfer, ch. IV), with H solved here from its integral equation; the HG density and
// its closed-form CDF (Henyey & Greenstein 1941).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/render/medium.h"
#include "sim/render/render.h"
#include "test_scenes.h"
#include "tof/conventions.h"

namespace tof::render::test {
namespace {

// Gauss-Legendre nodes / weights on [0, 1] (Newton iteration on P_n, Numerical Recipes 4.6).
void gauss_legendre01(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(n, 0);
  w.assign(n, 0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), pp = 0;
    for (int it = 0; it < 100; ++it) {
      double p1 = 1, p2 = 0;
      for (int j = 1; j <= n; ++j) {
        const double p3 = p2;
        p2 = p1;
        p1 = ((2 * j - 1) * z * p2 - (j - 1) * p3) / j;
      }
      pp = n * (z * p1 - p2) / (z * z - 1);
      const double dz = p1 / pp;
      z -= dz;
      if (std::abs(dz) < 1e-15) break;
    }
    x[i] = 0.5 * (1 - z);
    w[i] = 1.0 / ((1 - z * z) * pp * pp);  // 2 / ((1 - z^2) P'^2) scaled by 1/2
  }
}

// Chandrasekhar's H function of isotropic scattering with albedo a, from
// 1 / H(mu) = sqrt(1 - a) + (a / 2) int_0^1 mu' H(mu') / (mu + mu') dmu' (fixed-point iteration
// on a 96-point Gauss grid), evaluated at mu.
double chandrasekhar_h(double a, double mu) {
  std::vector<double> x, w;
  gauss_legendre01(96, x, w);
  std::vector<double> h(x.size(), 1.0);
  auto eval = [&](double m) {
    double s = 0;
    for (std::size_t j = 0; j < x.size(); ++j) s += w[j] * x[j] * h[j] / (m + x[j]);
    return 1.0 / (std::sqrt(1 - a) + 0.5 * a * s);
  };
  for (int it = 0; it < 2000; ++it) {
    std::vector<double> hn(x.size());
    double diff = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      hn[i] = eval(x[i]);
      diff = std::max(diff, std::abs(hn[i] - h[i]));
    }
    h = hn;
    if (diff < 1e-13) break;
  }
  return eval(mu);
}

TEST(Chandrasekhar, ReferenceHFunction) {
  // Moment identity int_0^1 H dmu = (2 / a)(1 - sqrt(1 - a)) for every albedo (Chandrasekhar
  // 1960, ch. V), independent of the fixed-point form solved; H(0) = 1.
  std::vector<double> x, w;
  gauss_legendre01(64, x, w);
  for (double a : {0.3, 0.8, 0.95, 0.99}) {
    EXPECT_NEAR(chandrasekhar_h(a, 0.0), 1.0, 1e-6);
    double m0 = 0;
    for (std::size_t i = 0; i < x.size(); ++i) m0 += w[i] * chandrasekhar_h(a, x[i]);
    EXPECT_NEAR(m0, 2 / a * (1 - std::sqrt(1 - a)), 1e-6) << a;
  }
}

// A large index-matched box (sigma_t = 100 / m, 200 x 100 x 200 mean free paths) lit at normal
// incidence by a distant point source of irradiance E = 1 W/m^2; a distant narrow camera at polar
// angle acos(mu) sees radiance L(mu) = f(mu) E with f the medium's reflectance distribution. By
// reciprocity and azimuthal symmetry R(1) = 2 pi int_0^1 f(mu) mu dmu, by 6-point Gauss-Legendre.
TEST(Subsurface, SemiInfiniteAlbedoMatchesChandrasekhar) {
  std::vector<double> mu, wq;
  gauss_legendre01(6, mu, wq);
  for (double a : {0.3, 0.8, 0.95}) {
    const double st = 100;
    scene::Scene sc;
    const int m = add_material(sc, glm::vec3(1.0f), 0.0f, 1.0f);
    sc.materials[m].ior = 1.0f;  // index-matched boundary
    sc.materials[m].subsurface = scene::Subsurface{a * st, (1 - a) * st, 0.0};
    add_box(sc, {-1, -1, -1}, {1, 0, 1}, m);
    const double H = 1000;
    const scene::Emitter em = point_emitter({0, H, 0}, H * H);  // E = 1 at the surface
    RenderSettings s;
    s.width = s.height = 2;
    s.spp = 4096;
    s.seed = 11;
    s.max_bounces = 100000;
    s.max_returns = 0;
    s.brdf = BrdfModel::Lambertian;
    s.path_classes = true;
    double R = 0, Rq = 0;
    const double h1 = chandrasekhar_h(a, 1.0);
    for (std::size_t i = 0; i < mu.size(); ++i) {
      const double th = std::acos(mu[i]);
      const glm::dvec3 eye(5 * std::sin(th), 5 * std::cos(th), 0);
      const RenderResult r = render(sc, look_at(eye, {0, 0, 0}, 0.002), em, s);
      double L = 0;
      for (int p = 0; p < 4; ++p) L += r.steady[p] / 4;
      // Everything is subsurface (no surface reflection at a matched boundary).
      double Ls = 0;
      for (int p = 0; p < 4; ++p) Ls += r.steady[static_cast<int>(Channel::Subsurface) * 4 + p] / 4;
      EXPECT_NEAR(Ls, L, 1e-6 * L);
      R += kTwoPi * wq[i] * mu[i] * L;
      // The same quadrature applied to Chandrasekhar's exact law f = a/(4 pi) H(mu) H(1)/(mu + 1).
      Rq += kTwoPi * wq[i] * mu[i] * a / (4 * kPi) * chandrasekhar_h(a, mu[i]) * h1 / (mu[i] + 1);
    }
    const double expected = 1 - h1 * std::sqrt(1 - a);
    std::printf(
        "[measured] semi-infinite albedo %.2f: R rendered %.4f, Chandrasekhar %.4f (ratio %.4f); "
        "quadrature of the exact law %.4f\n",
        a, R, expected, R / expected, Rq);
    EXPECT_NEAR(Rq / expected, 1.0, 2e-3);  // the 6-point rule itself
    EXPECT_NEAR(R / expected, 1.0, 0.02);
  }
}

// Pearson chi-square of hg_sample's cosine against the HG CDF
// P(mu) = (1 - g^2) / (2 g) (1 / sqrt(1 + g^2 - 2 g mu) - 1 / (1 + g)), and the normalisation of
// hg_phase over the sphere.
TEST(Subsurface, HenyeyGreensteinSamplerChiSquare) {
  for (double g : {-0.7, 0.0, 0.3, 0.9}) {
    const int bins = 40, N = 200000;
    std::vector<double> count(bins, 0.0);
    const glm::dvec3 dir = glm::normalize(glm::dvec3(0.3, -0.5, 0.8));
    std::uint64_t state = 12345;
    auto uni = [&] {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      return static_cast<double>(state >> 11) * 0x1.0p-53;
    };
    for (int i = 0; i < N; ++i) {
      const glm::dvec3 w = hg_sample(dir, g, uni(), uni());
      ASSERT_NEAR(glm::length(w), 1.0, 1e-9);
      const double c = std::clamp(glm::dot(w, dir), -1.0, 1.0);
      count[std::min(bins - 1, static_cast<int>((c + 1) / 2 * bins))] += 1;
    }
    auto cdf = [&](double m) {
      if (std::abs(g) < 1e-9) return (m + 1) / 2;
      return (1 - g * g) / (2 * g) * (1 / std::sqrt(1 + g * g - 2 * g * m) - 1 / (1 + g));
    };
    double chi2 = 0;
    for (int b = 0; b < bins; ++b) {
      const double e = N * (cdf(-1 + 2.0 * (b + 1) / bins) - cdf(-1 + 2.0 * b / bins));
      chi2 += (count[b] - e) * (count[b] - e) / e;
    }
    // Normalisation: 2 pi int_-1^1 p(mu) dmu = 1 (midpoint rule, 20000 cells).
    double norm = 0;
    for (int i = 0; i < 20000; ++i) norm += kTwoPi * hg_phase(-1 + (i + 0.5) / 10000.0, g) / 10000.0;
    std::printf("[measured] HG g %.1f: chi2 %.1f (dof %d), normalisation %.6f\n", g, chi2, bins - 1, norm);
    EXPECT_LT(chi2, (bins - 1) + 5 * std::sqrt(2.0 * (bins - 1)));
    EXPECT_NEAR(norm, 1.0, 1e-3);
  }
}

}  // namespace
}  // namespace tof::render::test
