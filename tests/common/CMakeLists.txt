add_executable(test_common check_test.cpp)
target_link_libraries(test_common PRIVATE tof::conventions GTest::gtest_main tof_warnings)
gtest_discover_tests(test_common)
