skinning_add_plugin(lbs
  SOURCES linear_blend_skinning.cpp
  TESTS test_linear_blend_skinning.cpp)
