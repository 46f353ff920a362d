#include "assimp_reader.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <fcntl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "skinning/character.h"
#include "skinning/error.h"
#include "skinning/mesh.h"
#include "skinning/node_animation.h"
#include "skinning/rotation.h"
#include "skinning/skin_import.h"

namespace skinning::plugins {
namespace {

namespace fs = std::filesystem;

// Rows whose weights sum this far from 1 are reported when renormalized.
constexpr double kWeightSumTolerance = 1e-3;
// Weights this far below zero are float noise and read as 0; more negative ones are an error.
constexpr double kNegativeWeightNoise = 1e-6;
// Assimp's default when a file gives no tick rate.
constexpr double kDefaultTicksPerSecond = 25.0;

// The file name for messages.
struct Source {
  std::string file;

  [[noreturn]] void fail(const std::string& problem) const { throw FileError(file, 0, problem); }
  void note(const std::string& finding) const { warn(file + ": " + finding); }
};

// Input: an Assimp 4 x 4 matrix (row-major, column vectors). Output: the same matrix in Eigen.
Eigen::Matrix4d toEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out(r, c) = static_cast<double>(m[r][c]);
  return out;
}

bool isFinite(const Eigen::Matrix4d& m) { return m.allFinite(); }

// The flattened aiNode tree: node i in depth-first pre-order (parents before children).
struct Nodes {
  std::vector<const aiNode*> node;
  std::vector<int> parent;              // -1 for the root
  std::vector<Eigen::Matrix4d> global;  // product of mTransformation from the root
  std::map<std::string, int> byName;    // first node (in pre-order) of each name
  std::map<const aiNode*, int> index;
};

Nodes flatten(const Source& s, const aiNode* root) {
  Nodes nodes;
  if (root == nullptr) s.fail("the scene has no root node");
  std::vector<std::pair<const aiNode*, int>> stack{{root, -1}};
  while (!stack.empty()) {
    const auto [n, parent] = stack.back();
    stack.pop_back();
    if (nodes.index.count(n)) s.fail("the node hierarchy has a node twice (a cycle or a shared child)");
    const int i = static_cast<int>(nodes.node.size());
    nodes.index[n] = i;
    nodes.node.push_back(n);
    nodes.parent.push_back(parent);
    const Eigen::Matrix4d local = toEigen(n->mTransformation);
    if (!isFinite(local)) s.fail("node '" + std::string(n->mName.C_Str()) + "' has a non-finite transform");
    nodes.global.push_back(parent < 0 ? local : Eigen::Matrix4d(nodes.global[parent] * local));
    nodes.byName.try_emplace(n->mName.C_Str(), i);
    if (n->mNumChildren > 0 && n->mChildren == nullptr) s.fail("a node lists children that do not exist");
    for (unsigned c = n->mNumChildren; c-- > 0;) {  // reversed, so children pop in their order
      if (n->mChildren[c] == nullptr) s.fail("a node lists a child that does not exist");
      stack.emplace_back(n->mChildren[c], i);
    }
  }
  return nodes;
}

// Input: a node's local 4 x 4 matrix. Output: its translation, rotation (polar decomposition) and scale, so that
// T * R * S reproduces it; shear is approximated with a warning.
NodeTransform decompose(const Source& s, const Eigen::Matrix4d& M, const std::string& where) {
  NodeTransform t;
  const Eigen::Matrix3d A = M.topLeftCorner<3, 3>();
  t.translation = M.topRightCorner<3, 1>();
  t.scale = A.colwise().norm().transpose();
  if (A.determinant() < 0) t.scale.x() = -t.scale.x();
  if ((t.scale.array().abs() > 0).all())
    t.rotation = rotationOfPolarDecomposition(A * t.scale.cwiseInverse().asDiagonal());
  const double error = (t.matrix() - M).cwiseAbs().maxCoeff();
  if (error > 1e-5 * std::max(1.0, M.cwiseAbs().maxCoeff()))
    s.note(where + "'s transform is not translation * rotation * scale (shear or a zero scale); approximated with " +
           "error " + std::to_string(error));
  return t;
}

// Inverse of an affine 4 x 4 matrix (last row 0 0 0 1; the caller checked the 3 x 3 part is invertible).
Eigen::Matrix4d affineInverse(const Eigen::Matrix4d& M) {
  Eigen::Matrix4d inv = Eigen::Matrix4d::Identity();
  inv.topLeftCorner<3, 3>() = M.topLeftCorner<3, 3>().inverse();
  inv.topRightCorner<3, 1>() = -inv.topLeftCorner<3, 3>() * M.topRightCorner<3, 1>();
  return inv;
}

bool invertible(const Eigen::Matrix4d& M) {
  const Eigen::Matrix3d A = M.topLeftCorner<3, 3>();
  return std::abs(A.determinant()) > 1e-12 * std::pow(std::max(1e-300, A.cwiseAbs().maxCoeff()), 3);
}

std::string nodeName(const Nodes& nodes, int n) {
  const std::string name = nodes.node[n]->mName.C_Str();
  return "node " + std::to_string(n) + (name.empty() ? "" : " ('" + name + "')");
}

std::string meshName(const aiMesh* mesh, unsigned m) {
  const std::string name = mesh->mName.C_Str();
  return "mesh " + std::to_string(m) + (name.empty() ? "" : " ('" + name + "')");
}

// The skeleton's bones: one per distinct aiBone name of the skinned meshes (first appearance), each bound in the
// first skinned mesh's bind space.
struct SkinData {
  std::vector<std::string> names;            // K aiBone names
  std::vector<int> joints;                   // K nodes
  std::vector<Eigen::Matrix4d> inverseBind;  // K: offset * inverse(meshGlobal), in the first skinned mesh's space
  std::vector<unsigned> meshOf;              // K: the mesh that brought the bone
  std::map<std::string, int> byName;         // bone of each name
  std::vector<int> ofNode;                   // N: bone of each node, -1
  Eigen::MatrixXd heads;                     // K x 3 bind positions
  std::vector<Eigen::Vector3d> axisY;        // K unit bind-space +Y axes
};

// One mesh as the character reads it: a skinned mesh (its aiBones mapped to bones, its vertices moved by `transform`
// into the first skinned mesh's bind space) or a mesh without bones that follows one bone rigidly (its vertices
// placed in bind space by `transform`).
struct MeshUse {
  unsigned mesh = 0;
  int node = -1;  // -1: in no node (skinned meshes only, read at the origin)
  bool skinned = false;
  std::vector<int> boneOfBone;                              // skinned: the bone of each aiBone of the mesh
  int bone = -1;                                            // rigid: the bone it follows
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  // v_character = transform * v_local
  bool moved = false;                                   // skinned: bound in another space than the first skinned mesh
  Eigen::Matrix4d space = Eigen::Matrix4d::Identity();  // skinned: T, IBM_mesh = IBM_first * T
  int shared = 0, added = 0, firstAdded = -1;
  std::vector<unsigned> sharedWith;  // skinned: meshes whose bones it shares
  Eigen::Index first = 0, count = 0;
  int skippedFaces = 0;  // points and lines left out
};

// Adds the bones of skinned mesh m not yet in the skeleton. Bones already there must have the same bind (offset *
// inverse(meshGlobal)), or all be bound in another space: IBM_mesh = IBM_bone * T for one T (then the mesh's
// vertices are moved by T, its new bones bound by IBM * T^-1). Otherwise a FileError names the bone.
void mergeMesh(const Source& s, const aiScene* scene, const Nodes& nodes, SkinData& skin, MeshUse& use) {
  const aiMesh* mesh = scene->mMeshes[use.mesh];
  const std::string where = meshName(mesh, use.mesh);
  const Eigen::Matrix4d meshGlobal = use.node >= 0 ? nodes.global[use.node] : Eigen::Matrix4d::Identity();
  if (!invertible(meshGlobal)) s.fail("the node of " + where + " has a transform that is not invertible");
  const Eigen::Matrix4d meshGlobalInverse = affineInverse(meshGlobal);
  // The mesh's own bones, by name (a name repeated within the mesh must bind alike).
  std::vector<std::string> names;
  std::vector<Eigen::Matrix4d> ibms, offsets;
  std::map<std::string, int> local;
  std::vector<int> localOf(mesh->mNumBones);
  for (unsigned k = 0; k < mesh->mNumBones; ++k) {
    const aiBone* bone = mesh->mBones[k];
    if (bone == nullptr) s.fail(where + " lists a bone that does not exist");
    const std::string name = bone->mName.C_Str();
    const std::string which = where + " bone " + std::to_string(k) + " ('" + name + "')";
    const Eigen::Matrix4d offset = toEigen(bone->mOffsetMatrix);
    if (!isFinite(offset)) s.fail(which + " has a non-finite offset matrix");
    if (nodes.byName.find(name) == nodes.byName.end()) s.fail(which + " has no node of its name in the node hierarchy");
    const Eigen::Matrix4d ibm = offset * meshGlobalInverse;
    const auto [it, added] = local.try_emplace(name, static_cast<int>(names.size()));
    if (added) {
      names.push_back(name);
      ibms.push_back(ibm);
      offsets.push_back(offset);
    } else if (!sameBindMatrix(ibms[it->second], ibm)) {
      s.fail(where + " names bone '" + name + "' twice with different offset matrices: " +
             matrixText(offsets[it->second]) + " and " + matrixText(offset));
    }
    localOf[k] = it->second;
  }
  const int L = static_cast<int>(names.size());
  std::vector<int> known(L, -1);  // the skeleton's bone of each local bone, if already there
  int reference = -1;             // a shared bone whose bind differs
  for (int l = 0; l < L; ++l) {
    const auto it = skin.byName.find(names[l]);
    if (it == skin.byName.end()) continue;
    known[l] = it->second;
    ++use.shared;
    const unsigned from = skin.meshOf[it->second];
    if (std::find(use.sharedWith.begin(), use.sharedWith.end(), from) == use.sharedWith.end())
      use.sharedWith.push_back(from);
    if (reference < 0 && !sameBindMatrix(skin.inverseBind[it->second], ibms[l])) reference = l;
  }
  if (reference >= 0) {
    // Two candidates: the identity (the same space, one bone bound differently) and the T the first differing bone
    // implies (another space). The one that fits more shared bones names the bone that does not fit.
    const Eigen::Matrix4d& first = skin.inverseBind[known[reference]];
    if (!invertible(first) || !invertible(ibms[reference]))
      s.fail("the offset matrix of bone '" + names[reference] + "' is not invertible");
    const Eigen::Matrix4d T = affineInverse(first) * ibms[reference];
    auto misfits = [&](const Eigen::Matrix4d& candidate) {
      std::vector<int> out;
      for (int l = 0; l < L; ++l)
        if (known[l] >= 0 && !sameBindMatrix(skin.inverseBind[known[l]] * candidate, ibms[l])) out.push_back(l);
      return out;
    };
    const std::vector<int> same = misfits(Eigen::Matrix4d::Identity()), moved = misfits(T);
    if (!moved.empty()) {
      const bool sameSpace = same.size() <= moved.size();
      const int l = sameSpace ? same.front() : moved.front();
      const int b = known[l];
      const unsigned other = skin.meshOf[b];
      const std::string A = meshName(scene->mMeshes[other], other);
      // The other mesh's offset matrix as in the file: IBM_b (first space) = offset_other * inverse(G_other).
      const aiMesh* otherMesh = scene->mMeshes[other];
      Eigen::Matrix4d otherOffset = Eigen::Matrix4d::Zero();
      for (unsigned k = 0; k < otherMesh->mNumBones; ++k)
        if (otherMesh->mBones[k] != nullptr && names[l] == otherMesh->mBones[k]->mName.C_Str()) {
          otherOffset = toEigen(otherMesh->mBones[k]->mOffsetMatrix);
          break;
        }
      s.fail(where + " and " + A + " bind bone '" + names[l] + "' differently: its offset matrix is " +
             matrixText(otherOffset) + " in " + A + " and " + matrixText(offsets[l]) + " in " + where +
             " (compared as offset * inverse(mesh node global)), " +
             (sameSpace ? "while " + std::to_string(use.shared - static_cast<int>(same.size())) +
                              " other shared bones bind alike in both"
                        : "not " + A + "'s times the transform T = " + matrixText(T) + " that bone '" +
                              names[reference] + "' implies (IBM = IBM_" + A + " * T)") +
             "; the meshes cannot be one skeleton");
    }
    use.space = T;
    use.moved = true;
  }
  const Eigen::Matrix4d back = affineInverse(use.space);
  std::vector<int> boneOfLocal(L, -1);
  for (int l = 0; l < L; ++l) {
    if (known[l] >= 0) {
      boneOfLocal[l] = known[l];
      continue;
    }
    const int b = static_cast<int>(skin.names.size());
    if (use.firstAdded < 0) use.firstAdded = b;
    ++use.added;
    const int node = nodes.byName.at(names[l]);
    if (skin.ofNode[node] >= 0) s.fail("bone '" + names[l] + "' and another bone use one node");
    skin.names.push_back(names[l]);
    skin.joints.push_back(node);
    skin.inverseBind.push_back(use.moved ? Eigen::Matrix4d(ibms[l] * back) : ibms[l]);
    skin.meshOf.push_back(use.mesh);
    skin.byName[names[l]] = b;
    skin.ofNode[node] = b;
    boneOfLocal[l] = b;
  }
  use.boneOfBone.resize(mesh->mNumBones);
  for (unsigned k = 0; k < mesh->mNumBones; ++k) use.boneOfBone[k] = boneOfLocal[localOf[k]];
  use.transform = use.moved ? Eigen::Matrix4d(use.space * meshGlobal) : meshGlobal;
}

struct MeshData {
  Mesh mesh;
  Eigen::MatrixXd weights;                            // #V x K as in the file (normalized later)
  std::optional<Eigen::MatrixXd> textureCoordinates;  // #V x 2 (readSurface)
  std::optional<EncodedImage> baseColorTexture;
};

bool hasBones(const aiMesh* mesh) { return mesh->mNumBones > 0 && mesh->mBones != nullptr; }

// The base-colour texture of material `index` (aiTextureType_BASE_COLOR, else DIFFUSE, first slot): its path and
// UV channel, or an empty path.
struct BaseColor {
  std::string path;  // as the file names it: "*0" for an embedded texture, else a file path
  unsigned channel = 0;
};

BaseColor baseColorOf(const aiScene* scene, unsigned index) {
  BaseColor b;
  if (index >= scene->mNumMaterials || scene->mMaterials == nullptr || scene->mMaterials[index] == nullptr) return b;
  const aiMaterial* material = scene->mMaterials[index];
  for (aiTextureType type : {aiTextureType_BASE_COLOR, aiTextureType_DIFFUSE}) {
    aiString path;
    unsigned channel = 0;
    if (material->GetTextureCount(type) > 0 &&
        material->GetTexture(type, 0, &path, nullptr, &channel) == aiReturn_SUCCESS && path.length > 0) {
      b.path = path.C_Str();
      b.channel = channel;
      return b;
    }
  }
  return b;
}

std::string materialName(const aiScene* scene, unsigned index) {
  std::string name;
  if (index < scene->mNumMaterials && scene->mMaterials != nullptr && scene->mMaterials[index] != nullptr)
    name = scene->mMaterials[index]->GetName().C_Str();
  return "material " + std::to_string(index) + (name.empty() ? "" : " ('" + name + "')");
}

// The encoded image a base-colour path names: an embedded compressed texture ("*N" or its file name), else a file
// next to the character's file (absolute paths as given). False with `why` when it cannot be had.
bool readBaseColorImage(const Source& s, const aiScene* scene, const std::string& path, EncodedImage& out,
                        std::string& why) {
  out.name = "texture '" + path + "'";
  if (const aiTexture* embedded = scene->GetEmbeddedTexture(path.c_str())) {
    if (embedded->mHeight != 0 || embedded->pcData == nullptr) {
      why = "it is embedded as " + std::to_string(embedded->mWidth) + " x " + std::to_string(embedded->mHeight) +
            " uncompressed texels, which are not read";
      return false;
    }
    const auto* bytes = reinterpret_cast<const unsigned char*>(embedded->pcData);
    out.encoded.assign(bytes, bytes + embedded->mWidth);
    out.mimeType = imageMimeType(out.encoded);
    if (out.encoded.empty()) why = "the embedded texture holds no bytes";
    return !out.encoded.empty();
  }
  if (!path.empty() && path[0] == '*') {
    why = "it names embedded texture " + path + ", which the file does not have";
    return false;
  }
  std::string local = path;
  std::replace(local.begin(), local.end(), '\\', '/');
  const fs::path named(local);
  const fs::path file = named.is_absolute() ? named : fs::path(s.file).parent_path() / named;
  if (readImageFile(file, out, why)) return true;
  // Exporters often store an absolute path of another machine: try the file name next to the character.
  const fs::path beside = fs::path(s.file).parent_path() / named.filename();
  std::string besideWhy;
  if (beside != file && readImageFile(beside, out, besideWhy)) {
    why.clear();
    return true;
  }
  return false;
}

// Texture coordinates (#V x 2, v flipped to v = 0 at the image's top: Assimp keeps v = 0 at the bottom) when every
// read mesh has the UV channel its base colour uses (channel 0 without one), and the first base-colour texture
// that reads; what became of the materials, the other UV channels and the vertex colours goes to `parts`.
void readSurface(const Source& s, const aiScene* scene, const std::vector<MeshUse>& uses, Eigen::Index vertexCount,
                 MeshData& out, std::vector<ImportedPart>& parts) {
  std::vector<unsigned> materialOrder;
  std::set<unsigned> meshesSeen;
  std::vector<std::string> missing;
  std::map<std::string, int> unused;  // other UV channels and colour sets -> meshes
  for (const MeshUse& use : uses) {
    const aiMesh* mesh = scene->mMeshes[use.mesh];
    const unsigned material = mesh->mMaterialIndex;
    if (std::find(materialOrder.begin(), materialOrder.end(), material) == materialOrder.end())
      materialOrder.push_back(material);
    const unsigned channel = baseColorOf(scene, material).channel;
    if (channel >= AI_MAX_NUMBER_OF_TEXTURECOORDS || mesh->mTextureCoords[channel] == nullptr)
      missing.push_back(meshName(mesh, use.mesh));
    if (!meshesSeen.insert(use.mesh).second) continue;
    for (unsigned c = 0; c < AI_MAX_NUMBER_OF_TEXTURECOORDS; ++c)
      if (mesh->mTextureCoords[c] != nullptr && c != channel) ++unused["UV channel " + std::to_string(c)];
    for (unsigned c = 0; c < AI_MAX_NUMBER_OF_COLOR_SETS; ++c)
      if (mesh->mColors[c] != nullptr) ++unused["vertex colour set " + std::to_string(c)];
    if (mesh->mNormals != nullptr) ++unused["normals"];
    if (mesh->mTangents != nullptr) ++unused["tangents"];
  }
  if (missing.empty()) {
    Eigen::MatrixXd uv(vertexCount, 2);
    for (const MeshUse& use : uses) {
      const aiMesh* mesh = scene->mMeshes[use.mesh];
      const aiVector3D* t = mesh->mTextureCoords[baseColorOf(scene, mesh->mMaterialIndex).channel];
      for (Eigen::Index v = 0; v < use.count; ++v) {
        const aiVector3D& p = t[v];
        if (!std::isfinite(p.x) || !std::isfinite(p.y))
          s.fail(meshName(mesh, use.mesh) + ": the texture coordinates of vertex " + std::to_string(v) +
                 " are not finite");
        uv(use.first + v, 0) = p.x;
        uv(use.first + v, 1) = 1.0 - p.y;
      }
    }
    parts.push_back({"texture coordinates of " + std::to_string(uses.size()) +
                         (uses.size() == 1 ? " mesh: " : " meshes: ") + std::to_string(vertexCount) + " vertices",
                     "read (v flipped to the image's top-down rows), one vertex per position and UV as Assimp gives "
                     "them, seams kept"});
    out.textureCoordinates = std::move(uv);
  } else if (missing.size() < uses.size()) {
    parts.push_back({"texture coordinates of " + std::to_string(uses.size() - missing.size()) + " of " +
                         std::to_string(uses.size()) + " meshes",
                     "not read: " + missing.front() +
                         (missing.size() > 1 ? " and " + std::to_string(missing.size() - 1) + " more have" : " has") +
                         " none (the character has texture coordinates for every vertex or none)"});
  }
  if (!unused.empty()) {
    std::string list;
    for (const auto& [name, count] : unused)
      list += (list.empty() ? "" : ", ") + name + " (" + std::to_string(count) + (count == 1 ? " mesh)" : " meshes)");
    parts.push_back({"vertex data: " + list,
                     "not read: normals are computed from the deformed surface; tangents, colours and the other UV "
                     "channels are not used"});
  }
  std::string shown;
  for (unsigned m : materialOrder) {
    const BaseColor base = baseColorOf(scene, m);
    std::string outcome;
    if (base.path.empty()) {
      outcome = "no base-colour or diffuse texture";
    } else if (!shown.empty()) {
      outcome = base.path == shown ? "base colour: texture '" + shown + "' (shown)"
                                   : "base colour: texture '" + base.path +
                                         "' not shown: the character shows one base-colour texture, '" + shown + "'";
    } else {
      EncodedImage image;
      std::string why;
      if (readBaseColorImage(s, scene, base.path, image, why)) {
        shown = base.path;
        outcome = "base colour: texture '" + shown + "' (" +
                  (image.mimeType.empty() ? "unknown type" : image.mimeType) + ", " +
                  std::to_string(image.encoded.size()) + " bytes), shown";
        out.baseColorTexture = std::move(image);
      } else {
        outcome = "base colour: texture '" + base.path + "' not read: " + why;
        s.note(materialName(scene, m) + ": " + outcome);
      }
    }
    parts.push_back({materialName(scene, m), outcome + "; not read: its colours, other texture maps and shading"});
  }
  for (unsigned m = 0; m < scene->mNumMaterials; ++m)
    if (std::find(materialOrder.begin(), materialOrder.end(), m) == materialOrder.end())
      parts.push_back({materialName(scene, m), "not read: no read mesh uses it"});
  if (scene->mNumTextures > 0)
    parts.push_back({std::to_string(scene->mNumTextures) + " embedded textures",
                     shown.empty() || scene->GetEmbeddedTexture(shown.c_str()) == nullptr
                         ? std::string("not read: none is the base colour shown")
                         : "one is the base colour shown; the others are not read"});
}

// Input: the scene, its flattened nodes, the nodes some animation moves (the first such animation, or -1). Output:
// the skin (bones, bind matrices), every mesh read (skinned, or rigid below a bone) concatenated in the scene's mesh
// order with weights (#V x K), and the parts: what became of every mesh.
void readMeshes(const Source& s, const aiScene* scene, const Nodes& nodes, const std::vector<int>& animatedBy,
                SkinData& skin, MeshData& out, std::vector<ImportedPart>& parts) {
  const int N = static_cast<int>(nodes.node.size());
  // The nodes that instance each mesh, in pre-order.
  std::vector<std::vector<int>> meshNodes(scene->mNumMeshes);
  for (int i = 0; i < N; ++i) {
    const aiNode* n = nodes.node[i];
    if (n->mNumMeshes > 0 && n->mMeshes == nullptr) s.fail(nodeName(nodes, i) + " has no mesh list");
    for (unsigned k = 0; k < n->mNumMeshes; ++k) {
      const unsigned m = n->mMeshes[k];
      if (m >= scene->mNumMeshes) s.fail(nodeName(nodes, i) + " names a mesh that does not exist");
      meshNodes[m].push_back(i);
    }
  }
  for (unsigned m = 0; m < scene->mNumMeshes; ++m)
    if (scene->mMeshes[m] == nullptr) s.fail("mesh " + std::to_string(m) + " does not exist");

  // 1. The skinned meshes (those with bones), merged into one skeleton in mesh order.
  skin.ofNode.assign(N, -1);
  std::vector<MeshUse> skinnedUse(scene->mNumMeshes);
  int skinnedCount = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    if (!hasBones(scene->mMeshes[m])) continue;
    MeshUse& use = skinnedUse[m];
    use.mesh = m;
    use.skinned = true;
    use.node = meshNodes[m].empty() ? -1 : meshNodes[m].front();
    mergeMesh(s, scene, nodes, skin, use);
    ++skinnedCount;
  }
  if (skinnedCount == 0) s.fail("no skinned mesh (" + std::to_string(scene->mNumMeshes) + " meshes, none with bones)");

  // 2. Every mesh: skinned (read once, on its first node), rigid below a bone (once per node), or not read.
  std::vector<MeshUse> uses;
  std::vector<std::vector<std::pair<int, int>>> meshOutcome(scene->mNumMeshes);  // (node, use or -1)
  std::vector<int> unread;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (hasBones(mesh)) {
      meshOutcome[m].push_back({skinnedUse[m].node, static_cast<int>(uses.size())});
      uses.push_back(skinnedUse[m]);
      continue;
    }
    for (int n : meshNodes[m]) {
      int joint = n;
      while (joint >= 0 && skin.ofNode[joint] < 0) joint = nodes.parent[joint];
      if (joint < 0) {
        meshOutcome[m].push_back({n, -1});
        unread.push_back(n);
        continue;
      }
      for (int i = n; i != joint; i = nodes.parent[i])
        if (animatedBy[i] >= 0) {
          const std::string own = scene->mAnimations[animatedBy[i]]->mName.C_Str();
          s.fail(meshName(mesh, m) + " on " + nodeName(nodes, n) + " has no bones and hangs below bone '" +
                 skin.names[skin.ofNode[joint]] + "', but " + nodeName(nodes, i) +
                 (i == n ? " itself" : " between them") + " is animated (animation " + std::to_string(animatedBy[i]) +
                 (own.empty() ? "" : " ('" + own + "')") + "): the mesh would not follow the bone rigidly");
        }
      const Eigen::Matrix4d& G = nodes.global[joint];
      if (!invertible(G))
        s.fail(meshName(mesh, m) + " on " + nodeName(nodes, n) + " follows bone '" + skin.names[skin.ofNode[joint]] +
               "', whose rest transform is not invertible");
      MeshUse use;
      use.mesh = m;
      use.node = n;
      use.bone = skin.ofNode[joint];
      // v_bind = IBM_b^-1 * G_b(rest)^-1 * G_n(rest) * v: LBS with weight 1 on b gives G_b(t) G_b(rest)^-1 G_n(rest) v,
      // which is G_n(t) v while the nodes from b down to n are not animated.
      use.transform = affineInverse(skin.inverseBind[use.bone]) * affineInverse(G) * nodes.global[n];
      meshOutcome[m].push_back({n, static_cast<int>(uses.size())});
      uses.push_back(std::move(use));
    }
  }

  // 3. Vertices, triangles and weights of the uses, in order.
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3i> faces;
  struct Influence {
    Eigen::Index vertex;
    int bone;
    double weight;
  };
  std::vector<Influence> influences;
  int degenerate = 0;
  for (MeshUse& use : uses) {
    const aiMesh* mesh = scene->mMeshes[use.mesh];
    const std::string where = meshName(mesh, use.mesh);
    if (mesh->mNumVertices > 0 && mesh->mVertices == nullptr) s.fail(where + " has no vertex positions");
    use.first = static_cast<Eigen::Index>(positions.size());
    if (use.first + mesh->mNumVertices > std::numeric_limits<int>::max()) s.fail("the character has too many vertices");
    use.count = mesh->mNumVertices;
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      const Eigen::Vector4d x(p.x, p.y, p.z, 1.0);
      if (!x.allFinite()) s.fail(where + ": vertex " + std::to_string(v) + " is not finite");
      positions.push_back((use.transform * x).head<3>());
    }
    if (mesh->mNumFaces > 0 && mesh->mFaces == nullptr) s.fail(where + " has no face list");
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3 || face.mIndices == nullptr) {
        ++use.skippedFaces;
        continue;
      }
      const unsigned a = face.mIndices[0], b = face.mIndices[1], c = face.mIndices[2];
      if (a >= mesh->mNumVertices || b >= mesh->mNumVertices || c >= mesh->mNumVertices)
        s.fail(where + ": face " + std::to_string(f) + " names a vertex beyond the mesh's " +
               std::to_string(mesh->mNumVertices));
      if (a == b || b == c || a == c) {
        ++degenerate;
        continue;
      }
      faces.emplace_back(static_cast<int>(use.first + a), static_cast<int>(use.first + b),
                         static_cast<int>(use.first + c));
    }
    if (!use.skinned) {
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) influences.push_back({use.first + v, use.bone, 1.0});
      continue;
    }
    for (unsigned k = 0; k < mesh->mNumBones; ++k) {
      const aiBone* bone = mesh->mBones[k];
      const std::string which = where + " bone " + std::to_string(k) + " ('" + bone->mName.C_Str() + "')";
      if (bone->mNumWeights > 0 && bone->mWeights == nullptr) s.fail(which + " has no weight list");
      for (unsigned w = 0; w < bone->mNumWeights; ++w) {
        const aiVertexWeight& vw = bone->mWeights[w];
        if (vw.mVertexId >= mesh->mNumVertices)
          s.fail(which + " weights vertex " + std::to_string(vw.mVertexId) + ", but the mesh has " +
                 std::to_string(mesh->mNumVertices));
        double weight = vw.mWeight;
        if (!std::isfinite(weight))
          s.fail(which + ": the weight of vertex " + std::to_string(vw.mVertexId) + " is not finite");
        if (weight < 0) {
          if (weight < -kNegativeWeightNoise)
            s.fail(which + ": vertex " + std::to_string(vw.mVertexId) + " has the negative weight " +
                   std::to_string(weight));
          weight = 0;
        }
        influences.push_back({use.first + vw.mVertexId, use.boneOfBone[k], weight});
      }
    }
  }
  if (degenerate > 0)
    s.note(std::to_string(degenerate) + " degenerate triangles (a vertex repeated) left out of the skinned mesh");
  if (faces.empty()) s.fail("the skinned mesh has no triangles");

  const int K = static_cast<int>(skin.names.size());
  out.mesh.V.resize(static_cast<Eigen::Index>(positions.size()), 3);
  for (std::size_t i = 0; i < positions.size(); ++i) out.mesh.V.row(static_cast<Eigen::Index>(i)) = positions[i];
  out.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) out.mesh.F.row(static_cast<Eigen::Index>(f)) = faces[f].transpose();
  out.weights = Eigen::MatrixXd::Zero(out.mesh.V.rows(), K);
  for (const Influence& i : influences) out.weights(i.vertex, i.bone) += i.weight;

  skin.heads.resize(K, 3);
  skin.axisY.resize(K);
  for (int k = 0; k < K; ++k) {
    const Eigen::Matrix4d& ibm = skin.inverseBind[k];
    const std::string which = "the offset matrix of bone '" + skin.names[k] + "'";
    if ((ibm.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-5)
      s.fail(which + " is not affine (its last row is not 0 0 0 1)");
    if (!invertible(ibm)) s.fail(which + " is not invertible");
    const Eigen::Matrix3d bindLinear = ibm.topLeftCorner<3, 3>().inverse();
    skin.heads.row(k) = (-bindLinear * ibm.topRightCorner<3, 1>()).transpose();
    const Eigen::Vector3d y = bindLinear.col(1);
    skin.axisY[k] = y.norm() > 0 ? Eigen::Vector3d(y.normalized()) : Eigen::Vector3d::UnitY();
  }

  // 4. What became of every mesh, in mesh order.
  auto range = [](const MeshUse& use) {
    return use.count == 0 ? std::string("no vertices")
                          : "vertices " + std::to_string(use.first) + ".." + std::to_string(use.first + use.count - 1);
  };
  auto bonesText = [](int first, int count) {
    return count == 1 ? "bone " + std::to_string(first)
                      : "bones " + std::to_string(first) + ".." + std::to_string(first + count - 1);
  };
  bool firstSkinned = true;
  int unplaced = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    const std::string size = std::to_string(mesh->mNumVertices) + " vertices";
    const std::string bonesOwn =
        hasBones(mesh) ? ", " + std::to_string(mesh->mNumBones) + (mesh->mNumBones == 1 ? " bone" : " bones") : "";
    if (meshNodes[m].empty() && !hasBones(mesh))
      parts.push_back({meshName(mesh, m) + " in no node: " + size, "not read: no node uses it"});
    for (const auto& [n, u] : meshOutcome[m]) {
      ImportedPart part;
      part.part = meshName(mesh, m) + (n >= 0 ? " on " + nodeName(nodes, n) : std::string(" in no node")) + ": " +
                  size + bonesOwn;
      if (u < 0) {
        part.outcome = "not read: it does not move with the skeleton (no bones, no bone above it)";
        parts.push_back(part);
        continue;
      }
      const MeshUse& use = uses[static_cast<std::size_t>(u)];
      if (!use.skinned) {
        part.outcome = "follows bone '" + skin.names[use.bone] + "' rigidly (bone " + std::to_string(use.bone) +
                       ", weight 1, from " + nodeName(nodes, skin.joints[use.bone]) + "): " + range(use);
      } else {
        std::string with;
        for (unsigned other : use.sharedWith)
          with += (with.empty() ? "" : ", ") + meshName(scene->mMeshes[other], other);
        const std::string added = use.added == 0 ? std::string() : bonesText(use.firstAdded, use.added);
        std::string how;
        if (firstSkinned) {
          how = " (the skeleton's first skinned mesh: " + added + ")";
        } else if (use.shared == 0) {
          how = " (no bone shared with the meshes before it: " + added + ")";
        } else {
          how = " (" + std::to_string(use.shared) + " bones shared with " + with +
                (use.moved ? ", bound in another space: its vertices transformed by T = " + matrixText(use.space) +
                                 " into the first skinned mesh's bind space"
                           : ", the same offset matrices") +
                (use.added == 0 ? std::string() : "; " + std::to_string(use.added) + " more as " + added) + ")";
        }
        part.outcome = "skinned" + how + (use.node < 0 ? ", read at the origin (in no node)" : "") + ": " + range(use);
        if (use.node < 0) ++unplaced;
        firstSkinned = false;
      }
      parts.push_back(part);
    }
    if (hasBones(mesh))
      for (std::size_t i = 1; i < meshNodes[m].size(); ++i)
        parts.push_back({meshName(mesh, m) + " on " + nodeName(nodes, meshNodes[m][i]) + ": " + size + bonesOwn,
                         "skinned: the vertices of its first node " + nodeName(nodes, meshNodes[m].front()) +
                             " (skinning does not depend on the node; read once)"});
    for (const auto& [n, u] : meshOutcome[m]) {
      if (u < 0) continue;
      const MeshUse& use = uses[static_cast<std::size_t>(u)];
      if (use.skippedFaces > 0)
        parts.push_back({meshName(mesh, m) + ": " + std::to_string(use.skippedFaces) + " points and lines",
                         "left out: they are not triangles (the vertices are read)"});
      break;
    }
    if (mesh->mNumAnimMeshes > 0 && (hasBones(mesh) || !meshOutcome[m].empty()))
      parts.push_back({meshName(mesh, m) + ": " + std::to_string(mesh->mNumAnimMeshes) + " morph targets",
                       "ignored: morph targets are not supported (the base shape is read)"});
  }
  parts.push_back(
      {"skeleton: " + std::to_string(K) + " bones (the distinct aiBone names of " + std::to_string(skinnedCount) +
           (skinnedCount == 1 ? " skinned mesh)" : " skinned meshes)"),
       "bones 0.." + std::to_string(K - 1) + ", each on the first node of its name; parents from the node tree"});
  readSurface(s, scene, uses, out.mesh.V.rows(), out, parts);
  int skipped = 0;
  for (const MeshUse& use : uses) skipped += use.skippedFaces;
  if (skipped > 0) s.note(std::to_string(skipped) + " points and lines of the meshes left out (triangles only)");
  if (unplaced > 0) s.note(std::to_string(unplaced) + " skinned meshes are in no node; read at the origin");
  if (!unread.empty()) {
    std::string list;
    for (int n : unread) list += (list.empty() ? "" : ", ") + nodeName(nodes, n);
    s.note(std::to_string(unread.size()) + " mesh node" + (unread.size() == 1 ? "" : "s") +
           " not read: no bones and no bone above (they do not move with the skeleton): " + list);
  }
}

// Rows summing to 1 (core's rule, skin_import.h), with its findings as warnings.
void normalizeWeights(const Source& s, const Eigen::MatrixXd& V, const Eigen::MatrixXd& heads, Eigen::MatrixXd& W) {
  try {
    for (const auto& finding : normalizeSkinWeights(V, heads, W, kWeightSumTolerance).findings(W.rows()))
      s.note(finding);
  } catch (const Error& error) {
    s.fail(error.what());
  }
}

// Bones: parents, heads, tails by core's rule (skin_import.h, docs/formats.md).
Skeleton buildSkeleton(const Source& s, const SkinData& skin, const Nodes& nodes, const Eigen::MatrixXd& V) {
  try {
    return skeletonFromJoints(skin.heads, skin.axisY, skin.joints, nodes.parent, V);
  } catch (const Error& error) {
    s.fail(std::string("skeleton: ") + error.what());
  }
}

// Key times in seconds (ticks / ticks per second), increasing; a key at the time of the one before replaces it.
// Output: times and, in `keep`, the index of the key kept for each time.
std::vector<double> keyTimes(const Source& s, const std::vector<double>& ticks, double ticksPerSecond,
                             const std::string& where, std::vector<unsigned>& keep, int& repeated) {
  std::vector<double> times;
  keep.clear();
  for (unsigned k = 0; k < ticks.size(); ++k) {
    if (!std::isfinite(ticks[k])) s.fail(where + ": key " + std::to_string(k) + " has a non-finite time");
    const double t = ticks[k] / ticksPerSecond;
    if (!times.empty() && t < times.back())
      s.fail(where + ": key times decrease at key " + std::to_string(k) + " (" + std::to_string(t) + " s after " +
             std::to_string(times.back()) + " s)");
    if (!times.empty() && t == times.back()) {
      keep.back() = k;
      ++repeated;
      continue;
    }
    times.push_back(t);
    keep.push_back(k);
  }
  return times;
}

template <class Key>
std::vector<double> ticksOf(const Key* keys, unsigned count) {
  std::vector<double> t(count);
  for (unsigned k = 0; k < count; ++k) t[k] = keys[k].mTime;
  return t;
}

std::vector<AnimationClip> readAnimations(const Source& s, const aiScene* scene, const Nodes& nodes,
                                          const NodeHierarchy& hierarchy, const SkinData& skin,
                                          const Skeleton& skeleton, std::vector<ImportedPart>& parts) {
  const int N = static_cast<int>(nodes.node.size());
  std::vector<AnimationClip> clips;
  std::set<std::string> names;
  int unknownNodes = 0, repeatedKeys = 0, meshChannels = 0;
  if (scene->mNumAnimations > 0 && scene->mAnimations == nullptr) s.fail("the scene has no animation list");
  for (unsigned a = 0; a < scene->mNumAnimations; ++a) {
    const aiAnimation* animation = scene->mAnimations[a];
    if (animation == nullptr) s.fail("animation " + std::to_string(a) + " does not exist");
    const std::string own = animation->mName.C_Str();
    std::string name = own.empty() ? "animation " + std::to_string(a) : own;
    if (names.count(name)) name += " (animation " + std::to_string(a) + ")";
    names.insert(name);
    const std::string clipName = "animation " + std::to_string(a) + (own.empty() ? "" : " ('" + own + "')");
    double ticksPerSecond = animation->mTicksPerSecond;
    if (!(ticksPerSecond > 0) || !std::isfinite(ticksPerSecond)) ticksPerSecond = kDefaultTicksPerSecond;
    meshChannels += static_cast<int>(animation->mNumMeshChannels + animation->mNumMorphMeshChannels);
    std::vector<NodeTracks> tracks(N);
    std::vector<bool> animated(N, false);
    if (animation->mNumChannels > 0 && animation->mChannels == nullptr) s.fail(clipName + " has no channel list");
    for (unsigned c = 0; c < animation->mNumChannels; ++c) {
      const aiNodeAnim* channel = animation->mChannels[c];
      if (channel == nullptr) s.fail(clipName + " channel " + std::to_string(c) + " does not exist");
      const std::string target = channel->mNodeName.C_Str();
      const std::string where = clipName + " channel " + std::to_string(c) + " ('" + target + "')";
      const auto node = nodes.byName.find(target);
      if (node == nodes.byName.end()) {
        ++unknownNodes;
        continue;
      }
      const int n = node->second;
      if (animated[n]) s.note(clipName + " animates node '" + target + "' twice; the later channel wins");
      animated[n] = true;
      NodeTracks& track = tracks[n];
      track = {};
      std::vector<unsigned> keep;
      if (channel->mNumPositionKeys > 0) {
        if (channel->mPositionKeys == nullptr) s.fail(where + " has no position keys");
        track.translation.times = keyTimes(s, ticksOf(channel->mPositionKeys, channel->mNumPositionKeys),
                                           ticksPerSecond, where + " positions", keep, repeatedKeys);
        for (unsigned k : keep) {
          const aiVector3D& v = channel->mPositionKeys[k].mValue;
          const Eigen::Vector3d p(v.x, v.y, v.z);
          if (!p.allFinite()) s.fail(where + ": position key " + std::to_string(k) + " is not finite");
          track.translation.values.push_back(p);
        }
      }
      if (channel->mNumRotationKeys > 0) {
        if (channel->mRotationKeys == nullptr) s.fail(where + " has no rotation keys");
        track.rotation.times = keyTimes(s, ticksOf(channel->mRotationKeys, channel->mNumRotationKeys), ticksPerSecond,
                                        where + " rotations", keep, repeatedKeys);
        for (unsigned k : keep) {
          const aiQuaternion& v = channel->mRotationKeys[k].mValue;  // w, x, y, z
          const Eigen::Quaterniond q(v.w, v.x, v.y, v.z);
          if (!q.coeffs().allFinite() || !(q.norm() > 1e-6))
            s.fail(where + ": rotation key " + std::to_string(k) + " is not a rotation (zero or not finite)");
          track.rotation.values.push_back(q.normalized());
        }
      }
      if (channel->mNumScalingKeys > 0) {
        if (channel->mScalingKeys == nullptr) s.fail(where + " has no scaling keys");
        track.scale.times = keyTimes(s, ticksOf(channel->mScalingKeys, channel->mNumScalingKeys), ticksPerSecond,
                                     where + " scalings", keep, repeatedKeys);
        for (unsigned k : keep) {
          const aiVector3D& v = channel->mScalingKeys[k].mValue;
          const Eigen::Vector3d p(v.x, v.y, v.z);
          if (!p.allFinite()) s.fail(where + ": scaling key " + std::to_string(k) + " is not finite");
          track.scale.values.push_back(p);
        }
      }
    }
    try {
      clips.push_back(
          {name, std::make_shared<NodeAnimation>(hierarchy, skin.joints, skin.inverseBind, skeleton, tracks, name)});
    } catch (const Error& error) {
      s.fail(clipName + ": " + error.what());
    }
  }
  if (unknownNodes > 0) {
    parts.push_back({"animations: " + std::to_string(unknownNodes) + " node channels naming no node of the hierarchy",
                     "ignored: they move nothing"});
    s.note(std::to_string(unknownNodes) + " animation channels name no node of the hierarchy; ignored");
  }
  if (meshChannels > 0) {
    parts.push_back({"animations: " + std::to_string(meshChannels) + " mesh and morph-mesh channels",
                     "ignored: mesh and morph animation are not supported"});
    s.note(std::to_string(meshChannels) + " mesh and morph animation channels ignored");
  }
  if (repeatedKeys > 0)
    s.note(std::to_string(repeatedKeys) +
           " animation keys at the same time as the key before were dropped (the later "
           "key kept)");
  return clips;
}

constexpr unsigned kImportFlags = aiProcess_Triangulate | aiProcess_ValidateDataStructure;

// The reader's importer settings. FBX pivots (rotation/scaling offsets and pivots) are folded into the node
// transforms instead of extra "$AssimpFbx$" helper nodes; every bone of the file is kept, weighted or not.
void configure(Assimp::Importer& importer) {
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_REMOVE_EMPTY_BONES, false);
}

// Debian's libassimp is built with its internal assertions on (ASSIMP_BUILD_DEBUG): some malformed files (a Collada
// accessor longer than its array, ...) make Assimp call abort(). So the file is first parsed in a forked child
// process (its stderr silenced); only when the child survives is it read here. Input: the file; throws FileError
// when the child was killed by a signal.
// Fails closed: a child that cannot be forked or waited for refuses the file; it is never parsed unguarded.
void probeInChild(const Source& s) {
  // A host that ignores SIGCHLD (or sets SA_NOCLDWAIT) has its children reaped by the kernel, so waitpid could
  // never see how the probe ended: the default disposition holds while the probe runs, and is restored after.
  struct sigaction previous {};
  struct sigaction standard {};
  standard.sa_handler = SIG_DFL;
  sigemptyset(&standard.sa_mask);
  const bool changed = ::sigaction(SIGCHLD, &standard, &previous) == 0;
  struct Restore {
    bool changed;
    struct sigaction previous;
    ~Restore() {
      if (changed) ::sigaction(SIGCHLD, &previous, nullptr);
    }
  } restore{changed, previous};
  const pid_t pid = ::fork();
  if (pid < 0)
    s.fail(std::string("cannot contain Assimp's parse in a child process (fork failed: ") + std::strerror(errno) +
           "); the file is not parsed unguarded");
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, STDOUT_FILENO);
      ::dup2(null, STDERR_FILENO);
    }
    Assimp::Importer importer;
    configure(importer);
    const aiScene* scene = importer.ReadFile(s.file, kImportFlags);
    ::_exit(scene != nullptr ? 0 : 1);
  }
  // Some malformed files make Assimp loop; the child gets SKINNING_ASSIMP_TIMEOUT seconds (default 10 s plus 1 s
  // per MiB of the file: a looping 20 kB Collada file used to stall every read for 60 s).
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(s.file, ec);
  double limit = 10 + (ec ? 0.0 : static_cast<double>(bytes) / (1 << 20));
  if (const char* env = std::getenv("SKINNING_ASSIMP_TIMEOUT")) limit = std::max(0.1, std::atof(env));
  int status = 0;
  for (double waited = 0;; waited += 0.005) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      const int error = errno;
      ::kill(pid, SIGKILL);
      s.fail(std::string("cannot learn how Assimp's parse in a child process ended (waitpid: ") + std::strerror(error) +
             "); the file is not parsed unguarded");
    }
    if (waited > limit) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      s.fail("Assimp did not finish reading it within " + std::to_string(static_cast<int>(limit)) +
             " s (SKINNING_ASSIMP_TIMEOUT)");
    }
    ::usleep(5000);
  }
  if (WIFSIGNALED(status))
    s.fail("Assimp crashed reading it (signal " + std::to_string(WTERMSIG(status)) +
           ", an internal assertion of libassimp on a malformed file)");
}

// One line from Assimp's message.
std::string oneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

}  // namespace

Character AssimpReader::read(const std::filesystem::path& file) {
  try {
    return readCharacter(file);
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw FileError(file.string(), 0, "out of memory while reading the character");
  } catch (const std::exception& e) {
    throw FileError(file.string(), 0, std::string("Assimp failed: ") + e.what());
  }
}

Character AssimpReader::readCharacter(const std::filesystem::path& path) {
  Source s;
  s.file = path.string();
  std::error_code ec;
  if (fs::is_directory(path, ec)) s.fail("is a folder, not a character file");
  if (!fs::exists(path, ec)) s.fail("no such file");
  if (!fs::is_regular_file(path, ec)) s.fail("is not a regular file (a FIFO, device or socket); only files are read");
  const auto size = fs::file_size(path, ec);
  if (ec) s.fail("cannot be read (" + ec.message() + ")");
  if (size == 0) s.fail("is empty");

  probeInChild(s);
  Assimp::Importer importer;
  configure(importer);
  // Triangulate polygons; validate indices. No joining of vertices (the file's vertex order is kept), no weight
  // limit (every weight is kept), no baking of node transforms into the mesh.
  const aiScene* scene = importer.ReadFile(s.file, kImportFlags);
  if (scene == nullptr) {
    const std::string why = oneLine(importer.GetErrorString());
    s.fail("Assimp cannot read it: " + (why.empty() ? std::string("no reason given") : why));
  }
  if (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) s.fail("Assimp read an incomplete scene (no skinned mesh)");
  if (scene->mNumMeshes > 0 && scene->mMeshes == nullptr) s.fail("the scene has no mesh list");

  // 1. Nodes: hierarchy, rest TRS.
  const Nodes nodes = flatten(s, scene->mRootNode);
  const int N = static_cast<int>(nodes.node.size());
  NodeHierarchy hierarchy;
  hierarchy.parent = nodes.parent;
  hierarchy.rest.reserve(N);
  hierarchy.names.reserve(N);
  for (int n = 0; n < N; ++n) {
    const std::string name = nodes.node[n]->mName.C_Str();
    hierarchy.rest.push_back(decompose(s, toEigen(nodes.node[n]->mTransformation), "node '" + name + "'"));
    hierarchy.names.push_back(name);
  }

  // Nodes some animation moves, with the first such animation (-1: none).
  std::vector<int> animatedBy(N, -1);
  if (scene->mNumAnimations > 0 && scene->mAnimations == nullptr) s.fail("the scene has no animation list");
  for (unsigned a = 0; a < scene->mNumAnimations; ++a) {
    const aiAnimation* animation = scene->mAnimations[a];
    if (animation == nullptr || (animation->mNumChannels > 0 && animation->mChannels == nullptr)) continue;
    for (unsigned c = 0; c < animation->mNumChannels; ++c) {
      const aiNodeAnim* channel = animation->mChannels[c];
      if (channel == nullptr) continue;
      const auto node = nodes.byName.find(channel->mNodeName.C_Str());
      if (node != nodes.byName.end() && animatedBy[node->second] < 0) animatedBy[node->second] = static_cast<int>(a);
    }
  }

  // 2. Every mesh (skinned, rigid below a bone, or not read), the skin and weights.
  SkinData skin;
  MeshData mesh;
  Character character;
  readMeshes(s, scene, nodes, animatedBy, skin, mesh, character.parts);
  character.directory = path;
  character.skeleton = buildSkeleton(s, skin, nodes, mesh.mesh.V);
  normalizeWeights(s, mesh.mesh.V, skin.heads, mesh.weights);
  character.weights = std::move(mesh.weights);
  character.mesh = std::move(mesh.mesh);
  character.textureCoordinates = std::move(mesh.textureCoordinates);
  character.baseColorTexture = std::move(mesh.baseColorTexture);

  // 3. Clips and names.
  character.clips = readAnimations(s, scene, nodes, hierarchy, skin, character.skeleton, character.parts);
  character.boneNames = skin.names;
  return character;
}

CharacterReaderInfo AssimpReader::info() {
  CharacterReaderInfo info;
  info.name = "assimp";
  info.description =
      "FBX and Collada characters (.fbx, .dae) through Assimp: skinned meshes, skin weights, skeleton, "
      "every animation clip";
  info.fileExtensions = {".fbx", ".dae"};
  info.create = [](const ParameterSet&) { return std::make_unique<AssimpReader>(); };
  return info;
}

}  // namespace skinning::plugins
