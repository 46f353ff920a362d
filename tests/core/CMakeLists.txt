add_executable(test_core
  test_smoke.cpp)
target_link_libraries(test_core PRIVATE skinning_core skinning_test_support GTest::gtest_main)
gtest_discover_tests(test_core DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "SKINNING_SHARED_DATA=${SKINNING_SHARED_DATA_DIR}")
