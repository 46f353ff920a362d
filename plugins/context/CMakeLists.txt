skinning_add_plugin(context
  SOURCES context_aware_deformer.cpp
  TESTS test_context_aware_deformer.cpp)
# Tests on the context-aware dataset use harmonic weights when that plugin is built.
if(TARGET test_plugin_context)
  target_link_libraries(test_plugin_context PRIVATE $<TARGET_NAME_IF_EXISTS:skinning_harmonic>)
  target_compile_definitions(test_plugin_context PRIVATE $<$<TARGET_EXISTS:skinning_harmonic>:SKINNING_HAVE_HARMONIC>)
endif()
