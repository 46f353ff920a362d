add_executable(skinning main.cpp)
target_link_libraries(skinning PRIVATE skinning_core)
add_dependencies(skinning skinning_all_plugins)
