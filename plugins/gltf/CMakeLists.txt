# glTF 2.0 character reader and writer (.gltf with external or data-URI buffers, .glb).
# tinygltf is Debian's shared build (libtinygltf-dev): linked here only, never by core.
find_package(TinyGLTF QUIET)
if(NOT TinyGLTF_FOUND)
  message(STATUS "gltf plugin skipped: TinyGLTF not found (install libtinygltf-dev)")
  return()
endif()

skinning_add_plugin(gltf
  SOURCES gltf_reader.cpp gltf_accessors.cpp gltf_preflight.cpp gltf_writer.cpp
  LIBRARIES TinyGLTF::TinyGLTF
  # The suites and their generated test models (tests/gltf_test_models.*), never part of the plugin.
  TESTS tests/test_gltf_reader.cpp tests/test_gltf_robustness.cpp tests/test_gltf_writer.cpp
        tests/gltf_test_models.cpp)
