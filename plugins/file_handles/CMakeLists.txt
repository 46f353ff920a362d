skinning_add_plugin(file_handles
  SOURCES file_handle_selector.cpp
  TESTS test_file_handle_selector.cpp)
