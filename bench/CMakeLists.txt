# Benchmarks, all in one place (docs/results.md). A benchmark measures speed against a baseline
# run in the same process and prints ratios; correctness is the tests' job.
#   solvers/  tof::solvers_bench  `tof bench solvers`: synthetic pixels, every method against the CRB
#   scenes/   tof::scenes_bench   `tof bench scenes`: the seed scenes rendered, solved and scored
# `tof bench render` times the path tracer against a pure Embree loop on the same BVH; that loop
# lives in sim/render/bench.{h,cpp} because Embree stays private to the render module.
add_subdirectory(solvers)
if(NOT TOF_SOLVERS_ONLY)
  add_subdirectory(scenes)
endif()
