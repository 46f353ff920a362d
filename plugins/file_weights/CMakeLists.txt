skinning_add_plugin(file_weights
  SOURCES file_weight_solver.cpp
  TESTS test_file_weight_solver.cpp)
