skinning_add_plugin(fit
  SOURCES fitted_weight_solver.cpp
  TESTS test_fitted_weight_solver.cpp)
