# bench_weights: harmonic weights and handle selectors on the reference datasets.
add_executable(bench_weights bench_weights.cpp)
target_link_libraries(bench_weights PRIVATE skinning_harmonic skinning_geometric skinning_cylinder benchmark::benchmark)
target_compile_definitions(bench_weights PRIVATE SKINNING_SHARED_DATA_DIR="${SKINNING_SHARED_DATA_DIR}")
