skinning_add_plugin(harmonic
  SOURCES harmonic_weight_solver.cpp
  TESTS test_harmonic_weight_solver.cpp)
