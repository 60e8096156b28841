add_executable(sensor_tests lockin_test.cpp)
target_link_libraries(sensor_tests PRIVATE tof::sensor tof::solvers tof::conventions GTest::gtest_main tof_warnings)
gtest_discover_tests(sensor_tests)
