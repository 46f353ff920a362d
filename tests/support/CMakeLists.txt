# Shared test helpers: locating ../shared/data, loading datasets once per process.
add_library(skinning_test_support STATIC test_data.cpp)
target_include_directories(skinning_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(skinning_test_support PUBLIC skinning_core GTest::gtest)
target_compile_definitions(skinning_test_support PRIVATE
  SKINNING_DEFAULT_SHARED_DATA="${SKINNING_SHARED_DATA_DIR}"
  SKINNING_PROJECT_DATA="${CMAKE_SOURCE_DIR}/data")
