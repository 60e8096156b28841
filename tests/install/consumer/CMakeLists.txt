# A project outside this tree that uses the installed package: find_package(tof), link
# tof::solvers, solve a measurement (tests/install/run_consumer.cmake builds and runs it).
cmake_minimum_required(VERSION 3.20)
project(tof_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(tof 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tof::solvers)

# The simulator and camera, when the package has them (not in a solvers-only build).
if(TARGET tof::sim AND TARGET tof::camera)
  add_executable(sim_consumer sim_main.cpp)
  target_link_libraries(sim_consumer PRIVATE tof::camera tof::sim tof::solvers)
endif()
