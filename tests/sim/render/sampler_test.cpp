// The sampler's dimension allocation (sim/render/sampler.h): named blocks map to distinct,
// stable stream dimensions, and every value is a pure function of its name.
#include <gtest/gtest.h>

#include <cstdint>
#include <set>
#include <tuple>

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

}  // namespace
}  // namespace tof::render
