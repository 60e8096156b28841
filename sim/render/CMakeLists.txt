# tof::render: the Embree transient path tracer. Embree is private to embree_scene.cpp.
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(tof_render
  embree_scene.cpp
  bsdf.cpp
  rough_dielectric.cpp
  lobes.cpp
  surface_bsdf.cpp
  surface.cpp
  fluorescence.cpp
  integrator.cpp
  ground_truth.cpp
  render.cpp
  render_setup.cpp
  noise_target.cpp
  path_classes.cpp
  medium.cpp
  settings_json.cpp
  bench.cpp
)
add_library(tof::render ALIAS tof_render)
target_include_directories(tof_render PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tof_render
  PUBLIC tof::scene tof::conventions tof::json
  PRIVATE embree TBB::tbb $<BUILD_INTERFACE:tof_warnings>)
set_target_properties(tof_render PROPERTIES EXPORT_NAME render)
