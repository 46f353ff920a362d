skinning_add_plugin(bbw
  SOURCES bounded_biharmonic_weights.cpp
  TESTS test_bounded_biharmonic_weights.cpp)
