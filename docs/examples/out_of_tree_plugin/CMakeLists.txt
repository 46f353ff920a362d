# A skinning plugin in a repository of its own, built against the installed SDK:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/skinning/prefix
#   cmake --build build && ctest --test-dir build
cmake_minimum_required(VERSION 3.20)
project(smoothed_lbs_plugin LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(skinning 0.1 REQUIRED)  # skinning::core, skinning::plugin_test_support, skinning_add_plugin()
enable_testing()

# build/plugins/skinning_plugin_smoothed_lbs.so and test_plugin_smoothed_lbs.
skinning_add_plugin(smoothed_lbs SOURCES smoothed_lbs.cpp TESTS test_smoothed_lbs.cpp)

# The SDK's own contract for every plugin: skinning test-plugin runs it on the module.
find_program(SKINNING_CLI skinning HINTS ${skinning_DIR}/../../../bin)
if(SKINNING_CLI)
  add_test(NAME smoothed_lbs.conformance
           COMMAND ${SKINNING_CLI} test-plugin $<TARGET_FILE:skinning_plugin_smoothed_lbs>)
endif()
