# The `skinning` Python module (pybind11): a host like the CLI, driving
# skinning::Session with the plugins found at run time. See docs/python.md.
# Built into ${CMAKE_BINARY_DIR}/python, so `PYTHONPATH=build/python python3 -c
# "import skinning"` works from the build tree.
include(GNUInstallDirs)

# NO_EXTRAS: without pybind11's link-time optimisation (its serial LTRANS step
# only adds a warning and link time here); stripped as pybind11 would.
pybind11_add_module(skinning_python MODULE NO_EXTRAS
  module.cpp
  conversions.cpp
  evaluation_bindings.cpp
  host.cpp)
if(CMAKE_BUILD_TYPE MATCHES "^(Release|MinSizeRel)$" AND COMMAND pybind11_strip)
  pybind11_strip(skinning_python)
endif()
target_include_directories(skinning_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(skinning_python PRIVATE skinning_core skinning_evaluation)
target_compile_definitions(skinning_python PRIVATE SKINNING_VERSION="${PROJECT_VERSION}")
skinning_warnings(skinning_python)
set_target_properties(skinning_python PROPERTIES
  OUTPUT_NAME skinning
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python
  # Installed as <libdir>/python3/dist-packages/skinning*.so next to
  # <libdir>/libskinning_core.so.
  INSTALL_RPATH "$ORIGIN/../..")
if(TARGET skinning_all_plugins)
  # `ninja skinning_python` also builds what the module loads at run time.
  add_dependencies(skinning_python skinning_all_plugins)
endif()

install(TARGETS skinning_python
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages COMPONENT python)

if(SKINNING_BUILD_TESTS)
  # The interpreter that runs the tests must match the module's Python version
  # and have numpy and pytest. Try the one pybind11 built for first, then every
  # python3.X on PATH (a pyenv shim first on PATH may lack numpy while the
  # system's interpreter of the same version has it). Override with
  # -DSKINNING_PYTHON_TEST_EXECUTABLE=/path/to/python3.
  if(DEFINED PYTHON_VERSION_MAJOR AND NOT PYTHON_VERSION_MAJOR STREQUAL "")
    set(_skinning_py_version "${PYTHON_VERSION_MAJOR}.${PYTHON_VERSION_MINOR}")
    set(_skinning_py_module_interpreter "${PYTHON_EXECUTABLE}")
  elseif(DEFINED Python_VERSION_MAJOR)
    set(_skinning_py_version "${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}")
    set(_skinning_py_module_interpreter "${Python_EXECUTABLE}")
  elseif(DEFINED Python3_VERSION_MAJOR)
    set(_skinning_py_version "${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}")
    set(_skinning_py_module_interpreter "${Python3_EXECUTABLE}")
  endif()
  set(SKINNING_PYTHON_TEST_EXECUTABLE "" CACHE FILEPATH
      "Python interpreter (with numpy and pytest) for the python.module test; empty: search")
  set(_skinning_py_candidates)
  if(SKINNING_PYTHON_TEST_EXECUTABLE)
    list(APPEND _skinning_py_candidates "${SKINNING_PYTHON_TEST_EXECUTABLE}")
  else()
    if(_skinning_py_module_interpreter)
      list(APPEND _skinning_py_candidates "${_skinning_py_module_interpreter}")
    endif()
    string(REPLACE ":" ";" _skinning_path_dirs "$ENV{PATH}")
    foreach(dir IN LISTS _skinning_path_dirs)
      if(EXISTS "${dir}/python${_skinning_py_version}")
        list(APPEND _skinning_py_candidates "${dir}/python${_skinning_py_version}")
      endif()
    endforeach()
  endif()
  set(_skinning_py_test "")
  foreach(candidate IN LISTS _skinning_py_candidates)
    execute_process(
      COMMAND "${candidate}" -c
              "import sys, numpy, pytest; sys.exit(0 if '%d.%d' % sys.version_info[:2] == '${_skinning_py_version}' else 3)"
      RESULT_VARIABLE _skinning_py_result OUTPUT_QUIET ERROR_QUIET)
    if(_skinning_py_result EQUAL 0)
      set(_skinning_py_test "${candidate}")
      break()
    endif()
  endforeach()
  if(_skinning_py_test)
    message(STATUS "Python module tests run with ${_skinning_py_test}")
    add_test(NAME python.module
      COMMAND "${_skinning_py_test}" -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python.module PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SKINNING_SHARED_DATA=${SKINNING_SHARED_DATA_DIR};SKINNING_CLI=$<TARGET_FILE:skinning>;PYTHONDONTWRITEBYTECODE=1"
      TIMEOUT 300)
    # Every number the docs quote from a claim of docs/doc_numbers.py, recomputed.
    add_test(NAME docs.numbers
      COMMAND "${_skinning_py_test}" -W ignore ${PROJECT_SOURCE_DIR}/docs/doc_numbers.py check)
    set_tests_properties(docs.numbers PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SKINNING_SHARED_DATA=${SKINNING_SHARED_DATA_DIR};SKINNING_CLI=$<TARGET_FILE:skinning>;PYTHONDONTWRITEBYTECODE=1"
      TIMEOUT 600)
    # The evaluation grid on a Dask LocalCluster equals the single-process CSV.
    execute_process(COMMAND "${_skinning_py_test}" -c "import distributed"
                    RESULT_VARIABLE _skinning_no_dask OUTPUT_QUIET ERROR_QUIET)
    if(_skinning_no_dask EQUAL 0)
      add_test(NAME python.evaluate_on_dask
        COMMAND bash ${PROJECT_SOURCE_DIR}/tests/sdk/check_dask_evaluation.sh "${_skinning_py_test}"
                $<TARGET_FILE:skinning> ${PROJECT_SOURCE_DIR})
      set_tests_properties(python.evaluate_on_dask PROPERTIES
        ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1" TIMEOUT 300)
    else()
      message(STATUS "python3-distributed not found: the python.evaluate_on_dask test is not registered")
    endif()
  else()
    message(STATUS "No Python ${_skinning_py_version} with numpy and pytest (tried: ${_skinning_py_candidates}): "
                   "the python.module test is not registered")
  endif()
endif()
