skinning_add_plugin(dqs
  SOURCES dual_quaternion_skinning.cpp
  TESTS test_dual_quaternion_skinning.cpp)
