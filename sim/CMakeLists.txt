add_subdirectory(scene)
add_subdirectory(render)
add_subdirectory(sensor)

# tof::sim: the simulator as one target (scene description, renderer, sensor), for projects that
# use the installed package (docs/install.md).
add_library(tof_sim INTERFACE)
add_library(tof::sim ALIAS tof_sim)
target_link_libraries(tof_sim INTERFACE tof_scene tof_render tof_sensor)
set_target_properties(tof_sim PROPERTIES EXPORT_NAME sim)
