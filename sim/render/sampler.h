// Module-internal: the sampler of the path tracer. It owns the allocation of sample dimensions:
// every random number a path consumes is named by a block (its purpose), a slot (which bounce,
// vertex or medium event) and an offset inside the slot, and the sampler maps that name to one
// dimension of the counter-based stream (rng.h). The interface follows pbrt-v4's Sampler
// (StartPixelSample, GetPixel2D, Get1D, Get2D) so that a low-discrepancy sampler can replace
// this one without touching the integrator: it only has to map the same names to its own
// dimensions.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "sim/render/render.h"
#include "sim/render/rng.h"
#include "sim/render/sobol.h"

namespace tof::render {

// Purpose of a block of sample dimensions.
enum class DimBlock : int {
  Film = 0,                 // the film position inside the pixel (one slot)
  Bounce = 1,               // per non-delta scattering event k = 1, 2, .. (slot k - 1)
  Delta = 2,                // per surface vertex: delta / rough-dielectric choices
  Medium = 3,               // per medium scattering event
  Fluorescence = 4,         // per surface vertex: fluorescent lobe choice and delay
  DiffuseTransmission = 5,  // per surface vertex: reflect / transmit the diffuse lobe
};
inline constexpr int kNumDimBlocks = 6;

// Offsets inside a slot of each block.
namespace dims {
// Film: the jitter of the film point in x and y.
inline constexpr unsigned kFilmX = 0, kFilmY = 1;
// Bounce: BSDF lobe choice, the two direction uniforms, Russian roulette.
inline constexpr unsigned kLobe = 0, kDir1 = 1, kDir2 = 2, kRoulette = 3;
// Delta: take the delta (or rough dielectric) part, then reflect or transmit.
inline constexpr unsigned kDeltaChoice = 0, kReflect = 1;
// Medium: free-flight distance, the two phase-function uniforms, Russian roulette.
inline constexpr unsigned kDistance = 0, kPhase1 = 1, kPhase2 = 2, kMediumRoulette = 3;
// Fluorescence: take the fluorescent lobe, its exponential delay.
inline constexpr unsigned kFluorChoice = 0, kDelay = 1;
// DiffuseTransmission: take the transmitted lobe.
inline constexpr unsigned kTransmitChoice = 0;
}  // namespace dims

// Where a block's dimensions lie in the stream: slot s, offset o -> base + stride s + o. The
// bases are those of the renderer's first release (every output depends on them), far apart so
// that blocks do not meet for the paths the renderer traces: `slots` is each block's capacity
// (the Bounce block holds 262143 bounces, the Delta block 1.5 million vertices ...). A path
// beyond a capacity (max_bounces > 262143, which validate() allows) would share dimensions with
// the next block, correlating its numbers, exactly as the former hand-placed offsets did.
struct DimBlockLayout {
  std::uint64_t base = 0;
  std::uint64_t stride = 0;
  std::uint64_t slots = 0;  // slots before the next block's base
};
inline constexpr DimBlockLayout kDimLayout[kNumDimBlocks] = {
    {0, 2, 1},                                           // Film: dims 0, 1
    {2, 4, ((1ull << 20) - 2) / 4},                      // Bounce: 2 + 4 (k - 1) + offset
    {1ull << 20, 2, ((1ull << 22) - (1ull << 20)) / 2},  // Delta
    {1ull << 22, 4, ((1ull << 24) - (1ull << 22)) / 4},  // Medium
    {1ull << 24, 2, ((1ull << 25) - (1ull << 24)) / 2},  // Fluorescence
    {1ull << 25, 1, ~0ull - (1ull << 25)},               // DiffuseTransmission (last)
};

// The stream dimension of (block, slot, offset); offset < the block's stride.
constexpr std::uint64_t sample_dimension(DimBlock block, std::uint64_t slot, unsigned offset) {
  const DimBlockLayout& l = kDimLayout[static_cast<int>(block)];
  return l.base + l.stride * slot + offset;
}

// True when (block, offset) is the first of a 2D pair: the film point, a bounce's BSDF
// direction, a medium event's phase direction; its partner is offset + 1.
constexpr bool pair_first(DimBlock block, unsigned offset) {
  return (block == DimBlock::Film && offset == dims::kFilmX) || (block == DimBlock::Bounce && offset == dims::kDir1) ||
         (block == DimBlock::Medium && offset == dims::kPhase1);
}
constexpr bool pair_second(DimBlock block, unsigned offset) { return offset > 0 && pair_first(block, offset - 1); }

// Uniform numbers in [0, 1) for one (pixel, sample index) at a time, from the sampler `kind`
// names (render.h, RenderSampler). Sobol: the film, the BSDF direction and the phase-function
// direction of each slot are 2D pairs (Burley 2020, sobol.h; docs/rendering.md, "Sampler"), every
// other number a 1D point; the first 2^m samples of a pixel form a (0,m,2)-net in every pair and
// are stratified in every 1D dimension, pairs and dimensions decorrelated by their own index
// shuffle and scramble seeds hashed from (seed, pixel, dimension). Independent: the uniforms of
// rng.h. Every value is a pure function of (kind, seed, pixel, index, block, slot, offset): the
// order in which a path asks for its numbers does not matter, and results do not depend on the
// thread schedule.
class Sampler {
 public:
  explicit Sampler(std::uint64_t seed, RenderSampler kind = RenderSampler::Independent)
      : seed_(seed), kind_(kind), stream_(seed, 0, 0) {}
  // Selects the stream of sample `index` of pixel `pixel` (row-major pixel index); only the
  // state the kind reads is computed (this runs once per camera sample).
  void start_pixel_sample(std::uint64_t pixel, std::uint64_t index) {
    if (kind_ == RenderSampler::Independent) {
      stream_ = SampleStream(seed_, pixel, index);
      return;
    }
    if (pixel != pixel_) {
      pixel_ = pixel;
      pixel_key_ = mix64(mix64(seed_ ^ 0x5851f42d4c957f2dULL) ^ pixel);
    }
    index_ = static_cast<std::uint32_t>(index);
  }
  // The film jitter in [0, 1)^2 of the current sample.
  glm::dvec2 get_pixel_2d() const { return get_2d(DimBlock::Film, 0, dims::kFilmX); }
  double get_1d(DimBlock block, std::uint64_t slot, unsigned offset) const {
    const std::uint64_t d = sample_dimension(block, slot, offset);
    if (kind_ == RenderSampler::Independent) return stream_.get(d);
    if (pair_second(block, offset)) return to_unit(sobol_2d(d - 1).second);
    if (pair_first(block, offset)) return to_unit(sobol_2d(d).first);
    const std::uint64_t h = dim_hash(d);
    return to_unit(owen_sobol_1d(index_, static_cast<std::uint32_t>(h), static_cast<std::uint32_t>(h >> 32)));
  }
  // Offsets `offset` and `offset + 1` of the slot (one pair's point when they form a pair).
  glm::dvec2 get_2d(DimBlock block, std::uint64_t slot, unsigned offset) const {
    if (kind_ == RenderSampler::Sobol && pair_first(block, offset)) {
      const auto p = sobol_2d(sample_dimension(block, slot, offset));
      return {to_unit(p.first), to_unit(p.second)};
    }
    return {get_1d(block, slot, offset), get_1d(block, slot, offset + 1)};
  }

 private:
  // 64 hashed bits of dimension d of the current pixel: the shuffle seed (low half) and the
  // scramble seed (high half) of its Owen-scrambled Sobol points.
  std::uint64_t dim_hash(std::uint64_t d) const { return mix64(pixel_key_ + (d + 1) * kGolden64); }
  // The pair whose first dimension is d; the second coordinate's scramble seed is a further
  // hash of the same bits.
  std::pair<std::uint32_t, std::uint32_t> sobol_2d(std::uint64_t d) const {
    const std::uint64_t h = dim_hash(d);
    const std::uint32_t seed_y = static_cast<std::uint32_t>((h ^ (h >> 31)) * 0x94D049BB133111EBULL >> 32);
    return owen_sobol_2d(index_, static_cast<std::uint32_t>(h), static_cast<std::uint32_t>(h >> 32), seed_y);
  }
  std::uint64_t seed_;
  RenderSampler kind_;
  SampleStream stream_;
  std::uint64_t pixel_ = ~0ull, pixel_key_ = 0;
  std::uint32_t index_ = 0;
};

// The uniforms of one surface vertex: bounce k (1-based, non-delta scattering events) and
// surface vertex v (0-based, every surface hit of the path). What the BSDF lobes draw.
class VertexSampler {
 public:
  VertexSampler(const Sampler& s, int bounce, int vertex)
      : s_(s), bounce_(static_cast<std::uint64_t>(bounce - 1)), vertex_(static_cast<std::uint64_t>(vertex)) {}
  double bounce(unsigned offset) const { return s_.get_1d(DimBlock::Bounce, bounce_, offset); }
  // Offsets `offset`, `offset + 1` of the bounce slot (the BSDF direction pair for kDir1).
  glm::dvec2 bounce_2d(unsigned offset) const { return s_.get_2d(DimBlock::Bounce, bounce_, offset); }
  double vertex(DimBlock block, unsigned offset) const { return s_.get_1d(block, vertex_, offset); }

 private:
  const Sampler& s_;
  std::uint64_t bounce_, vertex_;
};

}  // namespace tof::render
