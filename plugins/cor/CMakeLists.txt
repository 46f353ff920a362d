skinning_add_plugin(cor
  SOURCES optimized_centers.cpp
  TESTS test_optimized_centers.cpp)
