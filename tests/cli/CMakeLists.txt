# The command-line tool run as a user runs it (tests/cli/test_cli.cpp): the real
# `skinning` binary in child processes, with the test-only faulty plugin.
add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE skinning_test_support GTest::gtest_main)
skinning_warnings(test_cli)
target_compile_definitions(test_cli PRIVATE
  SKINNING_CLI="$<TARGET_FILE:skinning>"
  SKINNING_FAULTY_PLUGIN_DIR="${SKINNING_FAULTY_PLUGIN_DIR}"
  SKINNING_PLUGIN_OUTPUT_DIR="${SKINNING_PLUGIN_OUTPUT_DIR}")
add_dependencies(test_cli skinning skinning_all_plugins skinning_plugin_faulty)
gtest_discover_tests(test_cli DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "SKINNING_SHARED_DATA=${SKINNING_SHARED_DATA_DIR}" TIMEOUT 300)
