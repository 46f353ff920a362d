# The kd-tree and the claim rules it shares with `geometric` are in core.
skinning_add_plugin(cylinder
  SOURCES cylinder_handle_selector.cpp
  TESTS test_cylinder_handle_selector.cpp)
