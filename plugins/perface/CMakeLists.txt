skinning_add_plugin(perface
  SOURCES per_face_skinning.cpp
  TESTS test_per_face_skinning.cpp)
# Tests on the real datasets use harmonic weights when that plugin is built.
if(TARGET test_plugin_perface)
  target_link_libraries(test_plugin_perface PRIVATE $<TARGET_NAME_IF_EXISTS:skinning_harmonic>)
  target_compile_definitions(test_plugin_perface PRIVATE $<$<TARGET_EXISTS:skinning_harmonic>:SKINNING_HAVE_HARMONIC>)
endif()
