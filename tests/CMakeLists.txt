# Tests mirror the source tree. Each folder adds its own executables with gtest_discover_tests.
include(GoogleTest)
set(TOF_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# An end-to-end test executable that runs the `tof` binary (tests/cli_util.h): TOF_BIN and
# TOF_SOURCE_DIR defined, built after tof. Extra arguments are the libraries it links.
function(tof_cli_test name source)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN} tof::json GTest::gtest_main tof_warnings)
  target_compile_definitions(${name} PRIVATE TOF_BIN="$<TARGET_FILE:tof>" TOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} tof)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(common)
add_subdirectory(solvers)
if(NOT TOF_SOLVERS_ONLY)
  add_subdirectory(sim)
  add_subdirectory(camera)
  add_subdirectory(tools)
  add_subdirectory(video)
  add_subdirectory(dataset)
endif()

# The installed package used by a project outside this tree (tests/install/run_consumer.cmake).
if(TOF_SOLVERS_ONLY)
  set(TOF_WITH_TOF OFF)
else()
  set(TOF_WITH_TOF ON)
endif()
add_test(NAME Install.ConsumerFindsPackageAndSolves
         COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_BINARY_DIR}/install-test -DWITH_TOF=${TOF_WITH_TOF} -DSANITIZE=${TOF_SANITIZE}
                 -P ${PROJECT_SOURCE_DIR}/tests/install/run_consumer.cmake)


# The Python module (python/), by Debian's pytest on /usr/bin/python3 (not in sanitizer builds:
# an ASan-instrumented module cannot load into the uninstrumented interpreter).
if(NOT TOF_SOLVERS_ONLY AND NOT TOF_SANITIZE)
  add_test(NAME Python.Module COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(Python.Module PROPERTIES ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TOF_BIN=$<TARGET_FILE:tof>;TOF_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 300)
endif()
