cmake_minimum_required(VERSION 3.20)
project(skinning VERSION 0.1 LANGUAGES CXX)

# Skeletal deformation framework: a Qt-free core library with run-time loaded
# method plugins, a command-line tool and a Qt 6 viewer. See docs/architecture.md.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SKINNING_BUILD_TESTS "Build the gtest suites" ON)
option(SKINNING_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SKINNING_BUILD_GUI "Build the Qt 6 viewer" ON)
option(SKINNING_CORE_ONLY "Build only core and its tests (used for the sanitizer run)" OFF)

# Everything lands in bin/ and bin/plugins so the executables find their plugins
# next to them, in the build tree and after installation alike.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(SKINNING_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/bin/plugins)
set(SKINNING_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the reference datasets (hand, cylinder, ...); tests skip when absent")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(SkinningDependencies)
include(SkinningPlugin)

if(SKINNING_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

add_subdirectory(core)
if(SKINNING_BUILD_TESTS)
  add_subdirectory(tests/support)
endif()
if(NOT SKINNING_CORE_ONLY)
  add_subdirectory(plugins)
  add_subdirectory(app)
  add_subdirectory(data)
endif()
if(SKINNING_BUILD_TESTS)
  add_subdirectory(tests)
endif()
