// The one batch driver over pixels: body(begin, end) on blocks of [0, n) with TBB. Every caller's
// pixel result depends only on that pixel's data and is written to its own slot (no reductions),
// so the output is bit-identical for any thread count and any partition. `grain` is a speed knob
// only (the least pixels per task: small for expensive fits). threads > 0 runs in an arena of that
// many workers; 0 uses the caller's (tbb::global_control) limit.
#pragma once

#include <cstddef>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace tof::solvers::detail {

template <class Body>
void for_each_pixel_block(std::size_t n, std::size_t grain, const Body& body, int threads = 0) {
  const auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                      [&](const tbb::blocked_range<std::size_t>& br) { body(br.begin(), br.end()); });
  };
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(run);
  } else {
    run();
  }
}

}  // namespace tof::solvers::detail
