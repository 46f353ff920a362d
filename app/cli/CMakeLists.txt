# The `skinning` command-line tool (no Qt). Its argument parser is shared with the viewer.
add_library(skinning_arguments STATIC arguments.cpp)
target_link_libraries(skinning_arguments PUBLIC skinning_core)
skinning_warnings(skinning_arguments)

# One file per command (commands/<name>.cpp), listed in main.cpp.
add_executable(skinning main.cpp common.cpp progress.cpp
  commands/convert.cpp
  commands/deform.cpp
  commands/demo.cpp
  commands/describe.cpp
  commands/evaluate.cpp
  commands/export.cpp
  commands/handles.cpp
  commands/info.cpp
  commands/plugins.cpp
  commands/skeleton.cpp
  commands/test_plugin.cpp
  commands/unpose.cpp
  commands/weights.cpp)
target_link_libraries(skinning PRIVATE skinning_core skinning_arguments skinning_evaluation)
target_compile_definitions(skinning PRIVATE SKINNING_VERSION="${PROJECT_VERSION}" SKINNING_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(skinning skinning_all_plugins)
skinning_warnings(skinning)
