# The `skinning` command-line tool (no Qt). Its argument parser is shared with the viewer.
add_library(skinning_arguments STATIC arguments.cpp)
target_link_libraries(skinning_arguments PUBLIC skinning_core)
skinning_warnings(skinning_arguments)

# One file per command (commands/<name>.cpp), listed in main.cpp.
file(GLOB SKINNING_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_executable(skinning main.cpp common.cpp progress.cpp ${SKINNING_CLI_COMMANDS})
target_link_libraries(skinning PRIVATE skinning_core skinning_arguments skinning_evaluation)
target_compile_definitions(skinning PRIVATE SKINNING_VERSION="${PROJECT_VERSION}" SKINNING_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(skinning skinning_all_plugins)
skinning_warnings(skinning)
