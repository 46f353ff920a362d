# CGAL (header-only: the AABB tree) is compiled in occlusion.cpp only and linked
# privately, so nothing that uses this plugin sees it.
find_package(CGAL REQUIRED)
skinning_add_plugin(heat
  SOURCES heat_weight_solver.cpp occlusion.cpp
  TESTS test_heat.cpp)
target_link_libraries(skinning_heat PRIVATE CGAL::CGAL)
