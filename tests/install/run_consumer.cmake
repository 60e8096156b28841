# ctest Install.ConsumerFindsPackageAndSolves: installs BUILD into a fresh prefix under WORK,
# configures and builds tests/install/consumer against it with find_package(tof), runs it.
# -DBUILD=<build dir> -DSRC=<source dir> -DWORK=<scratch dir> [-DWITH_TOF=ON] [-DSANITIZE=ON]
file(REMOVE_RECURSE ${WORK})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD} --prefix ${WORK}/prefix)
set(expected lib/cmake/tof/tofConfig.cmake include/tof/solvers/front_door.h include/tof/measurement.h)
if(WITH_TOF)
  list(APPEND expected bin/tof)
  if(NOT SANITIZE)
    list(APPEND expected lib/python3/dist-packages/tof/__init__.py)
  endif()
endif()
foreach(f ${expected})
  if(NOT EXISTS ${WORK}/prefix/${f})
    file(GLOB_RECURSE got RELATIVE ${WORK}/prefix ${WORK}/prefix/*)
    message(FATAL_ERROR "install: ${f} missing under the prefix; installed: ${got}")
  endif()
endforeach()
set(flags "")
if(SANITIZE)  # the installed library is instrumented: the consumer links the runtimes too
  set(flags "-fsanitize=address,undefined")
endif()
run(${CMAKE_COMMAND} -S ${SRC}/tests/install/consumer -B ${WORK}/build -DCMAKE_PREFIX_PATH=${WORK}/prefix
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS=${flags}")
run(${CMAKE_COMMAND} --build ${WORK}/build)
run(${WORK}/build/consumer)
# The installed Python module imports from the prefix alone and solves (docs/python.md).
if(WITH_TOF AND NOT SANITIZE)
  run(${CMAKE_COMMAND} -E env PYTHONPATH=${WORK}/prefix/lib/python3/dist-packages /usr/bin/python3 -c
      "import numpy as np, tof; f = np.arange(1, 5) * 1e7; m = tof.Measurement.phasor(np.exp(-4j * np.pi * f * 2.0 / 299792458.0).reshape(1, 1, 4), f); s = tof.solve(m, method='four-bucket'); assert abs(s.ranges[0, 0, 0] - 2.0) < 1e-4, s.ranges; print('python: import tof from the prefix, range', s.ranges[0, 0, 0])")
endif()
