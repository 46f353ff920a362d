#pragma once
// Test fixtures for the glTF reader: small models built in code and written with tinygltf's writer, and an
// independent implementation of the glTF specification's skinning formula to check the reader against.
//
// Nothing here is used by the plugin itself; it is compiled into test_plugin_gltf only (plugins/gltf/tests).
// Scratch folders: skinning::test::ScratchFolder (tests/support/scratch_folder.h).
#include <filesystem>
#include <string>
#include <vector>

#include <tiny_gltf.h>
#include <Eigen/Core>

namespace skinning::gltf_test {

// Builds a tinygltf::Model with one buffer; every accessor gets its own bufferView (4-byte aligned).
class ModelBuilder {
 public:
  ModelBuilder();
  // FLOAT accessor of `type` (TINYGLTF_TYPE_*) from values (count x components, row after row).
  int floats(const std::vector<float>& values, int type);
  // Integer accessor: values converted to componentType (TINYGLTF_COMPONENT_TYPE_*); `normalized` sets the flag.
  int integers(const std::vector<unsigned>& values, int type, int componentType, bool normalized = false);
  // Appends a node; returns its index.
  int node(const std::string& name, const Eigen::Vector3d& translation = Eigen::Vector3d::Zero(),
           const Eigen::Vector4d& rotationXyzw = Eigen::Vector4d(0, 0, 0, 1),
           const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

  tinygltf::Model model;

 private:
  int accessor(const std::vector<unsigned char>& bytes, std::size_t count, int type, int componentType,
               bool normalized);
};

// Options of the generated character (see makeCharacter in the .cpp for the exact rig).
struct CharacterOptions {
  int rings = 9;              // rings of the tube (>= 4)
  int sides = 8;              // vertices per ring
  int extraJoints = 0;        // more joints along the tube, for the speed test (bones stay a chain)
  bool inverseBind = true;    // false: the skin has no inverseBindMatrices (identity, glTF's default)
  bool unnormalized = false;  // scale the weights of every third vertex of primitive 0 by 1.25
  bool animations = true;
  bool linePrimitive = true;  // a LINES primitive the reader must skip
};

// The hard-case character: a helper root "Armature" (not a joint, animated) above the joints; joint "hip"
// translated by the animation; a non-joint node between hip and "spine"; "spine" rotating by a CUBICSPLINE track;
// "head", a leaf joint that scales (STEP and LINEAR); "twin", a leaf joint at the same place as its parent spine;
// "prop", a second root joint (STEP rotation); the mesh node has its own transform (to be ignored). The tube is
// split into a TRIANGLES primitive (two JOINTS/WEIGHTS sets, FLOAT and normalized UNSIGNED_BYTE weights), a
// TRIANGLE_STRIP primitive (UNSIGNED_SHORT weights), a non-indexed TRIANGLE_FAN cap and, optionally, LINES.
// Animations: "walk" (0) and an unnamed one (1) starting at 0.2 s with a morph weights channel.
tinygltf::Model makeCharacter(const CharacterOptions& options = {});

enum class Container { kGltfExternal, kGltfEmbedded, kGlb };
// Writes the model as dir/stem.gltf (+ stem.bin) or dir/stem.glb; returns the main file.
std::filesystem::path write(const tinygltf::Model& model, const std::filesystem::path& dir, const std::string& stem,
                            Container container);

// Loads a file with tinygltf (throws std::runtime_error on failure), for the reference computations.
tinygltf::Model loadModel(const std::filesystem::path& file);

// The glTF specification's skinning, computed from the model alone (independently of the reader and of
// NodeAnimation): node-local TRS from the nodes, channels sampled by their own interpolation at `fileSeconds`,
// globals G = G_parent * L, and for every vertex of a skinned node v' = sum_j w_j (G_j * IBM_j) v with its own
// skin's joints and inverse bind matrices (in that skin's mesh space) and the file's raw weights (divided by their
// sum when `normalizeWeights`); a mesh node without a skin drawn at its global transform, v' = G_n v, when it is a
// joint or below one (other unskinned meshes are left out). Vertices in node order: every (mesh, skin) of the
// skinned nodes once, every unskinned mesh node below a joint, triangle primitives in order. Bones: the union of
// the skins' joints in first appearance (skins in the order their first mesh node appears). animation < 0: rest.
struct SpecSkinning {
  Eigen::MatrixXd restPositions;  // #V x 3 as in the file (each mesh in its own space)
  Eigen::MatrixXd weights;        // #V x B as in the file, columns the bones; 1 on the joint for unskinned meshes
  Eigen::MatrixXd posed;          // #V x 3
  std::vector<int> bones;         // B joint nodes
};
SpecSkinning specSkinning(const tinygltf::Model& model, int animation, double fileSeconds, bool normalizeWeights);

// The global transform of a node in the rest pose (the nodes' own TRS or matrix).
Eigen::Matrix4d restGlobal(const tinygltf::Model& model, int node);
// Appends a skin with these joints and inverse bind matrices (stored as FLOAT); returns its index.
int addSkin(ModelBuilder& builder, const std::string& name, const std::vector<int>& joints,
            const std::vector<Eigen::Matrix4d>& inverseBind);
// Appends a mesh: one indexed TRIANGLES box (8 vertices, 12 triangles) around `center`; returns its index.
int addBox(ModelBuilder& builder, const std::string& name, const Eigen::Vector3d& center, double size);
// Gives every primitive of the mesh new POSITION accessors: the old positions moved by M (stored as FLOAT).
void transformPositions(ModelBuilder& builder, int mesh, const Eigen::Matrix4d& M);
// The skin's inverse bind matrices as the model stores them.
std::vector<Eigen::Matrix4d> inverseBindMatrices(const tinygltf::Model& model, int skin);

// First key time over every translation / rotation / scale channel of the animation (the clip's time zero).
double firstKeyTime(const tinygltf::Model& model, int animation);

}  // namespace skinning::gltf_test
