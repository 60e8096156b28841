# tof::io: file formats of the tools (npy, EXR, JSON) with atomic writes. Not used by the
# solvers library, which stays free of files.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

add_library(tof_io
  atomic_file.cpp
  npy.cpp
  exr.cpp
)
add_library(tof::io ALIAS tof_io)
target_include_directories(tof_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tof_io PRIVATE tof::conventions PkgConfig::OIIO tof_warnings)
