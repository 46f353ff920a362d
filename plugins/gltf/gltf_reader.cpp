#include "gltf_reader.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "gltf_accessors.h"
#include "gltf_preflight.h"
#include "skinning/error.h"
#include "skinning/mesh.h"
#include "skinning/node_animation.h"
#include "skinning/rotation.h"
#include "skinning/skin_import.h"

namespace skinning::plugins {
namespace {

namespace fs = std::filesystem;
using gltf::AccessorUse;
using gltf::IntegerValues;
using gltf::readAccessor;
using gltf::RowMatrixXd;

// Rows whose weights sum this far from 1 are reported when renormalized (exporters round weights to 8 or 16 bits).
constexpr double kWeightSumTolerance = 1e-3;
// Weights this far below zero are float noise and read as 0; more negative ones are an error.
constexpr double kNegativeWeightNoise = 1e-6;

// Everything the steps below share: the file name for messages and the parsed model.
struct Source {
  std::string file;
  std::string folder;  // the file's folder, where external images and buffers are
  tinygltf::Model model;

  [[noreturn]] void fail(const std::string& problem) const { throw FileError(file, 0, problem); }
  void note(const std::string& finding) const { warn(file + ": " + finding); }

  std::string nodeName(int n) const {
    const std::string& name = model.nodes[n].name;
    return "node " + std::to_string(n) + (name.empty() ? "" : " ('" + name + "')");
  }
  std::string materialName(int m) const {
    const std::string& name = model.materials[static_cast<std::size_t>(m)].name;
    return "material " + std::to_string(m) + (name.empty() ? "" : " ('" + name + "')");
  }
  std::string imageName(int i) const {
    const std::string& name = model.images[static_cast<std::size_t>(i)].name;
    return "image " + std::to_string(i) + (name.empty() ? "" : " ('" + name + "')");
  }
  std::string primitiveName(int mesh, int primitive) const {
    const std::string& name = model.meshes[mesh].name;
    return "mesh " + std::to_string(mesh) + (name.empty() ? "" : " ('" + name + "')") + " primitive " +
           std::to_string(primitive);
  }
};

// Images are never decoded here (hosts decode the base-colour texture): the loader's decode step keeps the encoded
// bytes of images given by a URI (data URI or external file; `as_is` marks them as not decoded). Images in a
// bufferView are left alone: tinygltf hands them over without checking the bufferView's range, so
// encodedImage() reads them with its own checks.
bool keepEncodedImage(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  if (image->bufferView < 0 && bytes != nullptr && size > 0) {
    image->image.assign(bytes, bytes + size);
    image->as_is = true;
  }
  return true;
}

// tinygltf's messages end in newlines and may hold several lines; one line for ours.
std::string oneLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  std::string out;
  for (char c : text) {
    if (c == '\n') {
      out += "; ";
    } else if (c != '\r') {
      out += c;
    }
  }
  return out;
}

// Parses the file with tinygltf (binary when it starts with the GLB magic "glTF", JSON otherwise), after the checks
// of gltf_preflight.h on its bytes, reading buffers only from regular files.
void load(const fs::path& path, Source& source) {
  const gltf::CheckedFile checked = gltf::preflight(path);
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&keepEncodedImage, nullptr);
  loader.SetFsCallbacks(gltf::regularFileCallbacks());
  std::string error, warnings;
  bool ok = false;
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  const std::string folder = (ec ? path : absolute).parent_path().string();
  source.folder = folder;
  const auto length = static_cast<unsigned int>(checked.bytes.size());
  try {
    ok = checked.binary
             ? loader.LoadBinaryFromMemory(&source.model, &error, &warnings, checked.bytes.data(), length, folder)
             : loader.LoadASCIIFromString(&source.model, &error, &warnings,
                                          reinterpret_cast<const char*>(checked.bytes.data()), length, folder);
  } catch (const std::exception& e) {
    source.fail(std::string("tinygltf failed: ") + e.what());
  }
  if (!ok) {
    const std::string why = oneLine(error.empty() ? warnings : error);
    source.fail(std::string("tinygltf cannot load it as glTF ") + (checked.binary ? "binary (GLB)" : "JSON") + ": " +
                (why.empty() ? "no reason given" : why));
  }
  if (!warnings.empty()) source.note("tinygltf: " + oneLine(warnings));
}

// Parent of every node (-1 for roots) from the children lists; a node listed twice, a child that does not exist
// and cycles are errors.
std::vector<int> nodeParents(const Source& s) {
  const int N = static_cast<int>(s.model.nodes.size());
  std::vector<int> parent(N, -1);
  for (int n = 0; n < N; ++n) {
    for (int c : s.model.nodes[n].children) {
      if (c < 0 || c >= N)
        s.fail(s.nodeName(n) + " lists child " + std::to_string(c) + ", but the file has " + std::to_string(N) +
               " nodes");
      if (c == n) s.fail(s.nodeName(n) + " lists itself as a child");
      if (parent[c] >= 0)
        s.fail(s.nodeName(c) + " is a child of both node " + std::to_string(parent[c]) + " and node " +
               std::to_string(n));
      parent[c] = n;
    }
  }
  std::vector<int> state(N, 0);  // 0 unvisited, 1 on the current path, 2 done
  for (int start = 0; start < N; ++start) {
    std::vector<int> path;
    int n = start;
    while (n >= 0 && state[n] == 0) {
      state[n] = 1;
      path.push_back(n);
      n = parent[n];
    }
    if (n >= 0 && state[n] == 1) s.fail("the node hierarchy has a cycle through " + s.nodeName(n));
    for (int p : path) state[p] = 2;
  }
  return parent;
}

void checkFinite(const Source& s, const std::vector<double>& values, const std::string& what) {
  for (double v : values)
    if (!std::isfinite(v)) s.fail(what + " is not finite");
}

// The node's default local transform: its translation / rotation / scale, or its matrix decomposed into T * R * S.
NodeTransform restTransform(const Source& s, int n) {
  const tinygltf::Node& node = s.model.nodes[n];
  const std::string where = s.nodeName(n);
  NodeTransform t;
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16)
      s.fail(where + " has a matrix of " + std::to_string(node.matrix.size()) + " numbers (16 expected)");
    checkFinite(s, node.matrix, where + "'s matrix");
    Eigen::Matrix4d M;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) M(r, c) = node.matrix[4 * c + r];  // glTF matrices are column-major
    const Eigen::Matrix3d A = M.topLeftCorner<3, 3>();
    t.translation = M.topRightCorner<3, 1>();
    t.scale = A.colwise().norm().transpose();
    if (A.determinant() < 0) t.scale.x() = -t.scale.x();
    if ((t.scale.array().abs() > 0).all()) {
      t.rotation = rotationOfPolarDecomposition(A * t.scale.cwiseInverse().asDiagonal());
    }
    const double error = (t.matrix() - M).cwiseAbs().maxCoeff();
    if (error > 1e-5 * std::max(1.0, M.cwiseAbs().maxCoeff()))
      s.note(where +
             "'s matrix is not translation * rotation * scale (shear, projection or a zero scale); "
             "approximated with error " +
             std::to_string(error));
    return t;
  }
  if (!node.translation.empty()) {
    if (node.translation.size() != 3)
      s.fail(where + " has a translation of " + std::to_string(node.translation.size()) + " numbers (3 expected)");
    checkFinite(s, node.translation, where + "'s translation");
    t.translation = Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]);
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4)
      s.fail(where + " has a rotation of " + std::to_string(node.rotation.size()) + " numbers (4 expected)");
    checkFinite(s, node.rotation, where + "'s rotation");
    const Eigen::Quaterniond q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    if (!(q.norm() > 1e-12)) s.fail(where + " has a zero rotation quaternion");
    t.rotation = q.normalized();
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3)
      s.fail(where + " has a scale of " + std::to_string(node.scale.size()) + " numbers (3 expected)");
    checkFinite(s, node.scale, where + "'s scale");
    t.scale = Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]);
  }
  return t;
}

// The skin's joints and their inverse bind matrices.
struct SkinData {
  int index = -1;
  std::vector<int> joints;                   // K nodes: joint k of the skin is node joints[k]
  std::vector<Eigen::Matrix4d> inverseBind;  // K
};

std::string skinName(const Source& s, int skinIndex) {
  const std::string& name = s.model.skins[skinIndex].name;
  return "skin " + std::to_string(skinIndex) + (name.empty() ? "" : " ('" + name + "')");
}

SkinData readSkin(const Source& s, int skinIndex) {
  const tinygltf::Skin& skin = s.model.skins[skinIndex];
  const std::string where = skinName(s, skinIndex);
  SkinData d;
  d.index = skinIndex;
  d.joints = skin.joints;
  const int K = static_cast<int>(d.joints.size());
  const int N = static_cast<int>(s.model.nodes.size());
  if (K == 0) s.fail(where + " has no joints");
  std::vector<int> boneOf(N, -1);
  for (int k = 0; k < K; ++k) {
    const int n = d.joints[k];
    if (n < 0 || n >= N)
      s.fail(where + " joint " + std::to_string(k) + " is node " + std::to_string(n) + ", but the file has " +
             std::to_string(N) + " nodes");
    if (boneOf[n] >= 0)
      s.fail(where + " lists " + s.nodeName(n) + " twice (joints " + std::to_string(boneOf[n]) + " and " +
             std::to_string(k) + ")");
    boneOf[n] = k;
  }
  d.inverseBind.assign(K, Eigen::Matrix4d::Identity());
  if (skin.inverseBindMatrices >= 0) {  // absent: identity for every joint (glTF 2.0, 3.7.3.1)
    const RowMatrixXd m = readAccessor(
        s.model, skin.inverseBindMatrices,
        {"inverseBindMatrices of " + where, {TINYGLTF_TYPE_MAT4}, {TINYGLTF_COMPONENT_TYPE_FLOAT}}, s.file);
    if (m.rows() < K)
      s.fail("inverseBindMatrices of " + where + " (accessor " + std::to_string(skin.inverseBindMatrices) + ") has " +
             std::to_string(m.rows()) + " matrices for " + std::to_string(K) + " joints");
    for (int k = 0; k < K; ++k)
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) d.inverseBind[k](r, c) = m(k, 4 * c + r);
  }
  for (int k = 0; k < K; ++k) {
    const Eigen::Matrix4d& ibm = d.inverseBind[k];
    const std::string which =
        "inverse bind matrix of joint " + std::to_string(k) + " (" + s.nodeName(d.joints[k]) + ") of " + where;
    if ((ibm.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-5)
      s.fail(which + " is not affine (its last row is not 0 0 0 1)");
    const Eigen::Matrix3d A = ibm.topLeftCorner<3, 3>();
    if (!(std::abs(A.determinant()) > 1e-12 * std::pow(std::max(1e-300, A.cwiseAbs().maxCoeff()), 3)))
      s.fail(which + " is not invertible");
  }
  return d;
}

// Inverse of an affine 4 x 4 matrix (last row 0 0 0 1; the caller checked the 3 x 3 part is invertible).
Eigen::Matrix4d affineInverse(const Eigen::Matrix4d& M) {
  Eigen::Matrix4d inv = Eigen::Matrix4d::Identity();
  inv.topLeftCorner<3, 3>() = M.topLeftCorner<3, 3>().inverse();
  inv.topRightCorner<3, 1>() = -inv.topLeftCorner<3, 3>() * M.topRightCorner<3, 1>();
  return inv;
}

// The skeleton's bones: the union of the read skins' joints, each with its inverse bind matrix in the first skin's
// mesh space.
struct Bones {
  std::vector<int> nodes;                    // B joint nodes
  std::vector<Eigen::Matrix4d> inverseBind;  // B
  std::vector<int> skinOf;                   // B: the skin that brought the bone
  std::vector<int> ofNode;                   // N: bone of each node, -1
};

// What merging one skin into the bones gave.
struct SkinMerge {
  std::vector<int> boneOfJoint;                             // K: bone of each joint of the skin
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  // T: v_first = T v_skin
  bool moved = false;                                       // T is not the identity
  int shared = 0, added = 0, firstAdded = -1;
  std::vector<int> sharedWith;  // skins whose bones it shares
};

// Adds the skin's joints not yet in the skeleton. Joints already there must have the same inverse bind matrix, or
// all be bound in another mesh space: IBM_skin = IBM_bone * T for one T (then v = T v_skin, new joints IBM * T^-1).
SkinMerge mergeSkin(const Source& s, const SkinData& skin, Bones& bones) {
  SkinMerge out;
  const int K = static_cast<int>(skin.joints.size());
  out.boneOfJoint.assign(K, -1);
  int reference = -1;  // a shared joint whose matrices differ
  for (int k = 0; k < K; ++k) {
    const int b = bones.ofNode[skin.joints[k]];
    if (b < 0) continue;
    ++out.shared;
    if (std::find(out.sharedWith.begin(), out.sharedWith.end(), bones.skinOf[b]) == out.sharedWith.end())
      out.sharedWith.push_back(bones.skinOf[b]);
    if (reference < 0 && !sameBindMatrix(bones.inverseBind[b], skin.inverseBind[k])) reference = k;
  }
  if (reference >= 0) {
    // Two candidates: the identity (the same mesh space, one joint bound differently) and the T the first differing
    // joint implies (another mesh space). The one that fits more shared joints names the joint that does not fit.
    const int b = bones.ofNode[skin.joints[reference]];
    const Eigen::Matrix4d T = affineInverse(bones.inverseBind[b]) * skin.inverseBind[reference];
    auto misfits = [&](const Eigen::Matrix4d& candidate) {
      std::vector<int> out;
      for (int k = 0; k < K; ++k) {
        const int c = bones.ofNode[skin.joints[k]];
        if (c >= 0 && !sameBindMatrix(bones.inverseBind[c] * candidate, skin.inverseBind[k])) out.push_back(k);
      }
      return out;
    };
    const std::vector<int> same = misfits(Eigen::Matrix4d::Identity()), moved = misfits(T);
    if (!moved.empty()) {
      const bool sameSpace = same.size() <= moved.size();
      const int k = sameSpace ? same.front() : moved.front();
      const int c = bones.ofNode[skin.joints[k]];
      const std::string A = skinName(s, bones.skinOf[c]), Bname = skinName(s, skin.index);
      s.fail(Bname + " and " + A + " bind joint " + s.nodeName(skin.joints[k]) +
             " differently: its inverse bind matrix is " + matrixText(bones.inverseBind[c]) + " in " + A + " and " +
             matrixText(skin.inverseBind[k]) + " in " + Bname + ", " +
             (sameSpace ? "while " + std::to_string(out.shared - static_cast<int>(same.size())) +
                              " other shared joints have the same matrices in both"
                        : "not " + A + "'s times the transform T = " + matrixText(T) + " that joint " +
                              s.nodeName(skin.joints[reference]) + " implies (IBM_B = IBM_A * T)") +
             "; the skins cannot be one skeleton");
    }
    out.transform = T;
    out.moved = true;
  }
  const Eigen::Matrix4d back = affineInverse(out.transform);
  for (int k = 0; k < K; ++k) {
    const int n = skin.joints[k];
    if (bones.ofNode[n] >= 0) {
      out.boneOfJoint[k] = bones.ofNode[n];
      continue;
    }
    const int b = static_cast<int>(bones.nodes.size());
    if (out.firstAdded < 0) out.firstAdded = b;
    ++out.added;
    bones.nodes.push_back(n);
    bones.inverseBind.push_back(out.moved ? Eigen::Matrix4d(skin.inverseBind[k] * back) : skin.inverseBind[k]);
    bones.skinOf.push_back(skin.index);
    bones.ofNode[n] = b;
    out.boneOfJoint[k] = b;
  }
  return out;
}

// Bind-space heads (translations of inverse(IBM)) and unit +Y axes of the bones.
void bindFrames(const Bones& bones, Eigen::MatrixXd& heads, std::vector<Eigen::Vector3d>& axisY) {
  const int B = static_cast<int>(bones.nodes.size());
  heads.resize(B, 3);
  axisY.resize(B);
  for (int b = 0; b < B; ++b) {
    const Eigen::Matrix4d bind = affineInverse(bones.inverseBind[b]);
    heads.row(b) = bind.topRightCorner<3, 1>().transpose();
    const Eigen::Vector3d y = bind.block<3, 1>(0, 1);
    axisY[b] = y.norm() > 0 ? Eigen::Vector3d(y.normalized()) : Eigen::Vector3d::UnitY();
  }
}

// Appends the triangles of one primitive (vertex indices local to it) to `faces`, offset by `first`.
// Returns the number of degenerate triangles (a vertex repeated) left out.
int triangulate(const Source& s, const std::string& where, int mode, const std::vector<std::uint32_t>& index,
                Eigen::Index first, std::vector<Eigen::Vector3i>& faces) {
  const std::size_t n = index.size();
  int degenerate = 0;
  auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (a == b || b == c || a == c) {
      ++degenerate;
      return;
    }
    faces.emplace_back(static_cast<int>(first + a), static_cast<int>(first + b), static_cast<int>(first + c));
  };
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (n % 3 != 0)
      s.note(where + ": " + std::to_string(n) + " indices is not a multiple of 3; the last " + std::to_string(n % 3) +
             " left out");
    for (std::size_t i = 0; i + 2 < n; i += 3) add(index[i], index[i + 1], index[i + 2]);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    // glTF 2.0, 3.7.2.1: triangle i is (v_i, v_{i+1+i%2}, v_{i+2-i%2}).
    for (std::size_t i = 0; i + 2 < n; ++i) add(index[i], index[i + 1 + i % 2], index[i + 2 - i % 2]);
    degenerate = 0;  // strips join their runs with degenerate triangles on purpose
  } else {
    // TRIANGLE_FAN: triangle i is (v_{i+1}, v_{i+2}, v_0).
    for (std::size_t i = 0; i + 2 < n; ++i) add(index[i + 1], index[i + 2], index[0]);
    degenerate = 0;
  }
  return degenerate;
}

// Index (0, 1, ...) of an attribute named PREFIX_n, or -1.
int setIndex(const std::string& attribute, const std::string& prefix) {
  if (attribute.rfind(prefix, 0) != 0 || attribute.size() == prefix.size()) return -1;
  int n = 0;
  for (std::size_t i = prefix.size(); i < attribute.size(); ++i) {
    if (attribute[i] < '0' || attribute[i] > '9' || n > 100000) return -1;
    n = 10 * n + (attribute[i] - '0');
  }
  return n;
}

// One mesh node as the character reads it: a skinned node's mesh (its skin's joints mapped to bones, its positions
// moved by `transform` into the first skin's mesh space) or a rigid node's (every vertex on one bone, its positions
// placed in bind space by `transform`).
struct MeshUse {
  int node = -1, mesh = -1;
  int skin = -1;                 // -1: rigid
  std::vector<int> boneOfJoint;  // skinned: the bone of each joint of the skin
  int bone = -1;                 // rigid: the bone it follows
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();
  bool identity = true;
  Eigen::Index first = 0, count = 0;  // its vertices (set by readMeshes)
};

// One triangle primitive of a used mesh and the vertices it gave.
struct Piece {
  std::size_t use;
  int primitive;
  Eigen::Index first, count;
};

struct MeshData {
  Mesh mesh;
  std::vector<Piece> pieces;  // in vertex order
  Eigen::MatrixXd weights;    // #V x B, as in the file (normalized later)
  bool hasWeights = false;    // some primitive has a JOINTS_0 / WEIGHTS_0 set, or a rigid mesh is read
};

// Reads every triangle primitive of the used meshes (in this order) into one mesh, with their skin weights.
MeshData readMeshes(const Source& s, std::vector<MeshUse>& uses, int B) {
  MeshData out;
  std::vector<Piece>& pieces = out.pieces;
  std::vector<RowMatrixXd> positions;
  std::vector<Eigen::Vector3i> faces;
  Eigen::Index vertexCount = 0;
  int degenerate = 0;
  bool morphTargets = false;
  std::set<std::pair<int, int>> reported;  // (mesh, primitive) already reported as left out
  for (std::size_t u = 0; u < uses.size(); ++u) {
    MeshUse& use = uses[u];
    use.first = vertexCount;
    const int m = use.mesh;
    const tinygltf::Mesh& mesh = s.model.meshes[m];
    for (int p = 0; p < static_cast<int>(mesh.primitives.size()); ++p) {
      const tinygltf::Primitive& prim = mesh.primitives[p];
      const std::string where = s.primitiveName(m, p);
      const int mode = prim.mode;  // tinygltf gives TRIANGLES when the file has no mode
      if (mode < TINYGLTF_MODE_POINTS || mode > TINYGLTF_MODE_TRIANGLE_FAN)
        s.fail(where + " has mode " + std::to_string(mode) + " (glTF defines 0 to 6)");
      if (mode < TINYGLTF_MODE_TRIANGLES) {
        static const char* kNames[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
        if (reported.insert({m, p}).second) s.note(where + " draws " + kNames[mode] + ", not triangles; left out");
        continue;
      }
      morphTargets = morphTargets || !prim.targets.empty();
      const auto it = prim.attributes.find("POSITION");
      if (it == prim.attributes.end()) s.fail(where + " has no POSITION attribute");
      RowMatrixXd V = readAccessor(
          s.model, it->second, {"POSITION of " + where, {TINYGLTF_TYPE_VEC3}, {TINYGLTF_COMPONENT_TYPE_FLOAT}}, s.file);
      const Eigen::Index count = V.rows();
      if (!use.identity) {
        const Eigen::Matrix3d A = use.transform.topLeftCorner<3, 3>();
        const Eigen::RowVector3d t = use.transform.topRightCorner<3, 1>().transpose();
        V = (V * A.transpose()).rowwise() + t;
      }
      std::vector<std::uint32_t> index;
      if (prim.indices >= 0) {
        const RowMatrixXd I =
            readAccessor(s.model, prim.indices,
                         {"indices of " + where,
                          {TINYGLTF_TYPE_SCALAR},
                          {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT}},
                         s.file);
        index.resize(static_cast<std::size_t>(I.rows()));
        for (Eigen::Index i = 0; i < I.rows(); ++i) {
          if (I(i, 0) >= static_cast<double>(count))
            s.fail("indices of " + where + " (accessor " + std::to_string(prim.indices) + "): index " +
                   std::to_string(static_cast<std::uint64_t>(I(i, 0))) + " at position " + std::to_string(i) +
                   " is beyond the primitive's " + std::to_string(count) + " vertices");
          index[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(I(i, 0));
        }
      } else {
        index.resize(static_cast<std::size_t>(count));
        for (Eigen::Index i = 0; i < count; ++i) index[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(i);
      }
      if (vertexCount + count > std::numeric_limits<int>::max()) s.fail("the character has too many vertices");
      const int dropped = triangulate(s, where, mode, index, vertexCount, faces);
      degenerate += dropped;
      pieces.push_back({u, p, vertexCount, count});
      positions.push_back(std::move(V));
      vertexCount += count;
    }
    use.count = vertexCount - use.first;
  }
  if (morphTargets) s.note("morph targets of the skinned mesh are ignored");
  if (degenerate > 0)
    s.note(std::to_string(degenerate) + " degenerate triangles (a vertex repeated) left out of the skinned mesh");
  if (faces.empty()) s.fail("the skinned mesh has no triangles");

  out.mesh.V.resize(vertexCount, 3);
  for (std::size_t i = 0; i < pieces.size(); ++i)
    out.mesh.V.middleRows(pieces[i].first, pieces[i].count) = positions[i];
  out.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) out.mesh.F.row(static_cast<Eigen::Index>(f)) = faces[f].transpose();
  positions.clear();

  out.weights = Eigen::MatrixXd::Zero(vertexCount, B);
  for (const Piece& piece : pieces) {
    const MeshUse& use = uses[piece.use];
    if (use.skin < 0) {  // rigid: weight 1 on the joint it follows
      out.weights.block(piece.first, use.bone, piece.count, 1).setOnes();
      out.hasWeights = true;
      continue;
    }
    const int K = static_cast<int>(use.boneOfJoint.size());
    const tinygltf::Primitive& prim = s.model.meshes[use.mesh].primitives[piece.primitive];
    const std::string where = s.primitiveName(use.mesh, piece.primitive);
    std::map<int, std::pair<int, int>> sets;  // n -> (JOINTS_n accessor, WEIGHTS_n accessor)
    for (const auto& [name, accessor] : prim.attributes) {
      if (const int n = setIndex(name, "JOINTS_"); n >= 0) {
        sets.try_emplace(n, -1, -1).first->second.first = accessor;
      } else if (const int w = setIndex(name, "WEIGHTS_"); w >= 0) {
        sets.try_emplace(w, -1, -1).first->second.second = accessor;
      }
    }
    for (const auto& [n, pair] : sets) {
      const std::string set = std::to_string(n);
      if (pair.first < 0) s.fail(where + " has WEIGHTS_" + set + " but no JOINTS_" + set);
      if (pair.second < 0) s.fail(where + " has JOINTS_" + set + " but no WEIGHTS_" + set);
      const std::string jointsName = "JOINTS_" + set + " of " + where;
      const std::string weightsName = "WEIGHTS_" + set + " of " + where;
      const RowMatrixXd J =
          readAccessor(s.model, pair.first,
                       {jointsName,
                        {TINYGLTF_TYPE_VEC4},
                        {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT}},
                       s.file);
      const RowMatrixXd W = readAccessor(s.model, pair.second,
                                         {weightsName,
                                          {TINYGLTF_TYPE_VEC4},
                                          {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                                          IntegerValues::kNormalized},
                                         s.file);
      if (J.rows() != piece.count || W.rows() != piece.count)
        s.fail(where + ": JOINTS_" + set + " has " + std::to_string(J.rows()) + " and WEIGHTS_" + set + " " +
               std::to_string(W.rows()) + " elements for " + std::to_string(piece.count) + " vertices");
      for (Eigen::Index i = 0; i < piece.count; ++i) {
        for (int c = 0; c < 4; ++c) {
          const double joint = J(i, c);
          double w = W(i, c);
          if (joint >= K)
            s.fail(jointsName + " (accessor " + std::to_string(pair.first) + "): vertex " + std::to_string(i) +
                   " names joint " + std::to_string(static_cast<long long>(joint)) + ", but " + skinName(s, use.skin) +
                   " has " + std::to_string(K) + " joints");
          if (w < 0) {
            if (w < -kNegativeWeightNoise)
              s.fail(weightsName + " (accessor " + std::to_string(pair.second) + "): vertex " + std::to_string(i) +
                     " has the negative weight " + std::to_string(w));
            w = 0;
          }
          out.weights(piece.first + i, use.boneOfJoint[static_cast<std::size_t>(joint)]) += w;
        }
      }
      out.hasWeights = true;
    }
  }
  return out;
}

// The base-colour texture a primitive's material names (glTF pbrMetallicRoughness.baseColorTexture).
struct BaseColor {
  int material = -1;  // -1: no material
  int texture = -1;   // -1: none
  int texCoord = 0;   // its TEXCOORD_n set
};

BaseColor baseColorOf(const Source& s, int mesh, int primitive) {
  const tinygltf::Primitive& prim = s.model.meshes[mesh].primitives[primitive];
  BaseColor b;
  if (prim.material < 0) return b;
  if (prim.material >= static_cast<int>(s.model.materials.size()))
    s.fail(s.primitiveName(mesh, primitive) + " names material " + std::to_string(prim.material) +
           ", but the file has " + std::to_string(s.model.materials.size()));
  b.material = prim.material;
  const tinygltf::TextureInfo& info = s.model.materials[prim.material].pbrMetallicRoughness.baseColorTexture;
  if (info.index < 0) return b;
  if (info.index >= static_cast<int>(s.model.textures.size()))
    s.fail(s.materialName(prim.material) + "'s baseColorTexture names texture " + std::to_string(info.index) +
           ", but the file has " + std::to_string(s.model.textures.size()));
  if (info.texCoord < 0)
    s.fail(s.materialName(prim.material) + "'s baseColorTexture has texCoord " + std::to_string(info.texCoord));
  b.texture = info.index;
  b.texCoord = info.texCoord;
  return b;
}

// The encoded bytes of image i: kept from its URI by keepEncodedImage, or read from its bufferView (every index
// and byte range checked). Empty bytes with `why` set when there are none (an external file that could not be read).
EncodedImage encodedImage(const Source& s, int i, std::string& why) {
  const tinygltf::Image& image = s.model.images[static_cast<std::size_t>(i)];
  EncodedImage out;
  out.name = s.imageName(i);
  out.mimeType = image.mimeType;
  if (image.bufferView >= 0) {
    const auto& views = s.model.bufferViews;
    if (image.bufferView >= static_cast<int>(views.size()))
      s.fail(out.name + " names bufferView " + std::to_string(image.bufferView) + ", but the file has " +
             std::to_string(views.size()));
    const tinygltf::BufferView& view = views[static_cast<std::size_t>(image.bufferView)];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(s.model.buffers.size()))
      s.fail(out.name + ": bufferView " + std::to_string(image.bufferView) + " names buffer " +
             std::to_string(view.buffer) + ", but the file has " + std::to_string(s.model.buffers.size()));
    const std::vector<unsigned char>& data = s.model.buffers[static_cast<std::size_t>(view.buffer)].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
      s.fail(out.name + ": bufferView " + std::to_string(image.bufferView) + " (bytes " +
             std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) + ") lies beyond buffer " +
             std::to_string(view.buffer) + "'s " + std::to_string(data.size()) + " bytes");
    const auto begin = data.begin() + static_cast<std::ptrdiff_t>(view.byteOffset);
    out.encoded.assign(begin, begin + static_cast<std::ptrdiff_t>(view.byteLength));
  } else {
    out.encoded = image.image;
    if (!image.uri.empty() && image.uri.rfind("data:", 0) != 0) out.file = fs::path(s.folder) / image.uri;
    if (out.encoded.empty())
      why = out.file.empty() ? "it holds no bytes" : "its file '" + out.file.string() + "' could not be read";
  }
  if (out.encoded.empty() && why.empty()) why = "it holds no bytes";
  if (out.mimeType.empty()) out.mimeType = imageMimeType(out.encoded);
  return out;
}

// Texture coordinates and the base-colour texture of the read primitives, and what became of the file's materials,
// textures, images and the vertex attributes the character does not use (added to `parts`).
// Inputs: the uses and pieces readMeshes read (pieces in vertex order), the vertex count. Outputs: #V x 2
// coordinates when every piece has the TEXCOORD_n set its base colour uses (TEXCOORD_0 without one), as in the
// file; the first base-colour texture whose image has bytes.
struct Surface {
  std::optional<Eigen::MatrixXd> textureCoordinates;
  std::optional<EncodedImage> baseColorTexture;
};

Surface readSurface(const Source& s, const std::vector<MeshUse>& uses, const std::vector<Piece>& pieces,
                    Eigen::Index vertexCount, std::vector<ImportedPart>& parts) {
  Surface out;
  const tinygltf::Model& model = s.model;
  std::vector<BaseColor> bases;
  std::vector<int> materialOrder, textureOrder;
  for (const Piece& piece : pieces) {
    bases.push_back(baseColorOf(s, uses[piece.use].mesh, piece.primitive));
    const BaseColor& b = bases.back();
    if (b.material >= 0 && std::find(materialOrder.begin(), materialOrder.end(), b.material) == materialOrder.end())
      materialOrder.push_back(b.material);
    if (b.texture >= 0 && std::find(textureOrder.begin(), textureOrder.end(), b.texture) == textureOrder.end())
      textureOrder.push_back(b.texture);
  }

  // 1. The base-colour texture: the first one (in vertex order) whose image has bytes.
  int shownImage = -1;
  std::map<int, std::string> textureOutcome;
  for (int t : textureOrder) {
    const int image = model.textures[static_cast<std::size_t>(t)].source;
    std::string why;
    if (image < 0 || image >= static_cast<int>(model.images.size())) {
      why = image < 0 ? "its image is given only by an extension (" +
                            std::to_string(model.textures[static_cast<std::size_t>(t)].extensions.size()) +
                            " extensions), which is not read"
                      : "it names image " + std::to_string(image) + ", but the file has " +
                            std::to_string(model.images.size());
    } else if (shownImage >= 0 && image != shownImage) {
      why = "the character shows one base-colour texture, " + s.imageName(shownImage);
    } else if (shownImage < 0) {
      EncodedImage encoded = encodedImage(s, image, why);
      if (why.empty()) {
        shownImage = image;
        out.baseColorTexture = std::move(encoded);
      }
    }
    textureOutcome[t] = why.empty() ? "the base-colour texture (" + s.imageName(image) + ")" : "not shown: " + why;
  }

  // 2. Texture coordinates: each piece's base-colour set, every vertex or none.
  std::vector<std::string> missing;
  std::set<std::string> readSets;
  std::vector<int> setOf(pieces.size());
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Piece& piece = pieces[i];
    const tinygltf::Primitive& prim = model.meshes[uses[piece.use].mesh].primitives[piece.primitive];
    setOf[i] = bases[i].texture >= 0 ? bases[i].texCoord : 0;
    const std::string name = "TEXCOORD_" + std::to_string(setOf[i]);
    if (prim.attributes.count(name) == 0) missing.push_back(s.primitiveName(uses[piece.use].mesh, piece.primitive));
  }
  if (missing.empty()) {
    Eigen::MatrixXd uv(vertexCount, 2);
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      const Piece& piece = pieces[i];
      const int mesh = uses[piece.use].mesh;
      const std::string name = "TEXCOORD_" + std::to_string(setOf[i]);
      const RowMatrixXd T = readAccessor(model, model.meshes[mesh].primitives[piece.primitive].attributes.at(name),
                                         {name + " of " + s.primitiveName(mesh, piece.primitive),
                                          {TINYGLTF_TYPE_VEC2},
                                          {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                                          IntegerValues::kNormalized},
                                         s.file);
      if (T.rows() != piece.count)
        s.fail(name + " of " + s.primitiveName(mesh, piece.primitive) + " has " + std::to_string(T.rows()) +
               " elements for " + std::to_string(piece.count) + " vertices");
      uv.middleRows(piece.first, piece.count) = T;
      readSets.insert(name);
    }
    std::string sets;
    for (const auto& name : readSets) sets += (sets.empty() ? "" : ", ") + name;
    parts.push_back({sets + " of " + std::to_string(pieces.size()) +
                         (pieces.size() == 1 ? " primitive: " : " primitives: ") + std::to_string(vertexCount) +
                         " vertices",
                     "the texture coordinates of every vertex (as in the file: one vertex per position and UV, seams "
                     "kept)"});
    out.textureCoordinates = std::move(uv);
  } else if (missing.size() < pieces.size()) {
    parts.push_back({"texture coordinates of " + std::to_string(pieces.size() - missing.size()) + " of " +
                         std::to_string(pieces.size()) + " primitives",
                     "not read: " + missing.front() +
                         (missing.size() > 1 ? " and " + std::to_string(missing.size() - 1) + " more have" : " has") +
                         " none (the character has texture coordinates for every vertex or none)"});
  }

  // 3. Vertex attributes the character does not use, counted by name over the read primitives.
  std::map<std::string, int> unused;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Piece& piece = pieces[i];
    for (const auto& [name, accessor] : model.meshes[uses[piece.use].mesh].primitives[piece.primitive].attributes) {
      if (name == "POSITION" || setIndex(name, "JOINTS_") >= 0 || setIndex(name, "WEIGHTS_") >= 0) continue;
      if (out.textureCoordinates && name == "TEXCOORD_" + std::to_string(setOf[i])) continue;
      ++unused[name];
    }
  }
  if (!unused.empty()) {
    std::string list;
    for (const auto& [name, count] : unused)
      list += (list.empty() ? "" : ", ") + name + " (" + std::to_string(count) +
              (count == 1 ? " primitive)" : " primitives)");
    parts.push_back({"attributes " + list,
                     "not read: normals are computed from the deformed surface; tangents, colours and the other "
                     "texture coordinate sets are not used"});
  }

  // 4. Materials, textures and images.
  for (int m : materialOrder) {
    const tinygltf::Material& material = model.materials[static_cast<std::size_t>(m)];
    const int t = material.pbrMetallicRoughness.baseColorTexture.index;
    parts.push_back({s.materialName(m),
                     (t >= 0 ? "base colour: texture " + std::to_string(t) + ", " + textureOutcome[t]
                             : std::string("no base-colour texture")) +
                         "; not read: its colour factors, metallic-roughness, normal, occlusion and emissive maps, "
                         "alpha mode and the texture's sampler (the viewer repeats and filters linearly)"});
  }
  for (int t = 0; t < static_cast<int>(model.textures.size()); ++t)
    if (textureOutcome.count(t) == 0)
      parts.push_back({"texture " + std::to_string(t), "not read: no read primitive's base colour uses it"});
  for (int i = 0; i < static_cast<int>(model.images.size()); ++i) {
    if (i == shownImage) continue;
    parts.push_back({s.imageName(i), "not read: it is not the base-colour texture the character shows"});
  }
  for (int m = 0; m < static_cast<int>(model.materials.size()); ++m)
    if (std::find(materialOrder.begin(), materialOrder.end(), m) == materialOrder.end())
      parts.push_back({s.materialName(m), "not read: no read primitive uses it"});
  return out;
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

// Bones from the merged skins: parents, heads, tails by core's rule (skin_import.h, docs/formats.md).
Skeleton buildSkeleton(const Source& s, const Bones& bones, const std::vector<int>& nodeParent,
                       const Eigen::MatrixXd& V, Eigen::MatrixXd& heads) {
  std::vector<Eigen::Vector3d> axisY;
  bindFrames(bones, heads, axisY);
  try {
    return skeletonFromJoints(heads, axisY, bones.nodes, nodeParent, V);
  } catch (const Error& error) {
    s.fail(std::string("the skeleton of the skins: ") + error.what());
  }
}

Interpolation interpolationOf(const Source& s, const std::string& name, const std::string& where) {
  if (name == "LINEAR" || name.empty()) return Interpolation::Linear;
  if (name == "STEP") return Interpolation::Step;
  if (name == "CUBICSPLINE") return Interpolation::CubicSpline;
  s.fail(where + " has the interpolation '" + name + "' (LINEAR, STEP or CUBICSPLINE expected)");
}

// Key times of a sampler: finite (checked by the accessor) and increasing. Keys at the same time as the one before
// are dropped (the later wins) and counted in `repeated`; `keep` lists the keys kept.
std::vector<double> keyTimes(const Source& s, const RowMatrixXd& input, const std::string& where,
                             std::vector<std::size_t>& keep, int& repeated) {
  std::vector<double> times;
  keep.clear();
  if (input.rows() == 0) s.fail(where + " has no keys");
  for (Eigen::Index k = 0; k < input.rows(); ++k) {
    const double t = input(k, 0);
    if (!times.empty() && t < times.back())
      s.fail(where + ": key times decrease at key " + std::to_string(k) + " (" + std::to_string(t) + " after " +
             std::to_string(times.back()) + ")");
    if (!times.empty() && t == times.back()) {
      times.back() = t;
      keep.back() = static_cast<std::size_t>(k);
      ++repeated;
      continue;
    }
    times.push_back(t);
    keep.push_back(static_cast<std::size_t>(k));
  }
  return times;
}

std::vector<AnimationClip> readAnimations(const Source& s, const NodeHierarchy& nodes, const Bones& bones,
                                          const Skeleton& skeleton, std::vector<ImportedPart>& parts) {
  const int N = static_cast<int>(nodes.parent.size());
  std::vector<AnimationClip> clips;
  std::set<std::string> names;
  int morphChannels = 0, otherChannels = 0, repeatedKeys = 0;
  for (int a = 0; a < static_cast<int>(s.model.animations.size()); ++a) {
    const tinygltf::Animation& animation = s.model.animations[a];
    std::string name = animation.name.empty() ? "animation " + std::to_string(a) : animation.name;
    if (names.count(name)) name += " (animation " + std::to_string(a) + ")";
    names.insert(name);
    const std::string clipName =
        "animation " + std::to_string(a) + (animation.name.empty() ? "" : " ('" + animation.name + "')");
    std::vector<NodeTracks> tracks(N);
    std::vector<std::array<bool, 3>> animated(N, {false, false, false});
    for (int c = 0; c < static_cast<int>(animation.channels.size()); ++c) {
      const tinygltf::AnimationChannel& channel = animation.channels[c];
      const std::string where = clipName + " channel " + std::to_string(c);
      const std::string& path = channel.target_path;
      if (path == "weights") {
        ++morphChannels;
        continue;
      }
      const int property = path == "translation" ? 0 : path == "rotation" ? 1 : path == "scale" ? 2 : -1;
      if (property < 0 || channel.target_node < 0) {
        ++otherChannels;
        continue;
      }
      if (channel.target_node >= N)
        s.fail(where + " targets node " + std::to_string(channel.target_node) + ", but the file has " +
               std::to_string(N) + " nodes");
      if (channel.sampler < 0 || channel.sampler >= static_cast<int>(animation.samplers.size()))
        s.fail(where + " names sampler " + std::to_string(channel.sampler) + ", but the animation has " +
               std::to_string(animation.samplers.size()));
      const tinygltf::AnimationSampler& sampler = animation.samplers[channel.sampler];
      const std::string samplerName = clipName + " sampler " + std::to_string(channel.sampler);
      const Interpolation interpolation = interpolationOf(s, sampler.interpolation, samplerName);
      const RowMatrixXd input =
          readAccessor(s.model, sampler.input,
                       {"input of " + samplerName, {TINYGLTF_TYPE_SCALAR}, {TINYGLTF_COMPONENT_TYPE_FLOAT}}, s.file);
      std::vector<std::size_t> keep;
      std::vector<double> times = keyTimes(s, input, "input of " + samplerName, keep, repeatedKeys);
      AccessorUse use{"output of " + samplerName, {TINYGLTF_TYPE_VEC3}, {TINYGLTF_COMPONENT_TYPE_FLOAT}};
      if (property == 1) {
        use.types = {TINYGLTF_TYPE_VEC4};
        use.componentTypes = {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};
        use.integers = IntegerValues::kNormalized;
      }
      const RowMatrixXd output = readAccessor(s.model, sampler.output, use, s.file);
      const std::size_t perKey = interpolation == Interpolation::CubicSpline ? 3 : 1;
      if (static_cast<std::size_t>(output.rows()) != perKey * static_cast<std::size_t>(input.rows()))
        s.fail("output of " + samplerName + " has " + std::to_string(output.rows()) + " values for " +
               std::to_string(input.rows()) + " key times (" + std::to_string(perKey) + " per key expected)");
      const std::string node = s.nodeName(channel.target_node);
      if (animated[channel.target_node][property])
        s.note(clipName + " animates the " + path + " of " + node + " twice; the later channel wins");
      animated[channel.target_node][property] = true;
      NodeTracks& track = tracks[channel.target_node];
      if (property == 1) {
        KeyTrack<Eigen::Quaterniond>& t = track.rotation;
        t = {};
        t.times = times;
        t.interpolation = interpolation;
        for (std::size_t k : keep) {
          for (std::size_t j = 0; j < perKey; ++j) {
            const auto row = output.row(static_cast<Eigen::Index>(perKey * k + j));
            const Eigen::Quaterniond q(row(3), row(0), row(1), row(2));
            const bool value = perKey == 1 || j == 1;
            if (value && !(q.norm() > 1e-6))
              s.fail("output of " + samplerName + ": rotation key " + std::to_string(k) + " is a zero quaternion");
            t.values.push_back(q);
          }
        }
      } else {
        KeyTrack<Eigen::Vector3d>& t = property == 0 ? track.translation : track.scale;
        t = {};
        t.times = times;
        t.interpolation = interpolation;
        for (std::size_t k : keep)
          for (std::size_t j = 0; j < perKey; ++j)
            t.values.push_back(output.row(static_cast<Eigen::Index>(perKey * k + j)).transpose());
      }
    }
    try {
      clips.push_back(
          {name, std::make_shared<NodeAnimation>(nodes, bones.nodes, bones.inverseBind, skeleton, tracks, name)});
    } catch (const Error& error) {
      s.fail(clipName + ": " + error.what());
    }
  }
  if (morphChannels > 0)
    parts.push_back({"animations: " + std::to_string(morphChannels) + " morph-target weight channels",
                     "ignored: morph targets are not supported"});
  if (otherChannels > 0)
    parts.push_back({"animations: " + std::to_string(otherChannels) +
                         " channels without a node translation, rotation or scale target",
                     "ignored"});
  if (morphChannels > 0)
    s.note(std::to_string(morphChannels) + " morph-target weight channels ignored (morph targets are not supported)");
  if (otherChannels > 0)
    s.note(std::to_string(otherChannels) +
           " animation channels without a node translation, rotation or scale "
           "target ignored");
  if (repeatedKeys > 0)
    s.note(std::to_string(repeatedKeys) +
           " animation keys at the same time as the key before were dropped "
           "(the later key kept)");
  return clips;
}

// K bone names from the joint nodes; empty and repeated names become "joint N".
std::vector<std::string> boneNames(const Source& s, const std::vector<int>& joints) {
  const int K = static_cast<int>(joints.size());
  std::map<std::string, int> uses;
  for (int n : joints) ++uses[s.model.nodes[n].name];
  std::vector<std::string> names(K);
  std::set<std::string> taken;
  for (int k = 0; k < K; ++k) {
    const std::string& own = s.model.nodes[joints[k]].name;
    if (!own.empty() && uses[own] == 1) {
      names[k] = own;
      taken.insert(own);
    }
  }
  for (int k = 0; k < K; ++k) {
    if (!names[k].empty()) continue;
    std::string candidate = "joint " + std::to_string(k);
    for (int extra = 2; taken.count(candidate); ++extra)
      candidate = "joint " + std::to_string(k) + "_" + std::to_string(extra);
    names[k] = candidate;
    taken.insert(candidate);
  }
  return names;
}

}  // namespace

Character GltfReader::read(const std::filesystem::path& file) {
  try {
    return readCharacter(file);
  } catch (const std::bad_alloc&) {
    throw FileError(file.string(), 0, "out of memory while reading the character");
  }
}

Character GltfReader::readCharacter(const std::filesystem::path& file) {
  Source s;
  s.file = file.string();
  load(file, s);
  const tinygltf::Model& model = s.model;
  const int N = static_cast<int>(model.nodes.size());

  // 1. The skinned nodes (both a mesh and a skin) and their skins, in the order their first node appears.
  std::vector<int> skinOrder;
  for (int n = 0; n < N; ++n) {
    const tinygltf::Node& node = model.nodes[n];
    if (node.mesh >= static_cast<int>(model.meshes.size()) || node.mesh < -1)
      s.fail(s.nodeName(n) + " names mesh " + std::to_string(node.mesh) + ", but the file has " +
             std::to_string(model.meshes.size()));
    if (node.skin >= static_cast<int>(model.skins.size()) || node.skin < -1)
      s.fail(s.nodeName(n) + " names skin " + std::to_string(node.skin) + ", but the file has " +
             std::to_string(model.skins.size()));
    if (node.mesh < 0 || node.skin < 0) continue;
    if (std::find(skinOrder.begin(), skinOrder.end(), node.skin) == skinOrder.end()) skinOrder.push_back(node.skin);
  }
  if (skinOrder.empty())
    s.fail("no skinned mesh (no node has both a mesh and a skin; " + std::to_string(model.meshes.size()) + " meshes, " +
           std::to_string(model.skins.size()) + " skins)");

  // 2. Hierarchy, rest globals, and the skins merged into one skeleton.
  const std::vector<int> nodeParent = nodeParents(s);
  NodeHierarchy nodes;
  nodes.parent = nodeParent;
  nodes.rest.reserve(N);
  nodes.names.reserve(N);
  for (int n = 0; n < N; ++n) {
    nodes.rest.push_back(restTransform(s, n));
    nodes.names.push_back(model.nodes[n].name);
  }
  std::vector<Eigen::Matrix4d> restGlobal(N);
  {
    std::vector<bool> done(N, false);
    for (int start = 0; start < N; ++start) {
      std::vector<int> path;
      for (int n = start; n >= 0 && !done[n]; n = nodeParent[n]) path.push_back(n);
      for (auto it = path.rbegin(); it != path.rend(); ++it) {
        const int n = *it;
        const Eigen::Matrix4d L = nodes.rest[n].matrix();
        restGlobal[n] = nodeParent[n] >= 0 ? Eigen::Matrix4d(restGlobal[nodeParent[n]] * L) : L;
        done[n] = true;
      }
    }
  }
  Bones bones;
  bones.ofNode.assign(N, -1);
  std::map<int, SkinMerge> merges;
  for (int skinIndex : skinOrder) merges[skinIndex] = mergeSkin(s, readSkin(s, skinIndex), bones);
  const int B = static_cast<int>(bones.nodes.size());

  // Nodes some animation moves (translation, rotation or scale), with the first such animation.
  std::vector<int> animatedBy(N, -1);
  for (int a = 0; a < static_cast<int>(model.animations.size()); ++a)
    for (const auto& channel : model.animations[a].channels) {
      const std::string& path = channel.target_path;
      if ((path == "translation" || path == "rotation" || path == "scale") && channel.target_node >= 0 &&
          channel.target_node < N && animatedBy[channel.target_node] < 0)
        animatedBy[channel.target_node] = a;
    }

  // 3. Every mesh node: skinned (each mesh once per skin), rigid below a joint, or not read.
  std::vector<MeshUse> uses;
  std::vector<int> useOfNode(N, -1);              // the use that reads the node's vertices
  std::map<std::pair<int, int>, int> skinnedUse;  // (mesh, skin) -> use
  std::vector<int> unread;
  for (int n = 0; n < N; ++n) {
    const tinygltf::Node& node = model.nodes[n];
    if (node.mesh < 0) continue;
    MeshUse use;
    use.node = n;
    use.mesh = node.mesh;
    if (node.skin >= 0) {
      const auto [it, added] = skinnedUse.try_emplace({node.mesh, node.skin}, static_cast<int>(uses.size()));
      if (!added) {
        useOfNode[n] = it->second;
        continue;
      }
      const SkinMerge& merge = merges.at(node.skin);
      use.skin = node.skin;
      use.boneOfJoint = merge.boneOfJoint;
      use.transform = merge.transform;
      use.identity = !merge.moved;
    } else {
      int joint = n;
      while (joint >= 0 && bones.ofNode[joint] < 0) joint = nodeParent[joint];
      if (joint < 0) {
        unread.push_back(n);
        continue;
      }
      for (int m = n; m != joint; m = nodeParent[m])
        if (animatedBy[m] >= 0) {
          const tinygltf::Animation& animation = model.animations[animatedBy[m]];
          s.fail("mesh " + std::to_string(node.mesh) + " on " + s.nodeName(n) + " hangs below joint " +
                 s.nodeName(joint) + " without a skin, but " + s.nodeName(m) + (m == n ? " itself" : " between them") +
                 " is animated (animation " + std::to_string(animatedBy[m]) +
                 (animation.name.empty() ? "" : " ('" + animation.name + "')") +
                 "): the mesh would not follow the joint rigidly");
        }
      const Eigen::Matrix4d& G = restGlobal[joint];
      if (!(std::abs(G.topLeftCorner<3, 3>().determinant()) > 1e-300))
        s.fail("mesh " + std::to_string(node.mesh) + " on " + s.nodeName(n) + " follows joint " + s.nodeName(joint) +
               ", whose rest transform is not invertible");
      use.bone = bones.ofNode[joint];
      // v_bind = IBM_j^-1 * G_j(rest)^-1 * G_n(rest) * v: LBS with weight 1 on j gives G_j(t) G_j(rest)^-1 G_n(rest) v,
      // which is G_n(t) v while the nodes from j down to n are not animated.
      use.transform = affineInverse(bones.inverseBind[use.bone]) * affineInverse(G) * restGlobal[n];
      use.identity = false;
    }
    useOfNode[n] = static_cast<int>(uses.size());
    uses.push_back(std::move(use));
  }
  MeshData mesh = readMeshes(s, uses, B);

  Character character;
  character.directory = file;
  Eigen::MatrixXd heads;
  character.skeleton = buildSkeleton(s, bones, nodeParent, mesh.mesh.V, heads);
  if (mesh.hasWeights) {
    normalizeWeights(s, mesh.mesh.V, heads, mesh.weights);
    character.weights = std::move(mesh.weights);
  } else {
    s.note("the skinned mesh has no JOINTS_0 / WEIGHTS_0: the character comes without skin weights");
  }
  const Eigen::Index vertexCount = mesh.mesh.V.rows();
  character.mesh = std::move(mesh.mesh);

  // 4. What became of every part of the file.
  auto meshName = [&](int m) {
    const std::string& name = model.meshes[m].name;
    return "mesh " + std::to_string(m) + (name.empty() ? "" : " ('" + name + "')");
  };
  auto triangleVertices = [&](int m) {
    std::size_t count = 0;
    for (const auto& prim : model.meshes[m].primitives) {
      if (prim.mode < TINYGLTF_MODE_TRIANGLES) continue;
      const auto it = prim.attributes.find("POSITION");
      if (it != prim.attributes.end() && it->second >= 0 && it->second < static_cast<int>(model.accessors.size()))
        count += model.accessors[it->second].count;
    }
    return count;
  };
  auto range = [](const MeshUse& use) {
    return use.count == 0 ? std::string("no vertices (no triangles)")
                          : "vertices " + std::to_string(use.first) + ".." + std::to_string(use.first + use.count - 1);
  };
  std::set<int> meshesListed;
  for (int n = 0; n < N; ++n) {
    const tinygltf::Node& node = model.nodes[n];
    if (node.mesh < 0) continue;
    ImportedPart part;
    part.part =
        meshName(node.mesh) + " on " + s.nodeName(n) + ": " + std::to_string(triangleVertices(node.mesh)) + " vertices";
    const int u = useOfNode[n];
    if (u < 0) {
      part.outcome = "not read: it does not move with the skeleton (no skin, no joint above it)";
      character.parts.push_back(part);
      continue;
    }
    const MeshUse& use = uses[static_cast<std::size_t>(u)];
    if (use.skin >= 0) {
      part.outcome = "skinned by " + skinName(s, use.skin) +
                     (use.identity ? "" : " (moved into the first skin's mesh space)") + ": " +
                     (use.node == n ? range(use)
                                    : "the " + range(use) + " of " + s.nodeName(use.node) +
                                          " (the same mesh and skin, read once)");
    } else {
      part.outcome = "follows joint " + s.nodeName(bones.nodes[use.bone]) + " rigidly (bone " +
                     std::to_string(use.bone) + ", weight 1): " + range(use);
    }
    character.parts.push_back(part);
    if (!meshesListed.insert(node.mesh).second) continue;
    const tinygltf::Mesh& m = model.meshes[node.mesh];
    for (int p = 0; p < static_cast<int>(m.primitives.size()); ++p) {
      const tinygltf::Primitive& prim = m.primitives[p];
      if (prim.mode < TINYGLTF_MODE_TRIANGLES) {
        static const char* kNames[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
        character.parts.push_back(
            {s.primitiveName(node.mesh, p) + ": " + kNames[prim.mode], "left out: it draws no triangles"});
      }
      if (!prim.targets.empty())
        character.parts.push_back(
            {s.primitiveName(node.mesh, p) + ": " + std::to_string(prim.targets.size()) + " morph targets",
             "ignored: morph targets are not supported (the base shape is read)"});
    }
  }
  const int firstSkin = skinOrder.front();
  for (int k = 0; k < static_cast<int>(model.skins.size()); ++k) {
    ImportedPart part;
    part.part = skinName(s, k) + ": " + std::to_string(model.skins[k].joints.size()) + " joints";
    const auto it = merges.find(k);
    if (it == merges.end()) {
      part.outcome = "not read: no mesh node uses it";
    } else if (k == firstSkin) {
      part.outcome = "the skeleton's first skin: bones 0.." + std::to_string(it->second.added - 1);
    } else {
      const SkinMerge& merge = it->second;
      std::string with;
      for (int other : merge.sharedWith) with += (with.empty() ? "" : ", ") + skinName(s, other);
      const std::string bonesAdded = merge.added == 1 ? "bone " + std::to_string(merge.firstAdded)
                                                      : "bones " + std::to_string(merge.firstAdded) + ".." +
                                                            std::to_string(merge.firstAdded + merge.added - 1);
      const std::string added = merge.added == 0
                                    ? std::string()
                                    : "; " + std::to_string(merge.added) +
                                          (merge.added == 1 ? " more joint as " : " more joints as ") + bonesAdded;
      if (merge.shared == 0) {
        part.outcome = "merged into the skeleton (no joint shared with the skins before it): " + bonesAdded;
      } else if (merge.moved) {
        part.outcome = "merged into the skeleton, bound in another mesh space: its meshes transformed into " +
                       skinName(s, firstSkin) + "'s (" + std::to_string(merge.shared) + " joints shared with " + with +
                       ")" + added;
      } else {
        part.outcome =
            "merged into the skeleton (" +
            (merge.added == 0 && merge.shared == static_cast<int>(merge.boneOfJoint.size())
                 ? "the same joints and inverse bind matrices as " + with
                 : std::to_string(merge.shared) + " joints shared with " + with + ", the same inverse bind matrices") +
            ")" + added;
      }
    }
    character.parts.push_back(part);
  }
  if (!unread.empty()) {
    std::string list;
    for (int n : unread) list += (list.empty() ? "" : ", ") + s.nodeName(n);
    s.note(std::to_string(unread.size()) + " mesh node" + (unread.size() == 1 ? "" : "s") +
           " not read: no skin and no joint above (they do not move with the skeleton): " + list);
  }

  Surface surface = readSurface(s, uses, mesh.pieces, vertexCount, character.parts);
  character.textureCoordinates = std::move(surface.textureCoordinates);
  character.baseColorTexture = std::move(surface.baseColorTexture);

  // 5. Clips and names.
  character.clips = readAnimations(s, nodes, bones, character.skeleton, character.parts);
  character.boneNames = boneNames(s, bones.nodes);
  return character;
}

CharacterReaderInfo GltfReader::info() {
  CharacterReaderInfo info;
  info.name = "gltf";
  info.description = "glTF 2.0 characters (.gltf, .glb): skinned mesh, skin weights, skeleton, every animation clip";
  info.fileExtensions = {".gltf", ".glb"};
  info.create = [](const ParameterSet&) { return std::make_unique<GltfReader>(); };
  return info;
}

}  // namespace skinning::plugins
