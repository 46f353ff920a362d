skinning_add_plugin(rigid
  SOURCES rigid_skinning.cpp
  TESTS test_rigid_skinning.cpp)
