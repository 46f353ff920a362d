# bench_weights: harmonic weights, the baseline solvers (biharmonic, bbw, heat)
# and handle selectors on the reference datasets.
add_executable(bench_weights bench_weights.cpp)
target_link_libraries(bench_weights PRIVATE skinning_harmonic skinning_biharmonic skinning_bbw skinning_heat
  skinning_geometric skinning_cylinder benchmark::benchmark)
target_compile_definitions(bench_weights PRIVATE SKINNING_SHARED_DATA_DIR="${SKINNING_SHARED_DATA_DIR}")
skinning_warnings(bench_weights)

# bench_deformers: per-frame deform() and bind() of lbs, dqs, perface, context and
# the baselines (cor, blend, deltamush, ddm)
# on the reference datasets, with harmonic weights.
add_executable(bench_deformers bench_deformers.cpp)
target_link_libraries(bench_deformers PRIVATE skinning_lbs skinning_dqs skinning_perface skinning_context
  skinning_cor skinning_blend skinning_deltamush skinning_ddm skinning_harmonic benchmark::benchmark)
target_compile_definitions(bench_deformers PRIVATE SKINNING_SHARED_DATA_DIR="${SKINNING_SHARED_DATA_DIR}")
skinning_warnings(bench_deformers)

# bench_large: context-aware subdivided to 1.18M vertices (generated in the
# program), every core; docs/performance.md.
add_executable(bench_large bench_large.cpp)
target_link_libraries(bench_large PRIVATE skinning_lbs skinning_dqs skinning_perface skinning_context
  skinning_harmonic benchmark::benchmark)
target_compile_definitions(bench_large PRIVATE SKINNING_SHARED_DATA_DIR="${SKINNING_SHARED_DATA_DIR}")
skinning_warnings(bench_large)
