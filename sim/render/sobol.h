// Low-discrepancy sampler core: the first two Sobol dimensions (a (0,2)-sequence in base 2) with
// hash-based Owen scrambling and index shuffling, after Brent Burley, "Practical Hash-based Owen
// Scrambling", Journal of Computer Graphics Techniques 9(4), 2020. Every function is a pure
// constexpr function of its arguments on 32-bit fixed-point values (x represents x * 2^-32).
//
// The property the renderer relies on: for ANY seed,
//  - the first 2^m indices (0 .. 2^m - 1) of owen_sobol_2d form a (0,m,2)-net in base 2: every
//    elementary interval [i 2^-a, (i+1) 2^-a) x [j 2^-b, (j+1) 2^-b) with a + b = m holds exactly
//    one point. Reason: the index scramble is a nested (Owen) permutation of the index bits with
//    output bit j depending only on input bits j and above, so it maps {0 .. 2^m - 1} onto an
//    aligned block {c 2^m .. c 2^m + 2^m - 1} of Sobol indices; every aligned block of 2^m points of
//    a (0,2)-sequence is a (0,m,2)-net, and Owen scrambling each coordinate preserves nets.
//  - the first 2^m indices of owen_sobol_1d put exactly one point in each interval
//    [k 2^-m, (k+1) 2^-m) (the same argument in one dimension).
#pragma once

#include <cstdint>
#include <utility>

namespace tof::render {

// Reverses the order of the 32 bits of x (bit 0 <-> bit 31, ...), by swapping ever larger blocks.
// An involution: reverse_bits32(reverse_bits32(x)) == x.
constexpr std::uint32_t reverse_bits32(std::uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
  x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
  return (x >> 16) | (x << 16);
}

// A seeded bijection of 32-bit integers in which output bit j depends only on input bits 0 .. j
// (the low bits), i.e. a nested uniform (Owen) scramble of the bit-reversed value: the hash-based
// permutation of Laine and Karras as used in Burley, "Practical Hash-based Owen Scrambling".
// Every step keeps that property and is invertible: adding the seed (carries only move upwards),
// multiplying by an odd number, and x ^= x * (even number) (x * even is x * (even/2) shifted up by
// one bit, so bit j of it reads only bits below j). Constants: Nathan Vegdahl's improved
// Laine-Karras hash ("Building a Better LK Hash", 2021), the widely cited follow-up to Burley's
// paper, also used by pbrt-v4 and Cycles; its author measured it to mix better than the constants
// in Burley's paper (0x6c50b47c, 0xb82f1e52, 0xc7afe638, 0x8d22f6e6).
constexpr std::uint32_t laine_karras_permutation(std::uint32_t x, std::uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}

// An Owen scramble in base 2 of the fixed-point value x (bit 31 is the first binary digit): a seeded
// bijection in which output bit j depends only on input bits j .. 31, so values sharing their first
// k digits give outputs sharing their first k digits (not necessarily the same ones), and a full
// block of 2^k prefixes maps onto all 2^k prefixes. Burley, "Practical Hash-based Owen Scrambling":
// reverse, Laine-Karras, reverse.
constexpr std::uint32_t nested_uniform_scramble(std::uint32_t x, std::uint32_t seed) {
  return reverse_bits32(laine_karras_permutation(reverse_bits32(x), seed));
}

// Sample `index` of Sobol dimension `dim` as a 32-bit fixed-point value. dim must be 0 or 1 (any
// other value is outside the contract and gives dimension 1).
//  - dim 0: the van der Corput sequence in base 2, the bit reversal of index (0, 1/2, 1/4, 3/4, ..).
//  - dim 1: primitive polynomial x + 1, direction numbers v_1 = 2^31, v_k = v_{k-1} ^ (v_{k-1} >> 1).
//    Its generator matrix is Pascal's triangle mod 2: binary digit r of the value (r = 0 is the
//    2^-1 digit) is the XOR of the index bits c with binomial(c, r) odd, i.e. (Lucas) with r a
//    bit-subset of c. That XOR over supersets is computed for all r at once by five shift-xor steps
//    (a GF(2) superset-sum transform) and then reversed into digit order: branch-free, no table.
// Dims 0 and 1 together are a (0,2)-sequence in base 2 (I. M. Sobol', 1967).
constexpr std::uint32_t sobol32(std::uint32_t index, int dim) {
  if (dim == 0) return reverse_bits32(index);
  std::uint32_t a = index;  // bit c of a becomes XOR of index bits c' that are supersets of c
  a ^= (a >> 1) & 0x55555555u;
  a ^= (a >> 2) & 0x33333333u;
  a ^= (a >> 4) & 0x0F0F0F0Fu;
  a ^= (a >> 8) & 0x00FF00FFu;
  a ^= (a >> 16) & 0x0000FFFFu;
  return reverse_bits32(a);
}

// Mixes the integer v into seed (boost-style combine around the 32-bit finalizer fmix32 of Austin
// Appleby's MurmurHash3); every input bit affects every output bit. Used to derive independent
// per-dimension scramble seeds from one seed.
constexpr std::uint32_t hash_combine32(std::uint32_t seed, std::uint32_t v) {
  auto fmix32 = [](std::uint32_t h) {
    h ^= h >> 16;
    h *= 0x85ebca6bu;
    h ^= h >> 13;
    h *= 0xc2b2ae35u;
    h ^= h >> 16;
    return h;
  };
  return fmix32(seed ^ (fmix32(v) + 0x9e3779b9u + (seed << 6) + (seed >> 2)));
}

// One-dimensional shuffled, Owen-scrambled Sobol sample `index` (Burley, "Practical Hash-based
// Owen Scrambling"): the index is Owen-scrambled by `shuffle_seed` (a shuffle that keeps every
// aligned block of 2^m indices a block), then the van der Corput value is Owen-scrambled by
// `scramble_seed`. The first 2^m indices hold one point per interval of width 2^-m, whatever
// the seeds. (nested_uniform_scramble of a bit-reversed value is reverse(LK(value)).)
constexpr std::uint32_t owen_sobol_1d(std::uint32_t index, std::uint32_t shuffle_seed, std::uint32_t scramble_seed) {
  return reverse_bits32(laine_karras_permutation(nested_uniform_scramble(index, shuffle_seed), scramble_seed));
}
// The same with the seeds hashed from one: shuffle by seed, scramble by hash_combine32(seed, 0).
constexpr std::uint32_t owen_sobol_1d(std::uint32_t index, std::uint32_t seed) {
  return owen_sobol_1d(index, seed, hash_combine32(seed, 0));
}

// Two-dimensional shuffled, Owen-scrambled Sobol sample `index` (Burley, "Practical Hash-based
// Owen Scrambling"): the index is Owen-scrambled by `shuffle_seed`, then Sobol dims 0 and 1 are
// Owen-scrambled by `seed_x` and `seed_y`. The first 2^m indices form a (0,m,2)-net in base 2
// for all seeds.
constexpr std::pair<std::uint32_t, std::uint32_t> owen_sobol_2d(std::uint32_t index, std::uint32_t shuffle_seed,
                                                                std::uint32_t seed_x, std::uint32_t seed_y) {
  const std::uint32_t shuffled = nested_uniform_scramble(index, shuffle_seed);
  return {reverse_bits32(laine_karras_permutation(shuffled, seed_x)),
          nested_uniform_scramble(sobol32(shuffled, 1), seed_y)};
}
// The same with the seeds hashed from one: shuffle by seed, dims scrambled by
// hash_combine32(seed, 0) and hash_combine32(seed, 1).
constexpr std::pair<std::uint32_t, std::uint32_t> owen_sobol_2d(std::uint32_t index, std::uint32_t seed) {
  return owen_sobol_2d(index, seed, hash_combine32(seed, 0), hash_combine32(seed, 1));
}

// The fixed-point value x as a double x * 2^-32, exact, in [0, 1) and never 1 (the largest is
// 1 - 2^-32).
constexpr double to_unit(std::uint32_t x) { return static_cast<double>(x) * 0x1p-32; }

}  // namespace tof::render
