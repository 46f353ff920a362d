# Core unit tests, integration tests over ../shared/data, the plugin conformance
# suite and benchmarks. Each plugin's own suite lives in its plugin folder.
add_subdirectory(core)
add_subdirectory(integration)
if(NOT SKINNING_CORE_ONLY)
  add_subdirectory(conformance)
  add_subdirectory(cli)
  if(SKINNING_BUILD_BENCHMARKS)
    add_subdirectory(benchmarks)
  endif()
endif()
