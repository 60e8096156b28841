# tof::camera: the camera model above the simulator and the solvers. The rig (one type: what a
# camera is and the render settings it fixes), the capture (scene + rig -> render, sensor frames,
# N-bucket estimate, unwrapped range) and the measurement builder (-> tof::Measurement with its
# noise sigma). No files: tools/io reads and writes what it makes.
add_library(tof_camera
  rig.cpp
  memory.cpp
  frames.cpp
  measurement.cpp
  capture.cpp
)
add_library(tof::camera ALIAS tof_camera)
target_include_directories(tof_camera PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tof_camera
  PUBLIC tof::scene tof::render tof::sensor tof::solvers tof::json tof::conventions
  PRIVATE $<BUILD_INTERFACE:tof_warnings>)
set_target_properties(tof_camera PROPERTIES EXPORT_NAME camera)
