# The camera module (camera/): rig, capture, measurement builder, tested directly.
add_executable(test_camera
  rig_test.cpp
  capture_test.cpp
  measurement_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/sim/render/test_scenes.cpp
)
target_include_directories(test_camera PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim/render)
target_link_libraries(test_camera PRIVATE tof::camera GTest::gtest_main tof_warnings)
target_compile_definitions(test_camera PRIVATE TOF_RIGS_DIR="${PROJECT_SOURCE_DIR}/scenes/rigs")
gtest_discover_tests(test_camera DISCOVERY_TIMEOUT 60)
