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

// An image as a file holds it, not decoded (core stays free of image libraries; hosts decode it).
//   encoded   the file's bytes (PNG, JPEG, ...), empty when only `file` is known
//   mimeType  "image/png", "image/jpeg", ... (from the file, or from the bytes' signature; may be empty)
//   file      the external image file it was read from, or empty when it was embedded
//   name      what it is in the character's file, for messages: "image 0 ('skin') of material 0 ('body')"
struct EncodedImage {
  std::vector<unsigned char> encoded;
  std::string mimeType;
  std::filesystem::path file;
  std::string name;
};

// The MIME type of an encoded image from its first bytes: "image/png", "image/jpeg", "image/bmp",
// "image/gif", "image/webp"; empty when not recognized.
std::string imageMimeType(const std::vector<unsigned char>& bytes);

// Reads an external image file into out.encoded (out.file = file, out.mimeType from the bytes when unset).
// Returns false with `why` ("'x.png' is not a regular file", "cannot read 'x.png'", "'x.png' is empty") instead of
// throwing: a missing texture is reported, not fatal. Files above 512 MiB are refused the same way.
bool readImageFile(const std::filesystem::path& file, EncodedImage& out, std::string& why);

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
  // Texture coordinates: #V x 2, one (u, v) row per mesh vertex, v = 0 at the top row of the image (glTF's
  // convention; readers of formats with v = 0 at the bottom flip v). Vertices on a UV seam are separate vertices
  // (as the file has them), so a vertex has exactly one (u, v). Absent when the file has none for every read vertex.
  std::optional<Eigen::MatrixXd> textureCoordinates;
  // The base-colour texture the texture coordinates index (glTF baseColorTexture, FBX/Collada diffuse); absent
  // when the file names none or it could not be read (then a part says why).
  std::optional<EncodedImage> baseColorTexture;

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
