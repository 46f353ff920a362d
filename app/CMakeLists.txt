add_subdirectory(evaluate)
add_subdirectory(cli)
if(SKINNING_BUILD_GUI)
  add_subdirectory(gui)
endif()
# Find Python before pybind11, so pybind11 uses CMake's FindPython: its legacy
# search (FindPythonLibsNew) stops the whole configure with an error when it
# picks an interpreter that does not run (e.g. a pyenv shim of a Python that is
# not installed). Without a Python that has headers, the module is skipped.
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(pybind11_FOUND)
  add_subdirectory(python)
else()
  message(STATUS "pybind11 (or Python 3 with headers) not found: the Python module is not built")
endif()
