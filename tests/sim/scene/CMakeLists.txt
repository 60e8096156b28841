find_package(nlohmann_json REQUIRED)

add_executable(scene_tests
  gltf_samples_test.cpp
  gltf_inline_test.cpp
  gltf_errors_test.cpp
  gltf_limits_test.cpp
  gltf_materials_test.cpp
  shipped_scenes_test.cpp
  seed_scenes_test.cpp
)
target_link_libraries(scene_tests PRIVATE tof::scene GTest::gtest_main nlohmann_json::nlohmann_json tof_warnings)
target_compile_definitions(scene_tests PRIVATE
  TOF_TEST_DATA_DIR="${TOF_TEST_DATA_DIR}"
  TOF_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../../scenes")
gtest_discover_tests(scene_tests)
