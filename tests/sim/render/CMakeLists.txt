add_executable(render_tests
  test_scenes.cpp
  bsdf_test.cpp
  embree_scene_test.cpp
  render_test.cpp
  render_settings_test.cpp
  render_inputs_test.cpp
  settings_json_test.cpp
  bench_test.cpp
  specular_test.cpp
  dielectric_test.cpp
  fluorescence_test.cpp
  subsurface_test.cpp
  chi2.cpp
  chi2_test.cpp
  rough_dielectric_test.cpp
  lobes_test.cpp
  sampler_test.cpp
  sobol_test.cpp
  convergence_test.cpp
  noise_target_test.cpp
)
target_link_libraries(render_tests PRIVATE tof::render GTest::gtest_main tof_warnings)
gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 60)
