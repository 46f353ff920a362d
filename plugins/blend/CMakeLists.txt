skinning_add_plugin(blend
  SOURCES weight_blended_skinning.cpp
  TESTS test_weight_blended_skinning.cpp)
