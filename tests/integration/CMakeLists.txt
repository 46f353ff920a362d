# Integration tests over the reference datasets in ../shared/data. Every test
# skips with a message when the folder is absent. Core only (no plugins), so they
# also run in the SKINNING_CORE_ONLY sanitizer configuration.
add_executable(test_integration
  test_datasets.cpp
  test_conventions.cpp)
target_link_libraries(test_integration PRIVATE skinning_core skinning_test_support GTest::gtest_main)
skinning_warnings(test_integration)
gtest_discover_tests(test_integration DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "SKINNING_SHARED_DATA=${SKINNING_SHARED_DATA_DIR}" TIMEOUT 300)
