# libFuzzer targets (docs/fuzzing.md). Configured only with -DTOF_FUZZ=ON and clang; the top
# CMakeLists then compiles every project source with -fsanitize=fuzzer-no-link,address,undefined
# so that the fuzzer sees their coverage. One block per target.

# Link flags shared by the fuzz targets.
add_library(tof_fuzz_main INTERFACE)
target_compile_options(tof_fuzz_main INTERFACE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(tof_fuzz_main INTERFACE -fsanitize=fuzzer,address,undefined)

# glTF loader: each input is written to a temporary file and given to scene::load_gltf.
add_executable(gltf_loader_fuzz gltf_loader_fuzz.cpp)
target_link_libraries(gltf_loader_fuzz PRIVATE tof::scene tof_fuzz_main tof_warnings)
