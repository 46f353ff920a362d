# Uses the kd-tree and claim helpers of the geometric selector (no CGAL here).
skinning_add_plugin(cylinder
  SOURCES cylinder_handle_selector.cpp
  LIBRARIES skinning_geometric
  TESTS test_cylinder_handle_selector.cpp)
