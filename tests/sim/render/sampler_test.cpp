// The sampler's dimension allocation (sim/render/sampler.h): named blocks map to distinct,
// stable stream dimensions, and every value is a pure function of its name.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <tuple>
#include <vector>

#include "sim/render/rng.h"
#include "sim/render/sampler.h"

namespace tof::render {
namespace {

// The layout every output depends on (sampler.h, kDimLayout): film 0, 1; bounce k at 2 + 4 (k - 1);
// delta / medium / fluorescence / diffuse-transmission blocks at 2^20, 2^22, 2^24, 2^25 with 2,
// 4, 2, 1 dimensions per slot.
TEST(Sampler, DimensionLayoutIsStable) {
  EXPECT_EQ(sample_dimension(DimBlock::Film, 0, dims::kFilmX), 0u);
  EXPECT_EQ(sample_dimension(DimBlock::Film, 0, dims::kFilmY), 1u);
  EXPECT_EQ(sample_dimension(DimBlock::Bounce, 0, dims::kLobe), 2u);
  EXPECT_EQ(sample_dimension(DimBlock::Bounce, 0, dims::kRoulette), 5u);
  EXPECT_EQ(sample_dimension(DimBlock::Bounce, 9, dims::kDir2), 2u + 36u + 2u);
  EXPECT_EQ(sample_dimension(DimBlock::Delta, 0, dims::kDeltaChoice), 1ull << 20);
  EXPECT_EQ(sample_dimension(DimBlock::Delta, 7, dims::kReflect), (1ull << 20) + 15u);
  EXPECT_EQ(sample_dimension(DimBlock::Medium, 3, dims::kDistance), (1ull << 22) + 12u);
  EXPECT_EQ(sample_dimension(DimBlock::Medium, 3, dims::kMediumRoulette), (1ull << 22) + 15u);
  EXPECT_EQ(sample_dimension(DimBlock::Fluorescence, 5, dims::kDelay), (1ull << 24) + 11u);
  EXPECT_EQ(sample_dimension(DimBlock::DiffuseTransmission, 6, dims::kTransmitChoice), (1ull << 25) + 6u);
}

// Within each block's capacity no two names share a dimension: the blocks' ranges are ordered
// and disjoint, and inside a block (slot, offset) -> dimension is one-to-one.
TEST(Sampler, DimensionsAreDistinct) {
  for (int b = 0; b + 1 < kNumDimBlocks; ++b) {
    const DimBlockLayout& l = kDimLayout[b];
    EXPECT_GE(l.slots, 1u) << b;
    EXPECT_LE(l.base + l.stride * l.slots, kDimLayout[b + 1].base) << "block " << b << " runs into " << b + 1;
  }
  std::set<std::uint64_t> seen;
  std::size_t names = 0;
  for (int b = 0; b < kNumDimBlocks; ++b) {
    const DimBlockLayout& l = kDimLayout[b];
    const std::uint64_t slots = std::min<std::uint64_t>(l.slots, 3000);
    for (std::uint64_t s = 0; s < slots; ++s)
      for (unsigned o = 0; o < l.stride; ++o) {
        seen.insert(sample_dimension(static_cast<DimBlock>(b), s, o));
        ++names;
      }
    // The last slot of a block is distinct from the first of the next.
    if (b + 1 < kNumDimBlocks) {
      EXPECT_LT(sample_dimension(static_cast<DimBlock>(b), l.slots - 1, static_cast<unsigned>(l.stride - 1)),
                sample_dimension(static_cast<DimBlock>(b + 1), 0, 0));
    }
  }
  EXPECT_EQ(seen.size(), names);
}

// A value depends on (seed, pixel, sample index, name) only: the stream of rng.h at the mapped
// dimension, whatever was asked before, and different for other pixels or sample indices.
TEST(Sampler, ValuesArePureFunctionsOfTheirName) {
  Sampler a(42), b(42);
  a.start_pixel_sample(17, 3);
  b.start_pixel_sample(99, 0);
  (void)b.get_1d(DimBlock::Medium, 4, dims::kPhase1);
  b.start_pixel_sample(17, 3);
  const SampleStream ref(42, 17, 3);
  for (int blk = 0; blk < kNumDimBlocks; ++blk)
    for (std::uint64_t s = 0; s < 4; ++s) {
      const DimBlock block = static_cast<DimBlock>(blk);
      const double v = a.get_1d(block, s, 0);
      EXPECT_EQ(v, b.get_1d(block, s, 0));
      EXPECT_EQ(v, ref.get(sample_dimension(block, s, 0)));
      EXPECT_GE(v, 0.0);
      EXPECT_LT(v, 1.0);
    }
  const glm::dvec2 film = a.get_pixel_2d();
  EXPECT_EQ(film.x, ref.get(0));
  EXPECT_EQ(film.y, ref.get(1));
  const glm::dvec2 ph = a.get_2d(DimBlock::Medium, 2, dims::kPhase1);
  EXPECT_EQ(ph.x, a.get_1d(DimBlock::Medium, 2, dims::kPhase1));
  EXPECT_EQ(ph.y, a.get_1d(DimBlock::Medium, 2, dims::kPhase2));
  Sampler c(42);
  c.start_pixel_sample(17, 4);
  EXPECT_NE(c.get_1d(DimBlock::Bounce, 0, 0), a.get_1d(DimBlock::Bounce, 0, 0));
  c.start_pixel_sample(18, 3);
  EXPECT_NE(c.get_1d(DimBlock::Bounce, 0, 0), a.get_1d(DimBlock::Bounce, 0, 0));
}

// VertexSampler: bounce k (1-based) is Bounce slot k - 1, vertex v is slot v of the per-vertex
// blocks.
TEST(Sampler, VertexSamplerNamesBounceAndVertex) {
  Sampler s(7);
  s.start_pixel_sample(5, 1);
  const VertexSampler u(s, 3, 11);
  EXPECT_EQ(u.bounce(dims::kDir1), s.get_1d(DimBlock::Bounce, 2, dims::kDir1));
  EXPECT_EQ(u.vertex(DimBlock::Delta, dims::kReflect), s.get_1d(DimBlock::Delta, 11, dims::kReflect));
  EXPECT_EQ(u.vertex(DimBlock::Fluorescence, dims::kDelay), s.get_1d(DimBlock::Fluorescence, 11, dims::kDelay));
}

// Sobol mode: for every pixel, the first 2^m samples of each 2D pair the integrator uses (film,
// a bounce's BSDF direction, a medium event's phase direction) form a (0,m,2)-net in base 2 (every
// elementary interval of area 2^-m holds one point), and every 1D dimension (lobe choice,
// roulette, delta choice) puts one point in each interval of width 2^-m.
TEST(Sampler, SobolPrefixesAreNetsInEveryPairAndStratifiedIn1D) {
  auto is_net = [](const std::vector<glm::dvec2>& p, int m) {
    for (int a = 0; a <= m; ++a) {
      const int b = m - a;
      std::vector<int> count(std::size_t{1} << m, 0);
      for (const glm::dvec2& q : p) {
        const int i = static_cast<int>(q.x * (1 << a)), j = static_cast<int>(q.y * (1 << b));
        if (++count[(static_cast<std::size_t>(i) << b) | static_cast<std::size_t>(j)] > 1) return false;
      }
    }
    return true;
  };
  auto stratified = [](const std::vector<double>& v, int m) {
    std::vector<int> count(std::size_t{1} << m, 0);
    for (double x : v)
      if (++count[static_cast<std::size_t>(x * (1 << m))] > 1) return false;
    return true;
  };
  Sampler s(3, RenderSampler::Sobol);
  for (std::uint64_t pixel : {0ull, 1ull, 777ull, 123456ull})
    for (int m : {0, 1, 4, 7, 10}) {
      const int n = 1 << m;
      std::vector<glm::dvec2> film, dir, phase;
      std::vector<double> roulette, delta;
      for (int i = 0; i < n; ++i) {
        s.start_pixel_sample(pixel, static_cast<std::uint64_t>(i));
        film.push_back(s.get_pixel_2d());
        const VertexSampler u(s, 2, 1);
        dir.push_back(u.bounce_2d(dims::kDir1));
        EXPECT_EQ(dir.back().x, u.bounce(dims::kDir1));  // one pair, asked either way
        EXPECT_EQ(dir.back().y, u.bounce(dims::kDir2));
        phase.push_back(s.get_2d(DimBlock::Medium, 5, dims::kPhase1));
        roulette.push_back(u.bounce(dims::kRoulette));
        delta.push_back(u.vertex(DimBlock::Delta, dims::kDeltaChoice));
      }
      EXPECT_TRUE(is_net(film, m)) << "film, pixel " << pixel << " m " << m;
      EXPECT_TRUE(is_net(dir, m)) << "bsdf direction, pixel " << pixel << " m " << m;
      EXPECT_TRUE(is_net(phase, m)) << "phase direction, pixel " << pixel << " m " << m;
      EXPECT_TRUE(stratified(roulette, m)) << "roulette, pixel " << pixel << " m " << m;
      EXPECT_TRUE(stratified(delta, m)) << "delta choice, pixel " << pixel << " m " << m;
    }
}

// Sobol mode: pixels and dimensions are decorrelated (each has its own shuffle and scramble),
// and a value is a pure function of (seed, pixel, index, name).
TEST(Sampler, SobolStreamsDifferByPixelAndDimensionAndRepeat) {
  Sampler a(9, RenderSampler::Sobol), b(9, RenderSampler::Sobol), c(10, RenderSampler::Sobol);
  constexpr int n = 4096;
  double sxy = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
  for (int i = 0; i < n; ++i) {
    a.start_pixel_sample(40, static_cast<std::uint64_t>(i));
    b.start_pixel_sample(41, static_cast<std::uint64_t>(i));
    const double x = a.get_1d(DimBlock::Bounce, 0, dims::kLobe), y = b.get_1d(DimBlock::Bounce, 0, dims::kLobe);
    sxy += x * y, sx += x, sy += y, sxx += x * x, syy += y * y;
    EXPECT_NE(a.get_1d(DimBlock::Bounce, 0, dims::kLobe), a.get_1d(DimBlock::Bounce, 0, dims::kRoulette));
    c.start_pixel_sample(40, static_cast<std::uint64_t>(i));
    if (i > 0) {
      EXPECT_NE(x, c.get_1d(DimBlock::Bounce, 0, dims::kLobe));
    }
  }
  const double r = (n * sxy - sx * sy) / std::sqrt((n * sxx - sx * sx) * (n * syy - sy * sy));
  EXPECT_LT(std::abs(r), 0.05);  // two neighbouring pixels' lobe choices are uncorrelated
  b.start_pixel_sample(40, 17);
  a.start_pixel_sample(40, 17);
  EXPECT_EQ(a.get_1d(DimBlock::Medium, 3, dims::kDistance), b.get_1d(DimBlock::Medium, 3, dims::kDistance));
}

}  // namespace
}  // namespace tof::render
