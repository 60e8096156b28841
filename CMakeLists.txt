# ToF imaging simulator and inverse solvers.
# Modules (one target each, dependencies point one way):
#   tof::conventions  header-only constants shared by simulator and solvers
#   tof::solvers      Eigen + TBB only; never sees Embree, glTF or files
#   tof::scene        glTF -> plain scene description (tinygltf, GLM)
#   tof::render       Embree path tracer (Embree behind render/embree_scene.{h,cpp})
#   tof::sensor       lock-in correlation of rendered phasors
#   tof::camera       rig, capture (render -> frames -> N-bucket, unwrapped range) and the
#                     Measurement it makes; above sim and solvers, which never include each other
#   tof::io           npy / json / exr writers with atomic renames
#   tof::jobs         what a command does (render, solve, eval, calibrate, dataset): tools/app
#   tof::solvers_bench, tof::scenes_bench   the benchmarks, all in bench/
#   tof::app, tof     the command wiring (one file per sub-command) and the thin main
cmake_minimum_required(VERSION 3.20)
project(tof LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TOF_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TOF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TOF_FUZZ "Build the libFuzzer targets under fuzz/ (clang; docs/fuzzing.md)" OFF)
option(TOF_SOLVERS_ONLY "Build only the solvers library and its tests (no Embree/glTF/OIIO)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
include(GNUInstallDirs)

# Warnings for every project target.
add_library(tof_warnings INTERFACE)
target_compile_options(tof_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
if(TOF_SANITIZE)
  target_compile_options(tof_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(tof_warnings INTERFACE -fsanitize=address,undefined)
endif()

# Fuzzing: every project source gets coverage instrumentation and sanitizers; the fuzz mains
# link libFuzzer (fuzz/CMakeLists.txt).
if(TOF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TOF_FUZZ needs clang (CC=clang CXX=clang++), got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# The commit is recorded in every meta.json: a header regenerated at every build
# (cmake/write_version.cmake), which the tof_version target produces.
set(TOF_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/tof_version.h)
add_custom_target(tof_version
  BYPRODUCTS ${TOF_VERSION_HEADER}
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${TOF_VERSION_HEADER} -P ${CMAKE_SOURCE_DIR}/cmake/write_version.cmake
  COMMENT "Recording the git commit"
  VERBATIM)

add_subdirectory(common)
add_subdirectory(solvers)
if(NOT TOF_SOLVERS_ONLY)
  add_subdirectory(sim)
  add_subdirectory(camera)
  add_subdirectory(tools)
  if(NOT TOF_SANITIZE)
    add_subdirectory(python)
  endif()
endif()
add_subdirectory(bench)

if(TOF_FUZZ)
  add_subdirectory(fuzz)
endif()

# Installation (docs/install.md): the libraries and their headers as the exported CMake package
# `tof` (find_package(tof) -> tof::solvers, tof::conventions, tof::sim, tof::camera ...), the
# `tof` command and the Python module.
install(TARGETS tof_conventions tof_solvers EXPORT tofTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY common/include/ solvers/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The simulator and the camera (tof::sim = scene + render + sensor, tof::camera, tof::json): their
# public headers keep their source paths under the same include root (sim/render/render.h ...);
# module-internal headers (the integrator, Embree's file pair, the glTF parser's) stay behind.
set(TOF_WITH_SIM OFF)
if(NOT TOF_SOLVERS_ONLY)
  set(TOF_WITH_SIM ON)
  install(TARGETS tof_json tof_scene tof_render tof_sensor tof_sim tof_camera EXPORT tofTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES sim/scene/scene.h sim/scene/gltf_loader.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sim/scene)
  install(FILES sim/render/render.h sim/render/settings_json.h sim/render/noise_target.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sim/render)
  install(DIRECTORY sim/sensor/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sim/sensor FILES_MATCHING PATTERN "*.h")
  install(DIRECTORY camera/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/camera FILES_MATCHING PATTERN "*.h")
endif()
set(TOF_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/tof)
install(EXPORT tofTargets NAMESPACE tof:: DESTINATION ${TOF_CMAKE_DIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/tofConfig.cmake.in ${CMAKE_BINARY_DIR}/tofConfig.cmake
                              INSTALL_DESTINATION ${TOF_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/tofConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/tofConfig.cmake ${CMAKE_BINARY_DIR}/tofConfigVersion.cmake DESTINATION ${TOF_CMAKE_DIR})

if(TOF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
