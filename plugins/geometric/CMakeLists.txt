# bone_proximity.cpp is the only CGAL translation unit; the cylinder selector
# links skinning_geometric for it and for handle_claims.
skinning_add_plugin(geometric
  SOURCES bone_proximity.cpp handle_claims.cpp geometric_handle_selector.cpp
  TESTS test_geometric_handle_selector.cpp test_handle_comparison.cpp)
target_link_libraries(skinning_geometric PRIVATE CGAL::CGAL)
