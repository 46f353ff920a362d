# Core unit tests, integration tests over ../shared/data, the plugin conformance
# suite and benchmarks. Each plugin's own suite lives in its plugin folder.
add_subdirectory(core)
add_subdirectory(integration)
if(NOT SKINNING_CORE_ONLY)
  add_subdirectory(conformance)
  add_subdirectory(cli)
  add_subdirectory(sdk)
  if(SKINNING_BUILD_BENCHMARKS)
    add_subdirectory(benchmarks)
  endif()
endif()

# Documentation snippets are excerpts of compiled code (tests/docs/check_snippets.py).
find_program(PYTHON3_PROGRAM python3)
if(PYTHON3_PROGRAM)
  add_test(NAME docs.snippets_are_compiled_code
           COMMAND ${PYTHON3_PROGRAM} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_snippets.py ${PROJECT_SOURCE_DIR})
  # Every GIF of the docs plays exactly the duration it claims (docs/figures/gif_durations.txt).
  add_test(NAME docs.gif_durations
           COMMAND ${PYTHON3_PROGRAM} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_gif_durations.py ${PROJECT_SOURCE_DIR})
endif()
