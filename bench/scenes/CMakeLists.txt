# tof::scenes_bench: the end-to-end scoreboard behind `tof bench scenes` (docs/results.md), on
# the same jobs as `tof render`, `tof solve` and `tof eval`.
find_package(fmt REQUIRED)
add_library(tof_scenes_bench scenes_bench.cpp)
add_library(tof::scenes_bench ALIAS tof_scenes_bench)
target_include_directories(tof_scenes_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tof_scenes_bench PUBLIC tof::jobs PRIVATE tof::io fmt::fmt tof_warnings)
