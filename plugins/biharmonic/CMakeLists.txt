skinning_add_plugin(biharmonic
  SOURCES biharmonic_weight_solver.cpp
  TESTS test_biharmonic_weight_solver.cpp)
