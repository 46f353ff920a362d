# deltamush: Delta Mush (Mancewicz et al. 2014). Its smoothing operator is core's
# geometry/smoothing.h (shared with ddm).
skinning_add_plugin(deltamush
  SOURCES delta_mush.cpp
  TESTS test_delta_mush.cpp)
