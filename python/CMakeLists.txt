# The Python module `tof` (docs/python.md): tof._core built with Debian's pybind11 against
# Debian's /usr/bin/python3 (the interpreter with numpy), and the pure-Python package around it.
# In the build tree the package is ${CMAKE_BINARY_DIR}/python/tof (PYTHONPATH=build/python).
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Interpreter the tof module is built for (has numpy)")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

set(TOF_PY_DIR ${CMAKE_BINARY_DIR}/python/tof)
pybind11_add_module(tof_python NO_EXTRAS core.cpp)  # NO_EXTRAS: no LTO pass (a minute of serial link on 2 cores)
set_target_properties(tof_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${TOF_PY_DIR})
target_link_libraries(tof_python PRIVATE tof::app tof::jobs tof::solvers tof::io tof_warnings)

# The pure-Python part, copied beside _core whenever it changes.
set(TOF_PY_SOURCES tof/__init__.py)
foreach(f ${TOF_PY_SOURCES})
  configure_file(${f} ${CMAKE_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

# Installed as a package of Debian's python3 (<prefix>/lib/python3/dist-packages/tof).
set(TOF_PY_INSTALL_DIR lib/python3/dist-packages/tof CACHE PATH "Where `import tof` is installed, under the prefix")
install(TARGETS tof_python LIBRARY DESTINATION ${TOF_PY_INSTALL_DIR})
install(FILES ${TOF_PY_SOURCES} DESTINATION ${TOF_PY_INSTALL_DIR})
