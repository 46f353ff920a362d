# ddm: Direct Delta Mush (Le & Lewis 2019). Its smoothing operator is core's
# geometry/smoothing.h (shared with deltamush).
skinning_add_plugin(ddm
  SOURCES direct_delta_mush.cpp
  TESTS test_direct_delta_mush.cpp)
