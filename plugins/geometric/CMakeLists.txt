# The kd-tree and the claim rules it shares with `cylinder` are in core
# (skinning/geometry/bone_proximity.h, skinning/handle_claims.h).
skinning_add_plugin(geometric
  SOURCES geometric_handle_selector.cpp
  TESTS test_geometric_handle_selector.cpp)
