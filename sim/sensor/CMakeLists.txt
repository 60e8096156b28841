# tof::sensor: modulation codes, lock-in / coded / impulse measurements, radiometry and noise.
# Works on plain arrays (the render result's layout documented in sim/render/render.h); no
# Embree, no glTF.
add_library(tof_sensor
  lockin.cpp
  codes.cpp
  measure.cpp
  impulse.cpp
  noise.cpp
  sensor_rig.cpp
  sensor_json.cpp
)
add_library(tof::sensor ALIAS tof_sensor)
target_include_directories(tof_sensor PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tof_sensor PUBLIC tof::conventions tof::json PRIVATE $<BUILD_INTERFACE:tof_warnings>)
set_target_properties(tof_sensor PROPERTIES EXPORT_NAME sensor)
