# Shared test helpers: locating ../shared/data, loading datasets once per process,
# weights from a solver plugin loaded at run time, the deformer fixtures, the
# scratch folder every suite writes its files into. Also
# installed as skinning::plugin_test_support for plugins outside the tree
# (headers in <prefix>/include/skinning/testing/, see SkinningInstall.cmake).
add_library(skinning_test_support STATIC test_data.cpp scratch_folder.cpp)
target_include_directories(skinning_test_support PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/skinning/testing>)
target_link_libraries(skinning_test_support PUBLIC skinning_core GTest::gtest)
skinning_warnings(skinning_test_support)
set_target_properties(skinning_test_support PROPERTIES EXPORT_NAME plugin_test_support)
target_compile_definitions(skinning_test_support PRIVATE
  SKINNING_DEFAULT_SHARED_DATA="${SKINNING_SHARED_DATA_DIR}"
  SKINNING_PROJECT_DATA="${PROJECT_SOURCE_DIR}/data")

# skinning_plugin_faulty.so: methods of every kind that fail on demand (see the
# source). Its own folder, never bin/plugins: the host tests (tests/cli, the
# viewer test) name it in SKINNING_PLUGIN_PATH; the real tools never see it.
set(SKINNING_FAULTY_PLUGIN_DIR ${PROJECT_BINARY_DIR}/test-plugins/faulty CACHE INTERNAL "")
add_library(skinning_plugin_faulty MODULE faulty_plugin/faulty_plugin.cpp)
target_link_libraries(skinning_plugin_faulty PRIVATE skinning_core)
skinning_warnings(skinning_plugin_faulty)
set_target_properties(skinning_plugin_faulty PROPERTIES
  PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${SKINNING_FAULTY_PLUGIN_DIR} CXX_VISIBILITY_PRESET hidden)
