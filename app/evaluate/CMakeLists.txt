# The evaluation harness (Qt-free): grids of methods over characters and pose
# sets, measured with core's metrics. Used by `skinning evaluate`.
# Experiment files are JSON, read with nlohmann/json (header-only, in plan_file.cpp only).
find_package(nlohmann_json 3 REQUIRED)
add_library(skinning_evaluation STATIC evaluation.cpp plan_file.cpp)
target_link_libraries(skinning_evaluation PUBLIC skinning_core PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(skinning_evaluation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
skinning_warnings(skinning_evaluation)

if(SKINNING_BUILD_TESTS)
  add_executable(test_evaluation test_evaluation.cpp)
  target_link_libraries(test_evaluation PRIVATE skinning_evaluation skinning_test_support GTest::gtest_main)
  skinning_warnings(test_evaluation)
  add_dependencies(test_evaluation skinning_all_plugins)
  gtest_discover_tests(test_evaluation DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "SKINNING_SHARED_DATA=${SKINNING_SHARED_DATA_DIR}" TIMEOUT 300)
  add_executable(test_plan_file test_plan_file.cpp)
  target_link_libraries(test_plan_file PRIVATE skinning_evaluation skinning_test_support GTest::gtest_main)
  skinning_warnings(test_plan_file)
  gtest_discover_tests(test_plan_file DISCOVERY_TIMEOUT 60)
endif()

if(SKINNING_BUILD_BENCHMARKS)
  add_executable(bench_evaluation bench_evaluation.cpp)
  target_link_libraries(bench_evaluation PRIVATE skinning_evaluation benchmark::benchmark)
  skinning_warnings(bench_evaluation)
  target_compile_definitions(bench_evaluation PRIVATE SKINNING_SHARED_DATA_DIR="${SKINNING_SHARED_DATA_DIR}")
  add_dependencies(bench_evaluation skinning_all_plugins)
endif()
