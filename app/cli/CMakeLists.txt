# The `skinning` command-line tool (no Qt).
add_executable(skinning main.cpp arguments.cpp)
target_link_libraries(skinning PRIVATE skinning_core)
target_compile_definitions(skinning PRIVATE SKINNING_SOURCE_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
add_dependencies(skinning skinning_all_plugins)
