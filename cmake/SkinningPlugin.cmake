# skinning_add_plugin(<name> SOURCES ... [LIBRARIES ...] [TESTS ...])
#
# One call per plugin folder, in the framework's tree and in a plugin project
# of its own (after find_package(skinning), which includes this file). It builds
#   skinning_<name>            a static (PIC) library with the method itself, which the
#                              plugin's own tests link directly;
#   skinning_plugin_<name>     the run-time loadable MODULE, made of the static library
#                              plus the folder's plugin.cpp, which defines the versioned
#                              entry point (SKINNING_PLUGIN / SKINNING_PLUGIN_ENTRY);
#   test_plugin_<name>         a gtest executable from TESTS, registered with ctest,
#                              linked with the test fixtures (skinning/testing/...).
# All three are compiled with skinning_warnings() (below).
#
# In the tree, modules go to bin/plugins. In an outside project they go to
# ${SKINNING_PLUGIN_OUTPUT_DIR} (default <build>/plugins: run the tools with
# SKINNING_PLUGIN_PATH=<build>/plugins) and `cmake --install` puts them in the
# SDK's plugin folder unless SKINNING_PLUGIN_INSTALL_DIR says otherwise.
# Outside the tree (included by skinningConfig.cmake), modules go to <build>/plugins.

# skinning_warnings(<target>...)
#
# The one set of compiler warnings for every target: the framework's own (core,
# apps, tests) and, through skinning_add_plugin, every plugin's library, module
# and tests, in the tree and in a plugin project built against the installed SDK
# (this file is installed and included by skinningConfig.cmake). With
# SKINNING_WERROR=ON (CI: .ci/run) a warning fails the build. Third-party headers
# come from imported targets or /usr/include, which the compiler treats as system
# headers and does not warn about. A warning is fixed in the code; where a
# third-party-facing file cannot be fixed, it is disabled for that file alone
# (set_source_files_properties) with a comment saying why.
option(SKINNING_WERROR "Treat compiler warnings as errors (CI turns it on)" OFF)
function(skinning_warnings)
  set(flags)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    set(flags -Wall -Wextra)
    if(SKINNING_WERROR)
      list(APPEND flags -Werror)
    endif()
  endif()
  foreach(target IN LISTS ARGN)
    target_compile_options(${target} PRIVATE ${flags})
    # Read by the tree's check that no target was left out (cmake/SkinningRules.cmake).
    set_property(TARGET ${target} PROPERTY SKINNING_WARNINGS ON)
  endforeach()
endfunction()

if(NOT SKINNING_PLUGIN_OUTPUT_DIR)
  set(SKINNING_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/plugins)
endif()

function(skinning_add_plugin name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBRARIES;TESTS" ${ARGN})
  # In the framework's tree its own targets, in a plugin project the installed ones.
  if(TARGET skinning_core)
    set(_skinning_core_target skinning_core)
    set(_skinning_test_support_target skinning_test_support)
  else()
    set(_skinning_core_target skinning::core)
    set(_skinning_test_support_target skinning::plugin_test_support)
  endif()
  add_library(skinning_${name} STATIC ${P_SOURCES})
  target_link_libraries(skinning_${name} PUBLIC ${_skinning_core_target} ${P_LIBRARIES})
  target_include_directories(skinning_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(skinning_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  skinning_warnings(skinning_${name})

  add_library(skinning_plugin_${name} MODULE ${CMAKE_CURRENT_SOURCE_DIR}/plugin.cpp)
  target_link_libraries(skinning_plugin_${name} PRIVATE skinning_${name})
  set_target_properties(skinning_plugin_${name} PROPERTIES
    PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${SKINNING_PLUGIN_OUTPUT_DIR}
    CXX_VISIBILITY_PRESET hidden)
  skinning_warnings(skinning_plugin_${name})
  set_property(GLOBAL APPEND PROPERTY SKINNING_PLUGIN_TARGETS skinning_plugin_${name})
  if(SKINNING_PLUGIN_INSTALL_DIR)
    install(TARGETS skinning_plugin_${name} LIBRARY DESTINATION ${SKINNING_PLUGIN_INSTALL_DIR} COMPONENT plugins)
  endif()

  if(P_TESTS AND (SKINNING_BUILD_TESTS OR NOT TARGET skinning_core) AND TARGET ${_skinning_test_support_target})
    add_executable(test_plugin_${name} ${P_TESTS})
    target_link_libraries(test_plugin_${name} PRIVATE skinning_${name} ${_skinning_test_support_target} GTest::gtest_main)
    skinning_warnings(test_plugin_${name})
    include(GoogleTest)
    gtest_discover_tests(test_plugin_${name} DISCOVERY_TIMEOUT 60
      PROPERTIES ENVIRONMENT "SKINNING_SHARED_DATA=${SKINNING_SHARED_DATA_DIR}")
  endif()
endfunction()
