add_executable(tools_tests io_test.cpp app_test.cpp)
target_link_libraries(tools_tests PRIVATE tof::app tof::io tof::json tof::conventions GTest::gtest_main tof_warnings)
gtest_discover_tests(tools_tests)

tof_cli_test(cli_tests cli_test.cpp tof::io)

# tof solve on every measurement kind, calibrate, eval against the CRB (end to end).
tof_cli_test(solve_kinds_tests solve_kinds_test.cpp tof::io)

# tof bench scenes: the end-to-end scoreboard on one tiny seed scene (CSV header, rows, physics).
tof_cli_test(bench_scenes_tests bench_scenes_test.cpp tof::io)

# The hostile-input corpus (tests/data/hostile/cases/*.json, one test per file). The case files
# are data, globbed so that adding, removing or editing one relinks hostile_tests and ctest
# discovers the new list (discovery runs at ctest time, when the executable changed).
file(GLOB tof_hostile_cases CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/data/hostile/cases/*.json)
add_executable(hostile_tests hostile_test.cpp)
target_include_directories(hostile_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hostile_tests PRIVATE tof::json GTest::gtest_main tof_warnings)
target_compile_definitions(hostile_tests PRIVATE TOF_BIN="$<TARGET_FILE:tof>" TOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(hostile_tests tof)
set_property(TARGET hostile_tests APPEND PROPERTY LINK_DEPENDS ${tof_hostile_cases})
gtest_discover_tests(hostile_tests DISCOVERY_MODE PRE_TEST)
