// The low-discrepancy sampler core (sim/render/sobol.h): bit reversal, the first two Sobol
// dimensions against independent constructions (the van der Corput digits, Pascal's triangle mod 2,
// the direction-number recurrence), the nested (Owen) scramble's bijection and nesting, the
// (0,m,2)-net and 1D stratification of the shuffled scrambled sequences for any seed, and seed
// decorrelation. Expected values come from the definitions, never from the code's output.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "sim/render/sobol.h"

namespace tof::render {
namespace {

using u32 = std::uint32_t;
using u64 = std::uint64_t;

constexpr u32 kSeeds[] = {0u, 1u, 2u, 0x9e3779b9u, 0xdeadbeefu, 0xffffffffu};

// The top k bits of x (k = 0 .. 32) as an integer in [0, 2^k).
u32 top_bits(u32 x, int k) { return k == 0 ? 0u : x >> (32 - k); }

// Exactly one point per elementary interval of every shape a + b = m, for 2^m points.
void expect_net(const std::vector<std::pair<u32, u32>>& pts, int m) {
  ASSERT_EQ(pts.size(), size_t{1} << m);
  for (int a = 0; a <= m; ++a) {
    const int b = m - a;
    std::vector<int> count(size_t{1} << m, 0);
    for (auto [x, y] : pts) ++count[(top_bits(x, a) << b) | top_bits(y, b)];
    for (size_t c = 0; c < count.size(); ++c)
      ASSERT_EQ(count[c], 1) << "m=" << m << " a=" << a << " b=" << b << " cell=" << c;
  }
}

// Compile-time evaluation, values from the definitions: reversal moves bit 0 to bit 31; dim 1 of
// index 2 is the direction number v_2 = 0.11b; to_unit(2^31) = 1/2.
static_assert(reverse_bits32(1u) == 0x80000000u);
static_assert(sobol32(2u, 1) == 0xC0000000u);
static_assert(to_unit(0x80000000u) == 0.5);

// Bit reversal equals the bit-by-bit definition and is its own inverse.
TEST(Sobol, ReverseBitsMatchesNaiveLoopAndIsInvolution) {
  std::mt19937 rng(7);
  for (int n = 0; n < 100000; ++n) {
    const u32 x = n < 256 ? u32(n) : u32(rng());
    u32 naive = 0;
    for (int i = 0; i < 32; ++i) naive |= ((x >> i) & 1u) << (31 - i);
    ASSERT_EQ(reverse_bits32(x), naive) << x;
    ASSERT_EQ(reverse_bits32(reverse_bits32(x)), x) << x;
  }
}

// Dim 0 is the van der Corput sequence: 0, 1/2, 1/4, 3/4, 1/8, 5/8, 3/8, 7/8.
TEST(Sobol, Dim0IsVanDerCorput) {
  const double expected[] = {0.0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875};
  for (u32 i = 0; i < 8; ++i) EXPECT_EQ(to_unit(sobol32(i, 0)), expected[i]) << i;
}

// Dim 1 equals the generator-matrix product over GF(2) with the upper-triangular Pascal matrix
// mod 2 (C[r][c] = binomial(c, r) mod 2, built here by Pascal's rule), and the XOR of the
// direction numbers v_1 = 2^31, v_k = v_{k-1} ^ (v_{k-1} >> 1) selected by the index bits.
TEST(Sobol, Dim1MatchesPascalMatrixAndDirectionNumbers) {
  std::array<std::array<int, 32>, 32> binom_odd{};  // [c][r]
  for (int c = 0; c < 32; ++c) {
    binom_odd[c][0] = 1;
    for (int r = 1; r <= c; ++r) binom_odd[c][r] = binom_odd[c - 1][r - 1] ^ binom_odd[c - 1][r];
  }
  std::mt19937 rng(11);
  for (int n = 0; n < 100000; ++n) {
    const u32 index = n < 4096 ? u32(n) : u32(rng());
    u32 matrix = 0;  // digit r (weight 2^-(r+1)) is bit 31 - r
    for (int r = 0; r < 32; ++r) {
      int digit = 0;
      for (int c = 0; c < 32; ++c) digit ^= binom_odd[c][r] & int((index >> c) & 1u);
      matrix |= u32(digit) << (31 - r);
    }
    u32 directions = 0;
    u32 v = 0x80000000u;
    for (int c = 0; c < 32; ++c, v ^= v >> 1)
      if ((index >> c) & 1u) directions ^= v;
    ASSERT_EQ(sobol32(index, 1), matrix) << index;
    ASSERT_EQ(sobol32(index, 1), directions) << index;
  }
  // First values from the direction numbers 0.1b, 0.11b, 0.101b.
  const double expected[] = {0.0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875};
  for (u32 i = 0; i < 8; ++i) EXPECT_EQ(to_unit(sobol32(i, 1)), expected[i]) << i;
}

// The nested scramble permutes the 2^16 16-bit prefixes: x < 2^16 placed in the high bits gives
// 2^16 outputs whose top 16 bits are all distinct (hence the outputs are distinct too).
TEST(Sobol, NestedScrambleIsBijectionOnPrefixes) {
  for (u32 seed : kSeeds) {
    std::vector<bool> seen(1u << 16, false);
    for (u32 x = 0; x < (1u << 16); ++x) {
      const u32 prefix = nested_uniform_scramble(x << 16, seed) >> 16;
      ASSERT_FALSE(seen[prefix]) << "seed=" << seed << " x=" << x;
      seen[prefix] = true;
    }
  }
}

// Owen nesting: inputs sharing their top k bits give outputs sharing their top k bits, and
// (being a bijection on each prefix length) inputs differing there give outputs differing there.
TEST(Sobol, NestedScrambleKeepsSharedPrefixes) {
  std::mt19937 rng(3);
  for (u32 seed : kSeeds) {
    for (int k = 0; k <= 32; ++k) {
      const u32 high = k == 0 ? 0u : ~0u << (32 - k);
      for (int n = 0; n < 200; ++n) {
        const u32 x = u32(rng());
        const u32 same = (x & high) | (u32(rng()) & ~high);
        const u32 other = u32(rng());
        const u32 fx = nested_uniform_scramble(x, seed);
        ASSERT_EQ(top_bits(fx, k), top_bits(nested_uniform_scramble(same, seed), k)) << seed << " k=" << k;
        ASSERT_EQ(top_bits(x, k) == top_bits(other, k),
                  top_bits(fx, k) == top_bits(nested_uniform_scramble(other, seed), k))
            << seed << " k=" << k;
      }
    }
  }
}

// A nonzero seed actually scrambles: some inputs move.
TEST(Sobol, NestedScrambleIsNotIdentityForNonzeroSeeds) {
  for (u32 seed : kSeeds) {
    if (seed == 0) continue;
    int moved = 0;
    for (u32 x = 0; x < 1024; ++x) moved += nested_uniform_scramble(x * 0x00400001u, seed) != x * 0x00400001u;
    EXPECT_GT(moved, 0) << seed;
  }
}

// For every seed and m = 0 .. 12, the first 2^m points of owen_sobol_2d form a (0,m,2)-net.
TEST(Sobol, OwenSobol2dPrefixIsZeroMTwoNet) {
  for (u32 seed : kSeeds) {
    for (int m = 0; m <= 12; ++m) {
      std::vector<std::pair<u32, u32>> pts;
      for (u32 i = 0; i < (1u << m); ++i) pts.push_back(owen_sobol_2d(i, seed));
      expect_net(pts, m);
    }
  }
}

// Unscrambled dims 0 and 1 are a (0,2)-sequence: every aligned block [k 2^m, (k+1) 2^m) is a
// (0,m,2)-net, including the last block below 2^32.
TEST(Sobol, UnscrambledAlignedBlocksAreZeroMTwoNets) {
  for (int m = 0; m <= 12; ++m) {
    const u64 last = (u64{1} << (32 - m)) - 1;
    for (u64 k : {u64{0}, u64{1}, u64{3}, u64{1000}, last}) {
      std::vector<std::pair<u32, u32>> pts;
      for (u64 i = k << m; i < (k + 1) << m; ++i) pts.push_back({sobol32(u32(i), 0), sobol32(u32(i), 1)});
      expect_net(pts, m);
    }
  }
}

// The first 2^m points of owen_sobol_1d lie one per interval [k 2^-m, (k+1) 2^-m), m = 0 .. 16.
TEST(Sobol, OwenSobol1dPrefixIsStratified) {
  for (u32 seed : kSeeds) {
    for (int m = 0; m <= 16; ++m) {
      std::vector<bool> seen(size_t{1} << m, false);
      for (u32 i = 0; i < (1u << m); ++i) {
        const u32 cell = top_bits(owen_sobol_1d(i, seed), m);
        ASSERT_FALSE(seen[cell]) << "seed=" << seed << " m=" << m << " i=" << i;
        seen[cell] = true;
      }
    }
  }
}

// Different seeds give uncorrelated streams: over 4096 points the sample correlation of
// owen_sobol_1d(i, s1) and owen_sobol_1d(i, s2) is small (independent uniforms: sd 1/64).
TEST(Sobol, DifferentSeedsDecorrelate) {
  const std::pair<u32, u32> pairs[] = {{0u, 1u}, {1u, 2u}, {12345u, 12346u}, {0xdeadbeefu, 0xcafef00du}};
  for (auto [s1, s2] : pairs) {
    const int n = 4096;
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    for (u32 i = 0; i < u32(n); ++i) {
      const double x = to_unit(owen_sobol_1d(i, s1)), y = to_unit(owen_sobol_1d(i, s2));
      sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
    }
    const double cov = sxy / n - (sx / n) * (sy / n);
    const double r = cov / std::sqrt((sxx / n - (sx / n) * (sx / n)) * (syy / n - (sy / n) * (sy / n)));
    EXPECT_LT(std::abs(r), 0.05) << s1 << " vs " << s2;
  }
}

// Mean of the first N = 2^16 points. Point k of the stratified set is k/N + u_k with u_k in
// [0, 1/N - 2^-32] (a 32-bit value inside its stratum), so the mean lies in
// [(N-1)/(2N), (N-1)/(2N) + 1/N - 2^-32] = [1/2 - 2^-17, 1/2 + 2^-17 - 2^-32], for any seed.
// In integer units (sum of the 32-bit values, exact in 64 bits): [2^47 - 2^31, 2^47 + 2^31 - 2^16].
TEST(Sobol, OwenSobol1dMeanIsWithinStratificationBound) {
  for (u32 seed : kSeeds) {
    u64 sum = 0;
    for (u32 i = 0; i < (1u << 16); ++i) sum += owen_sobol_1d(i, seed);
    EXPECT_GE(sum, (u64{1} << 47) - (u64{1} << 31)) << seed;
    EXPECT_LE(sum, (u64{1} << 47) + (u64{1} << 31) - (u64{1} << 16)) << seed;
    EXPECT_NEAR(double(sum) * 0x1p-48, 0.5, 1e-4) << seed;
  }
  // The bound is attained: unscrambled van der Corput has u_k = 0, mean exactly 1/2 - 2^-17.
  u64 sum = 0;
  for (u32 i = 0; i < (1u << 16); ++i) sum += sobol32(i, 0);
  EXPECT_EQ(sum, (u64{1} << 47) - (u64{1} << 31));
}

// Burley's construction: the index is shuffled by seed, then each Sobol dimension d is scrambled
// by its own seed hash_combine32(seed, d); the 1D sampler is the 2D sampler's first coordinate.
TEST(Sobol, OwenSobolIsShuffleThenPerDimensionScramble) {
  for (u32 seed : kSeeds) {
    for (u32 i = 0; i < 4096; ++i) {
      const u32 j = nested_uniform_scramble(i, seed);
      const auto [x, y] = owen_sobol_2d(i, seed);
      ASSERT_EQ(x, nested_uniform_scramble(sobol32(j, 0), hash_combine32(seed, 0))) << seed << " " << i;
      ASSERT_EQ(y, nested_uniform_scramble(sobol32(j, 1), hash_combine32(seed, 1))) << seed << " " << i;
      ASSERT_EQ(x, owen_sobol_1d(i, seed)) << seed << " " << i;
    }
  }
}

// hash_combine32 is a good mix (avalanche): flipping any one of the 64 input bits (seed or v)
// flips each of the 32 output bits with probability close to 1/2 (n = 4000 trials: sd 0.008 per
// cell, 2048 cells, bound 0.05 about 6 sd).
TEST(Sobol, HashCombineAvalanches) {
  std::mt19937 rng(5);
  const int n = 4000;
  std::vector<int> flips(64 * 32, 0);
  for (int t = 0; t < n; ++t) {
    const u32 seed = u32(rng()), v = u32(rng());
    const u32 h = hash_combine32(seed, v);
    for (int b = 0; b < 64; ++b) {
      const u32 d = h ^ (b < 32 ? hash_combine32(seed ^ (1u << b), v) : hash_combine32(seed, v ^ (1u << (b - 32))));
      for (int o = 0; o < 32; ++o) flips[b * 32 + o] += (d >> o) & 1u;
    }
  }
  for (int c = 0; c < 64 * 32; ++c)
    ASSERT_NEAR(flips[c] / double(n), 0.5, 0.05) << "in " << c / 32 << " out " << c % 32;
}

// to_unit is x 2^-32: 0 maps to 0 and the largest value to 1 - 2^-32 < 1.
TEST(Sobol, ToUnitIsInHalfOpenUnitInterval) {
  EXPECT_EQ(to_unit(0u), 0.0);
  EXPECT_EQ(to_unit(0xffffffffu), 1.0 - 0x1p-32);
  EXPECT_LT(to_unit(0xffffffffu), 1.0);
}

}  // namespace
}  // namespace tof::render
