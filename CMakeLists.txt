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

# In the build tree everything lands in bin/ and bin/plugins, so the executables
# find their plugins next to them. Installed (cmake --install, the .deb), plugins
# go to <libdir>/skinning/plugins, found next to libskinning_core.so (see
# PluginManager::defaultSearchPath). PROJECT_* rather than CMAKE_* paths, so the
# framework also builds as a subproject (add_subdirectory / FetchContent).
include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(SKINNING_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/bin/plugins)
set(SKINNING_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/skinning/plugins)
set(SKINNING_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/skinning/data)
set(SKINNING_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/skinning)
set(SKINNING_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the reference datasets (hand, cylinder, ...); tests skip when absent")
# Installed executables and modules find libskinning_core.so in <prefix>/<libdir>.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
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
include(SkinningInstall)
# Warnings on every target, the plugin ABI fingerprint, the formatting check.
include(SkinningRules)
