#pragma once
// The `gltf` character reader: glTF 2.0 files (.gltf with external or data-URI buffers, .glb) through tinygltf.
//
// read(file) returns (mapping rules in docs/formats.md):
//   mesh.V       #V x 3  POSITION of every triangle primitive of every mesh node that moves with the skeleton, in
//                        bind space, in node order (primitive after primitive): skinned nodes (each mesh once per
//                        skin; a skin bound in another mesh space moved into the first skin's), and meshes without
//                        a skin below a joint, placed so that weight 1 on that joint draws them at their node
//   mesh.F       #F x 3  triangles (TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN), indices into V
//   skeleton     B bones: the union of the skins' joints (the first skin's in its order first); head = translation
//                of inverse(IBM_b); parent = nearest ancestor node that is a bone; tail = a child bone's head, else
//                along the joint's +Y axis
//   weights      #V x B from every JOINTS_n / WEIGHTS_n set mapped to the bones, rows summing to 1 (absent when
//                no mesh has any)
//   clips        one NodeAnimation per glTF animation, over the whole node hierarchy, with the merged bones
//   boneNames    B joint node names, made unique ("joint N" for empty or repeated names)
//   parts        every mesh node, left-out primitive, ignored morph targets and skin, with what became of it
//   directory    the file itself; `animation` is left empty for the host to choose.
// Throws FileError naming the file and the problem for every malformed file, for skins that cannot be one skeleton,
// for meshes below a joint through an animated node, and for glTF 1.0; never reads outside a buffer.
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
