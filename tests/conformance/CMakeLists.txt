# Plugin conformance suite: loads every plugin from the build tree's plugin
# directory and runs each against its interface's contract. Tests are named
# after the plugins, so they are discovered when ctest runs (PRE_TEST), after the
# plugins were built: the executable depends on skinning_all_plugins.
#
# Installed as skinning-conformance (and run by `skinning test-plugin FILE.so`):
# SKINNING_CONFORMANCE_PLUGIN_FILES / _DIR name what it tests (see the source).
add_executable(skinning-conformance test_conformance.cpp)
target_link_libraries(skinning-conformance PRIVATE skinning_core skinning_test_support GTest::gtest_main)
target_compile_definitions(skinning-conformance PRIVATE
  SKINNING_CONFORMANCE_PLUGIN_DIR="${SKINNING_PLUGIN_OUTPUT_DIR}")
skinning_warnings(skinning-conformance)
add_dependencies(skinning-conformance skinning_all_plugins)
gtest_discover_tests(skinning-conformance DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
  PROPERTIES ENVIRONMENT "SKINNING_SHARED_DATA=${SKINNING_SHARED_DATA_DIR}" TIMEOUT 600)
