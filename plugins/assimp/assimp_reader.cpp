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
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>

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

// The skin: K bones in the order their names first appear in the skinned meshes.
struct SkinData {
  std::vector<std::string> names;            // K aiBone names
  std::vector<int> joints;                   // K nodes
  std::vector<Eigen::Matrix4d> inverseBind;  // K: offset * inverse(meshGlobal) of the first mesh naming the bone
  Eigen::MatrixXd heads;                     // K x 3 bind positions
  std::vector<Eigen::Vector3d> axisY;        // K unit bind-space +Y axes
};

struct MeshData {
  Mesh mesh;
  Eigen::MatrixXd weights;  // #V x K as in the file (normalized later)
};

std::string meshName(const aiMesh* mesh, unsigned m) {
  const std::string name = mesh->mName.C_Str();
  return "mesh " + std::to_string(m) + (name.empty() ? "" : " ('" + name + "')");
}

// Input: the scene, its flattened nodes. Output: the skin (bones, bind matrices) and the concatenated skinned
// meshes with their weights (#V x K).
void readSkinnedMeshes(const Source& s, const aiScene* scene, const Nodes& nodes, SkinData& skin, MeshData& out) {
  // The node of each mesh: the first node (pre-order) that instances it; meshes no node uses sit at the origin.
  std::vector<int> meshNode(scene->mNumMeshes, -1);
  for (std::size_t i = 0; i < nodes.node.size(); ++i) {
    const aiNode* n = nodes.node[i];
    if (n->mNumMeshes > 0 && n->mMeshes == nullptr)
      s.fail("node '" + std::string(n->mName.C_Str()) + "' has no mesh list");
    for (unsigned k = 0; k < n->mNumMeshes; ++k) {
      const unsigned m = n->mMeshes[k];
      if (m >= scene->mNumMeshes)
        s.fail("node '" + std::string(n->mName.C_Str()) + "' names a mesh that does not exist");
      if (meshNode[m] < 0) meshNode[m] = static_cast<int>(i);
    }
  }
  std::vector<unsigned> skinned;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (mesh != nullptr && mesh->mNumBones > 0 && mesh->mBones != nullptr && mesh->mNumVertices > 0)
      skinned.push_back(m);
  }
  if (skinned.empty()) s.fail("no skinned mesh (" + std::to_string(scene->mNumMeshes) + " meshes, none with bones)");

  std::map<std::string, int> boneOf;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3i> faces;
  struct Influence {
    Eigen::Index vertex;
    int bone;
    double weight;
  };
  std::vector<Influence> influences;
  int skippedFaces = 0, degenerate = 0, unplaced = 0;
  double worstBindMismatch = 0;
  for (unsigned m : skinned) {
    const aiMesh* mesh = scene->mMeshes[m];
    const std::string where = meshName(mesh, m);
    if (mesh->mVertices == nullptr) s.fail(where + " has no vertex positions");
    const Eigen::Matrix4d meshGlobal = meshNode[m] >= 0 ? nodes.global[meshNode[m]] : Eigen::Matrix4d::Identity();
    if (meshNode[m] < 0) ++unplaced;
    const Eigen::Matrix3d A = meshGlobal.topLeftCorner<3, 3>();
    if (!(std::abs(A.determinant()) > 1e-12 * std::pow(std::max(1e-300, A.cwiseAbs().maxCoeff()), 3)))
      s.fail("the node of " + where + " has a transform that is not invertible");
    const Eigen::Matrix4d meshGlobalInverse = meshGlobal.inverse();
    const Eigen::Index first = static_cast<Eigen::Index>(positions.size());
    if (first + mesh->mNumVertices > std::numeric_limits<int>::max())
      s.fail("the skinned meshes have too many vertices");
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      const Eigen::Vector4d x(p.x, p.y, p.z, 1.0);
      if (!x.allFinite()) s.fail(where + ": vertex " + std::to_string(v) + " is not finite");
      positions.push_back((meshGlobal * x).head<3>());
    }
    if (mesh->mNumFaces > 0 && mesh->mFaces == nullptr) s.fail(where + " has no face list");
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3 || face.mIndices == nullptr) {
        ++skippedFaces;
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
      faces.emplace_back(static_cast<int>(first + a), static_cast<int>(first + b), static_cast<int>(first + c));
    }
    for (unsigned k = 0; k < mesh->mNumBones; ++k) {
      const aiBone* bone = mesh->mBones[k];
      if (bone == nullptr) s.fail(where + " lists a bone that does not exist");
      const std::string name = bone->mName.C_Str();
      const std::string which = where + " bone " + std::to_string(k) + " ('" + name + "')";
      const Eigen::Matrix4d offset = toEigen(bone->mOffsetMatrix);
      if (!isFinite(offset)) s.fail(which + " has a non-finite offset matrix");
      const Eigen::Matrix4d ibm = offset * meshGlobalInverse;
      auto [it, added] = boneOf.try_emplace(name, static_cast<int>(skin.names.size()));
      if (added) {
        const auto node = nodes.byName.find(name);
        if (node == nodes.byName.end()) s.fail(which + " has no node of its name in the node hierarchy");
        skin.names.push_back(name);
        skin.joints.push_back(node->second);
        skin.inverseBind.push_back(ibm);
      } else {
        const Eigen::Matrix4d& known = skin.inverseBind[it->second];
        worstBindMismatch = std::max(worstBindMismatch,
                                     (known - ibm).cwiseAbs().maxCoeff() / std::max(1.0, known.cwiseAbs().maxCoeff()));
      }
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
        influences.push_back({first + vw.mVertexId, it->second, weight});
      }
    }
  }
  if (skippedFaces > 0)
    s.note(std::to_string(skippedFaces) + " points and lines of the skinned meshes left out (triangles only)");
  if (degenerate > 0)
    s.note(std::to_string(degenerate) + " degenerate triangles (a vertex repeated) left out of the skinned mesh");
  if (unplaced > 0) s.note(std::to_string(unplaced) + " skinned meshes are in no node; read at the origin");
  if (worstBindMismatch > 1e-5)
    s.note("skinned meshes disagree on a bone's bind pose (relative difference " + std::to_string(worstBindMismatch) +
           "); the first mesh's is used");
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
    const Eigen::Matrix3d B = ibm.topLeftCorner<3, 3>();
    if (!(std::abs(B.determinant()) > 1e-12 * std::pow(std::max(1e-300, B.cwiseAbs().maxCoeff()), 3)))
      s.fail(which + " is not invertible");
    const Eigen::Matrix3d bindLinear = B.inverse();
    skin.heads.row(k) = (-bindLinear * ibm.topRightCorner<3, 1>()).transpose();
    const Eigen::Vector3d y = bindLinear.col(1);
    skin.axisY[k] = y.norm() > 0 ? Eigen::Vector3d(y.normalized()) : Eigen::Vector3d::UnitY();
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
                                          const Skeleton& skeleton) {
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
  if (unknownNodes > 0)
    s.note(std::to_string(unknownNodes) + " animation channels name no node of the hierarchy; ignored");
  if (meshChannels > 0) s.note(std::to_string(meshChannels) + " mesh and morph animation channels ignored");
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
void probeInChild(const Source& s) {
  const pid_t pid = ::fork();
  if (pid < 0) return;  // no child: read in-process, unguarded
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
  // Some malformed files make Assimp loop; the child gets SKINNING_ASSIMP_TIMEOUT seconds (default 60).
  double limit = 60;
  if (const char* env = std::getenv("SKINNING_ASSIMP_TIMEOUT")) limit = std::max(0.1, std::atof(env));
  int status = 0;
  for (double waited = 0;; waited += 0.005) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) return;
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

  // 2. Skinned meshes, skin and weights.
  SkinData skin;
  MeshData mesh;
  readSkinnedMeshes(s, scene, nodes, skin, mesh);
  Character character;
  character.directory = path;
  character.skeleton = buildSkeleton(s, skin, nodes, mesh.mesh.V);
  normalizeWeights(s, mesh.mesh.V, skin.heads, mesh.weights);
  character.weights = std::move(mesh.weights);
  character.mesh = std::move(mesh.mesh);

  // 3. Clips and names.
  character.clips = readAnimations(s, scene, nodes, hierarchy, skin, character.skeleton);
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
