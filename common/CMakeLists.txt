add_library(tof_conventions INTERFACE)
add_library(tof::conventions ALIAS tof_conventions)
target_include_directories(tof_conventions INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(tof_conventions PROPERTIES EXPORT_NAME conventions)

# tof::json: reading settings objects with errors that name the file and JSON pointer.
# Header-only; used by the simulator and the tools, never by the solvers library.
find_package(nlohmann_json 3 REQUIRED)
add_library(tof_json INTERFACE)
add_library(tof::json ALIAS tof_json)
target_include_directories(tof_json INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(tof_json PROPERTIES EXPORT_NAME json)
target_link_libraries(tof_json INTERFACE nlohmann_json::nlohmann_json)
