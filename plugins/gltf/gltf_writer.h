#pragma once
// Character writer `gltf`: glTF 2.0 files (.glb, or .gltf with the buffer
// embedded as a data URI, so one file is one result) that any glTF viewer and
// Blender play.
//
// Skinned (CharacterExport::frames empty): the rest mesh (POSITION, indices),
// one joint node per bone (rest translation head_b - head_parent, no rest
// rotation), the skin (inverse bind matrices translate(-head_b)), the weights as
// JOINTS_n/WEIGHTS_n sets of four (every non-zero influence, float32 rows summing
// to 1), and one animation of LINEAR translation/rotation/scale channels keyed at
// the frame times, the joints' local TRS decomposed from the framework's
// forward kinematics. A joint transform with shear (a non-diagonal stretch) has
// no TRS form: its nearest TRS is written and a warning says so.
//
// Skinned, keeping a file's clips (CharacterExport::clips given): the clips'
// node hierarchy (names, rest TRS) below the mesh node, their joints and inverse
// bind matrices, and one animation per clip with every node's tracks as the
// file held them (STEP, LINEAR and CUBICSPLINE keys with their tangents), key
// times stretched by timeScale; re-read, it replays the clips between keys too.
//
// Baked (frames given): the rest mesh with one morph target per frame (POSITION
// displacements), and a `weights` animation that shows target f at time f, so
// linear interpolation between keys blends consecutive frames.
//
// Every accessor lies within its buffer view, positions carry min/max, and
// vertex attribute views are 4-byte aligned (the glTF validator's rules).
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

class GltfWriter : public CharacterWriter {
 public:
  void write(const std::filesystem::path& file, const CharacterExport& what) override;
  static CharacterWriterInfo info();
};

}  // namespace skinning::plugins
