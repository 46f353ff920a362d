#pragma once
// A rigged character as found in a dataset folder:
//
//   rest.obj        rest shape S = (V, F)
//   rest.skel       skeleton (or rest.tgf)
//   pose.dmat       animation: K*L relative rotations [x y z w], frame-major (optional)
//   rootpos.dmat    L x 3 world positions of the root (optional)
//   times.dmat      L x 1 key times of the frames in seconds (optional; without
//                   it the frames are evenly spaced over the duration a host
//                   chooses; `skinning convert` writes it)
//   handles.dmat    #V x 1 reference handles: bone index or -1 (optional; read by
//                   the `file` handle selector)
//   egJ.obj/.dmat   example shapes S_j with their poses P_j (optional)
//   W.dmat          #V x K skinning weights that come with the character (optional;
//                   used by the `file` weight solver)
//
// Characters in other formats (glTF, FBX, ...) are read by character reader
// plugins (see loadCharacter in session.h) into the same structure.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "skinning/animation.h"
#include "skinning/mesh.h"
#include "skinning/skeleton.h"

namespace skinning {

// An example shape in a known pose (context-aware deformation, section 8).
struct ExamplePose {
  std::string name;     // e.g. "eg0"
  Eigen::MatrixXd V;    // #V x 3, same triangulation as the rest mesh
  PoseParameters pose;  // K relative rotations
};

// A named animation clip of an imported character.
struct AnimationClip {
  std::string name;
  std::shared_ptr<const PoseClip> clip;
};

// One part of an imported file and what the reader made of it.
//   part     what and where, with its size: "mesh 2 ('Eyes') on node 7 ('Eyes'): 212 vertices"
//   outcome  "skinned by skin 0: vertices 538..749", "follows joint 'head' rigidly: vertices ...",
//            "merged into skin 0 (the same 52 joints and inverse bind matrices)",
//            "not read: it does not move with the skeleton (no skin, no joint above it)"
struct ImportedPart {
  std::string part;
  std::string outcome;
};

struct Character {
  std::filesystem::path directory;  // the dataset folder, or the file an imported character came from
  Mesh mesh;
  Skeleton skeleton;
  std::optional<Animation> animation;  // what hosts play (for imported files: the chosen clip, or all)
  std::vector<ExamplePose> examples;
  std::vector<AnimationClip> clips;        // every clip of an imported file, in file order
  std::optional<Eigen::MatrixXd> weights;  // #V x K skin weights the character came with
  std::vector<std::string> boneNames;      // K names, or empty
  // What `animation` plays, for files with clips (chooseAnimation in session.h):
  // "all", "together" or a clip index ("0"); empty for course folders.
  std::string animationChoice;
  // Every mesh, skin and other part an imported file holds and what became of
  // it, in file order (`skinning info` lists them); empty for course folders.
  std::vector<ImportedPart> parts;

  // Loads the folder. Throws FileError for a missing rest.obj/rest.skel and for
  // any malformed file; examples whose vertex count differs from the rest mesh
  // are an error too.
  static Character load(const std::filesystem::path& directory);

  std::filesystem::path handlesPath() const { return directory / "handles.dmat"; }
};

// Reads a handle file: #V x 1 integers, each a bone index in [0, K) or -1.
// Throws FileError for a wrong size or an index out of range.
Eigen::VectorXi loadHandles(const std::filesystem::path& path, Eigen::Index vertexCount, int boneCount);

// Number of handle vertices per bone (K entries).
std::vector<int> handleCounts(const Eigen::VectorXi& handles, int boneCount);

// Per-face weights h_k(f): the mean of the three vertex weights; #F x K.
Eigen::MatrixXd faceWeights(const Eigen::MatrixXi& F, const Eigen::MatrixXd& W);

}  // namespace skinning
