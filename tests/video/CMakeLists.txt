find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

add_executable(video_tests
  streak_test.cpp
  tone_map_test.cpp
  video_test.cpp
)
target_include_directories(video_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(video_tests PRIVATE tof::video tof::io tof::json tof::conventions PkgConfig::OIIO GTest::gtest_main
                      tof_warnings)
gtest_discover_tests(video_tests)

tof_cli_test(video_cli_tests video_cli_test.cpp PkgConfig::OIIO)
