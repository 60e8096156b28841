# tof::io: file formats of the tools (npy, EXR, JSON, measurements) with atomic writes. Not used by the
# solvers library, which stays free of files.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

add_library(tof_io
  atomic_file.cpp
  npy.cpp
  exr.cpp
  measurement_io.cpp
)
add_library(tof::io ALIAS tof_io)
target_include_directories(tof_io PUBLIC ${PROJECT_SOURCE_DIR})
# measurement_io: the render-folder reader builds its Measurement with the camera's builder.
target_link_libraries(tof_io PUBLIC tof::conventions tof::json PRIVATE tof::camera PkgConfig::OIIO tof_warnings)
