# tof::solvers_bench: the `tof bench solvers` experiments (docs/results.md).
# Needs only tof::solvers and TBB (so it builds with TOF_SOLVERS_ONLY too); the CLI
# (tools/app/bench_commands.cpp) calls run_solvers_bench().
find_package(TBB REQUIRED)
add_library(tof_solvers_bench
  solvers_bench.cpp
  bench_util.cpp
  speed_accuracy.cpp
  mse_snr.cpp
  stability.cpp
  unwrap_rate.cpp
)
add_library(tof::solvers_bench ALIAS tof_solvers_bench)
target_include_directories(tof_solvers_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tof_solvers_bench PUBLIC tof::solvers PRIVATE TBB::tbb tof_warnings)

# Standalone micro-benchmark of the matrix pencil pipeline (not a test).
add_executable(solvers_micro_bench micro_mpencil.cpp)
target_link_libraries(solvers_micro_bench PRIVATE tof::solvers_bench tof::solvers tof_warnings)
