# libFuzzer targets (docs/fuzzing.md). Configured only with -DTOF_FUZZ=ON and clang; the top
# CMakeLists then compiles every project source with -fsanitize=fuzzer-no-link,address,undefined
# so that the fuzzer sees their coverage. One block per target.

# Link flags shared by the fuzz targets.
add_library(tof_fuzz_main INTERFACE)
target_compile_options(tof_fuzz_main INTERFACE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer
                                               -fno-sanitize-recover=undefined)
target_link_options(tof_fuzz_main INTERFACE -fsanitize=fuzzer,address,undefined)

# glTF loader: each input is written to a temporary file and given to scene::load_gltf.
add_executable(gltf_loader_fuzz gltf_loader_fuzz.cpp)
target_link_libraries(gltf_loader_fuzz PRIVATE tof::scene tof_fuzz_main tof_warnings)

# The measurement reader (tools/io/measurement_io.h): built from the reader's sources, the
# camera's measurement builder and the solvers' SNR (no Eigen), so it needs neither Embree nor
# the solvers library.
add_executable(measurement_fuzz
  measurement_fuzz.cpp
  ${PROJECT_SOURCE_DIR}/tools/io/measurement_io.cpp
  ${PROJECT_SOURCE_DIR}/camera/measurement.cpp
  ${PROJECT_SOURCE_DIR}/tools/io/npy.cpp
  ${PROJECT_SOURCE_DIR}/tools/io/atomic_file.cpp
  ${PROJECT_SOURCE_DIR}/solvers/src/snr.cpp
)
target_include_directories(measurement_fuzz PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/solvers/include)
target_link_libraries(measurement_fuzz PRIVATE tof::json tof::conventions tof_fuzz_main tof_warnings)
