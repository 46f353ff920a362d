# FBX and Collada character reader through Assimp (Debian's shared libassimp-dev): linked here only, never by core.
find_package(assimp QUIET)
if(NOT assimp_FOUND OR NOT TARGET assimp::assimp)
  message(STATUS "assimp plugin skipped: Assimp not found (install libassimp-dev)")
  return()
endif()

skinning_add_plugin(assimp
  SOURCES assimp_reader.cpp
  LIBRARIES assimp::assimp
  TESTS test_assimp_reader.cpp)
