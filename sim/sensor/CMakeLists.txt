# tof::sensor: lock-in correlation of rendered phasors. Knows the render result's layout
# only through plain arrays; no Embree, no glTF.
add_library(tof_sensor
  lockin.cpp
)
add_library(tof::sensor ALIAS tof_sensor)
target_include_directories(tof_sensor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tof_sensor PRIVATE tof_warnings)
