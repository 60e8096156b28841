// Module-internal: rendering against an already built EmbreeScene (used by bench.cpp so
// that the render and the pure Embree loop query the same BVH), and small helpers shared by
// the render sources. Not part of the public API.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "sim/render/embree_scene.h"
#include "sim/render/render.h"

namespace tof::render {

// As render(), with `embree` built from `scene`.
RenderResult render_with(const scene::Scene& scene, const EmbreeScene& embree, const scene::Camera& camera,
                         const scene::Emitter& emitter, const RenderSettings& settings, const ProgressFn& progress);

// One contribution seen by the transient-axis pilot: histogram path length (m) and weight.
struct PathSample {
  double L = 0;
  double w = 0;
  bool operator<(const PathSample& o) const { return L < o.L || (L == o.L && w < o.w); }
};

// Fraction of the pilot's energy the default axis must hold (docs/rendering.md).
inline constexpr double kPilotEnergyFraction = 0.9999;

// The default histogram axis refined by a pilot (docs/rendering.md, "Time histogram"): starts
// at `geometric.start_m`, ends at the path length below which `fraction` of the pilot's weight
// lies, plus 5 % of the span and two base bins of margin, never beyond the geometric end; bins
// of c x 10 ps widened so that at most kMaxDefaultBins cover the span. `geometric` unchanged
// when the pilot saw no light. The result depends only on the multiset of samples.
TransientAxis pilot_transient_axis(const TransientAxis& geometric, std::vector<PathSample> samples,
                                   double fraction = kPilotEnergyFraction);

[[noreturn]] inline void bad(const std::string& msg) { throw std::invalid_argument("render settings: " + msg); }

// Shortest exact text of a number (%.17g for floating point).
template <class T>
std::string str(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", static_cast<double>(v));
    return buf;
  } else {
    return std::to_string(v);
  }
}

}  // namespace tof::render
