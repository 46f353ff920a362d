#pragma once
// The `gltf` character reader: glTF 2.0 files (.gltf with external or data-URI buffers, .glb) through tinygltf.
//
// read(file) returns (mapping rules in docs/formats.md):
//   mesh.V       #V x 3  POSITION of every triangle primitive of the skinned mesh, in bind space, in file order
//                        (primitive after primitive; several nodes sharing the skin: node after node)
//   mesh.F       #F x 3  triangles (TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN), indices into V
//   skeleton     K bones, bone k = skin.joints[k]; head = translation of inverse(IBM_k); parent = nearest ancestor
//                node that is a joint of the skin; tail = a child joint's head, else along the joint's +Y axis
//   weights      #V x K from every JOINTS_n / WEIGHTS_n set, rows summing to 1 (absent when the mesh has none)
//   clips        one NodeAnimation per glTF animation, over the whole node hierarchy
//   boneNames    K joint node names, made unique ("joint N" for empty or repeated names)
//   directory    the file itself; `animation` is left empty for the host to choose.
// Throws FileError naming the file and the problem for every malformed file; never reads outside a buffer.
#include <filesystem>

#include "skinning/plugin/interfaces.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

class GltfReader : public CharacterReader {
 public:
  Character read(const std::filesystem::path& file) override;
  static CharacterReaderInfo info();

 private:
  Character readCharacter(const std::filesystem::path& file);
};

}  // namespace skinning::plugins
