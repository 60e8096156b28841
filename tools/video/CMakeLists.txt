# tof::video: transient videos (ffmpeg), contact sheets and streak images from render folders.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

add_library(tof_video
  colour_bar.cpp
  draw.cpp
  streak.cpp
  tone_map.cpp
  transient.cpp
  video.cpp
)
add_library(tof::video ALIAS tof_video)
target_include_directories(tof_video PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tof_video PUBLIC tof::json PRIVATE tof::io tof::conventions PkgConfig::OIIO tof_warnings)
