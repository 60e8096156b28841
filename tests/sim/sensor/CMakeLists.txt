add_executable(sensor_tests
  lockin_test.cpp
  codes_test.cpp
  measure_test.cpp
  impulse_test.cpp
  noise_test.cpp
  sensor_rig_test.cpp
)
target_link_libraries(sensor_tests PRIVATE tof::sensor tof::solvers tof::conventions GTest::gtest_main tof_warnings)
gtest_discover_tests(sensor_tests)
target_compile_definitions(sensor_tests PRIVATE TOF_RIGS_DIR="${PROJECT_SOURCE_DIR}/scenes/rigs")
