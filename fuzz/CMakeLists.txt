# libFuzzer targets (TOF_FUZZ=ON, clang only; docs/fuzzing.md). Each target is built from the
# few sources it exercises, all instrumented, so it needs neither Embree nor the solvers.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TOF_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()
set(TOF_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g)

# The measurement reader: measurements.json + measurements.npy (tools/app/measurements.h).
add_executable(measurement_fuzz
  measurement_fuzz.cpp
  ${PROJECT_SOURCE_DIR}/tools/app/measurements.cpp
  ${PROJECT_SOURCE_DIR}/tools/io/npy.cpp
  ${PROJECT_SOURCE_DIR}/tools/io/atomic_file.cpp
)
target_include_directories(measurement_fuzz PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/solvers/include)
target_link_libraries(measurement_fuzz PRIVATE tof::json tof::conventions tof_warnings)
target_compile_options(measurement_fuzz PRIVATE ${TOF_FUZZ_FLAGS})
target_link_options(measurement_fuzz PRIVATE ${TOF_FUZZ_FLAGS})
