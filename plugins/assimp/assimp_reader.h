#pragma once
// The `assimp` character reader: FBX (.fbx) and Collada (.dae) files through Assimp (5.2). glTF stays with the
// `gltf` plugin. Assimp's headers are used in assimp_reader.cpp only.
//
// read(file) returns (mapping rules in docs/formats.md, section "FBX and Collada"):
//   mesh.V       #V x 3  vertices of every aiMesh that has bones and of every mesh without bones on or below a bone
//                        node, in file (scene) order, each mesh's vertices in Assimp's order (nothing welded), moved
//                        by the mesh node's global transform (skinned meshes bound in another space also by the
//                        common transform T of their binds; rigid meshes placed in bind space, weight 1 on the bone)
//   mesh.F       #F x 3  the triangles of those meshes (Assimp triangulates polygons), indices into V
//   skeleton     K bones, one per distinct aiBone name (first appearance order); head = translation of
//                inverse(IBM_k) with IBM_k = aiBone::mOffsetMatrix * inverse(meshGlobal); parent = nearest ancestor
//                node that is a bone; tail = a child bone's head, else along the joint's bind-space +Y axis
//   weights      #V x K from aiBone::mWeights, rows summing to 1 (renormalized with one warning; rows without any
//                weight go to the nearest head, one warning)
//   clips        one NodeAnimation per aiAnimation over the whole aiNode hierarchy (LINEAR keys, seconds)
//   boneNames    K aiBone names
//   parts        every mesh instance (skinned, follows a bone rigidly, or not read), points/lines, morph targets,
//                the skeleton and ignored channels, with what became of them
//   directory    the file itself; `animation` is left empty for the host to choose.
// Throws FileError(file, 0, problem) for every file Assimp cannot read or that has no skinned mesh, for skinned
// meshes binding a shared bone inconsistently (naming the bone, both meshes and both offset matrices), and for a
// mesh without bones below a bone whose node, or a node between, is animated.
#include <filesystem>

#include "skinning/plugin/interfaces.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

class AssimpReader : public CharacterReader {
 public:
  Character read(const std::filesystem::path& file) override;
  static CharacterReaderInfo info();

 private:
  Character readCharacter(const std::filesystem::path& file);
};

}  // namespace skinning::plugins
