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

#include "sim/render/rng.h"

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

// Independent uniform numbers in [0, 1) for one (pixel, sample index) at a time. Every value is
// a pure function of (seed, pixel, index, block, slot, offset): the order in which a path asks
// for its numbers does not matter, and results do not depend on the thread schedule.
class Sampler {
 public:
  explicit Sampler(std::uint64_t seed) : seed_(seed), stream_(seed, 0, 0) {}
  // Selects the stream of sample `index` of pixel `pixel` (row-major pixel index).
  void start_pixel_sample(std::uint64_t pixel, std::uint64_t index) { stream_ = SampleStream(seed_, pixel, index); }
  // The film jitter in [0, 1)^2 of the current sample.
  glm::dvec2 get_pixel_2d() const {
    return {get_1d(DimBlock::Film, 0, dims::kFilmX), get_1d(DimBlock::Film, 0, dims::kFilmY)};
  }
  double get_1d(DimBlock block, std::uint64_t slot, unsigned offset) const {
    return stream_.get(sample_dimension(block, slot, offset));
  }
  // Offsets `offset` and `offset + 1` of the slot.
  glm::dvec2 get_2d(DimBlock block, std::uint64_t slot, unsigned offset) const {
    return {get_1d(block, slot, offset), get_1d(block, slot, offset + 1)};
  }

 private:
  std::uint64_t seed_;
  SampleStream stream_;
};

// The uniforms of one surface vertex: bounce k (1-based, non-delta scattering events) and
// surface vertex v (0-based, every surface hit of the path). What the BSDF lobes draw.
class VertexSampler {
 public:
  VertexSampler(const Sampler& s, int bounce, int vertex)
      : s_(s), bounce_(static_cast<std::uint64_t>(bounce - 1)), vertex_(static_cast<std::uint64_t>(vertex)) {}
  double bounce(unsigned offset) const { return s_.get_1d(DimBlock::Bounce, bounce_, offset); }
  double vertex(DimBlock block, unsigned offset) const { return s_.get_1d(block, vertex_, offset); }

 private:
  const Sampler& s_;
  std::uint64_t bounce_, vertex_;
};

}  // namespace tof::render
