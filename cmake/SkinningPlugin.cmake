# skinning_add_plugin(<name> SOURCES ... [LIBRARIES ...] [TESTS ...])
#
# One call per plugin folder. It builds
#   skinning_<name>            a static (PIC) library with the method itself, which the
#                              plugin's own tests link directly;
#   skinning_plugin_<name>     the run-time loadable MODULE (bin/plugins/), made of
#                              the static library plus the folder's plugin.cpp, which
#                              defines the versioned entry point (SKINNING_PLUGIN_ENTRY);
#   test_plugin_<name>         a gtest executable from TESTS, registered with ctest.
function(skinning_add_plugin name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBRARIES;TESTS" ${ARGN})
  add_library(skinning_${name} STATIC ${P_SOURCES})
  target_link_libraries(skinning_${name} PUBLIC skinning_core ${P_LIBRARIES})
  target_include_directories(skinning_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

  add_library(skinning_plugin_${name} MODULE ${CMAKE_CURRENT_SOURCE_DIR}/plugin.cpp)
  target_link_libraries(skinning_plugin_${name} PRIVATE skinning_${name})
  set_target_properties(skinning_plugin_${name} PROPERTIES
    PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${SKINNING_PLUGIN_OUTPUT_DIR}
    CXX_VISIBILITY_PRESET hidden)
  set_property(GLOBAL APPEND PROPERTY SKINNING_PLUGIN_TARGETS skinning_plugin_${name})

  if(SKINNING_BUILD_TESTS AND P_TESTS)
    add_executable(test_plugin_${name} ${P_TESTS})
    target_link_libraries(test_plugin_${name} PRIVATE skinning_${name} skinning_test_support GTest::gtest_main)
    gtest_discover_tests(test_plugin_${name} DISCOVERY_TIMEOUT 60
      PROPERTIES ENVIRONMENT "SKINNING_SHARED_DATA=${SKINNING_SHARED_DATA_DIR}")
  endif()
endfunction()
