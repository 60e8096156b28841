add_executable(tools_tests io_test.cpp app_test.cpp)
target_link_libraries(tools_tests PRIVATE tof::app tof::io tof::json tof::conventions GTest::gtest_main tof_warnings)
gtest_discover_tests(tools_tests)

add_executable(cli_tests cli_test.cpp)
target_link_libraries(cli_tests PRIVATE tof::io GTest::gtest_main tof_warnings)
target_compile_definitions(cli_tests PRIVATE TOF_BIN="$<TARGET_FILE:tof>" TOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_tests tof)
gtest_discover_tests(cli_tests)
