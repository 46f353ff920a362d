# Core unit tests. They link skinning_core only (no plugins), so they
# also build in the SKINNING_CORE_ONLY configuration used for the sanitizer run.

# Test plugins for test_plugin_loading.cpp: a good one, a duplicate of it, one
# reporting the wrong API version, one without the entry point and one throwing
# while registering. They go to a test-only directory, never bin/plugins, so
# the real tools do not see them.
set(SKINNING_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/test_plugins)
set(test_plugins good good_twin mismatch noentry throwing)
set(test_plugin_sources good_plugin twin_plugin mismatch_plugin noentry_plugin throwing_plugin)
foreach(name source IN ZIP_LISTS test_plugins test_plugin_sources)
  add_library(skinning_plugin_test_${name} MODULE test_plugins/${source}.cpp)
  target_link_libraries(skinning_plugin_test_${name} PRIVATE skinning_core)
  skinning_warnings(skinning_plugin_test_${name})
  set_target_properties(skinning_plugin_test_${name} PROPERTIES
    PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${SKINNING_TEST_PLUGIN_DIR} CXX_VISIBILITY_PRESET hidden)
  list(APPEND test_plugin_targets skinning_plugin_test_${name})
endforeach()

add_executable(test_core
  test_dmat.cpp
  test_obj.cpp
  test_ply.cpp
  test_skeleton.cpp
  test_io_robustness.cpp
  test_number_parsing.cpp
  test_rotation.cpp
  test_animation.cpp
  test_kinematics.cpp
  test_node_animation.cpp
  test_clips_and_layout.cpp
  test_character.cpp
  test_metrics.cpp
  test_parameters.cpp
  test_plugin_loading.cpp
  test_sparse_cholesky.cpp
  test_handle_claims.cpp
  test_bone_posing.cpp
  test_keyed_clip.cpp
  test_mesh_helpers.cpp
  test_parallel.cpp
  test_subdivision.cpp
  test_npy.cpp
  test_sparse_weights.cpp
  test_laplacian.cpp
  test_handle_comparison.cpp
  test_smoothing.cpp
  test_polyharmonic.cpp
  test_tet_laplacian.cpp
  test_crease.cpp
  test_cross_section.cpp
  test_simd.cpp
  test_output_file.cpp
  test_face_rotations.cpp
  test_poisson_stitching.cpp
  test_workbench.cpp)
target_link_libraries(test_core PRIVATE skinning_core skinning_test_support GTest::gtest_main)
target_compile_definitions(test_core PRIVATE
  SKINNING_TEST_PLUGIN_DIR="${SKINNING_TEST_PLUGIN_DIR}"
  SKINNING_PLUGIN_OUTPUT_DIR="${SKINNING_PLUGIN_OUTPUT_DIR}")
skinning_warnings(test_core)
if(SKINNING_HAVE_CHOLMOD)
  # test_sparse_cholesky.cpp replaces CHOLMOD's allocator to provoke out-of-memory.
  find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig)
  target_link_libraries(test_core PRIVATE SuiteSparse::CHOLMOD ${SUITESPARSECONFIG_LIBRARY})
  target_compile_definitions(test_core PRIVATE SKINNING_HAVE_CHOLMOD)
endif()
add_dependencies(test_core ${test_plugin_targets})
gtest_discover_tests(test_core DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "SKINNING_SHARED_DATA=${SKINNING_SHARED_DATA_DIR}" TIMEOUT 120)

# The experiment file (skinning/experiment_file.h): a binary of its own, so the
# format's tests build without the rest of test_core.
add_executable(test_experiment_file test_experiment_file.cpp)
target_link_libraries(test_experiment_file PRIVATE skinning_core GTest::gtest_main)
skinning_warnings(test_experiment_file)
gtest_discover_tests(test_experiment_file DISCOVERY_TIMEOUT 60)
