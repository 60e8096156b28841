# Tools: file formats (io), the application layer behind the CLI (app) and the thin `tof` main.
add_subdirectory(io)
add_subdirectory(video)

find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)

add_library(tof_app
  app/bench_commands.cpp
  app/bench_scenes.cpp
  app/calibrate_command.cpp
  app/calibrate_job.cpp
  app/cli_options.cpp
  app/commands.cpp
  app/dataset.cpp
  app/dataset_command.cpp
  app/eval.cpp
  app/eval_command.cpp
  app/eval_solve.cpp
  app/progress.cpp
  app/render_command.cpp
  app/render_job.cpp
  app/solve_command.cpp
  app/solve_job.cpp
  app/units.cpp
  app/video_commands.cpp
  app/version.cpp
)
add_library(tof::app ALIAS tof_app)
target_include_directories(tof_app PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(tof_app PRIVATE TOF_GIT_COMMIT="${TOF_GIT_COMMIT}")
target_link_libraries(tof_app
  PUBLIC tof::camera tof::render tof::sensor tof::solvers tof::json
  PRIVATE tof::scene tof::io tof::video tof::conventions CLI11::CLI11 fmt::fmt TBB::tbb tof_warnings)

# `tof bench solvers` when the solvers benchmark library is part of the build (solvers/bench).
if(TARGET tof::solvers_bench)
  target_link_libraries(tof_app PRIVATE tof::solvers_bench)
  target_compile_definitions(tof_app PRIVATE TOF_HAVE_SOLVERS_BENCH=1)
endif()

add_executable(tof tof/main.cpp)
target_link_libraries(tof PRIVATE tof::app CLI11::CLI11 fmt::fmt tof_warnings)
