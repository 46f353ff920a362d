// The `assimp` reader on generated fixtures: a skinned Collada tube written as XML text here (and, when Debian's
// Assimp can export FBX, the same scene exported to .fbx and read back). The central check: the framework's linear
// blend skinning of the read character equals sum_j w_j (Global_j(t) * Offset_j) v computed in this file from
// Assimp's own aiScene (node globals from mTransformation, keys interpolated here), to 1e-6 of the diagonal.
// Malformed files (truncated, mutated, garbage, empty, missing) give skinning::Error, never a crash.
#include <gtest/gtest.h>

#include <csignal>

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "assimp_reader.h"
#include "deformer_fixtures.h"
#include "scratch_folder.h"
#include "skinning/animation.h"
#include "skinning/character.h"
#include "skinning/error.h"
#include "skinning/mesh.h"
#include "skinning/node_animation.h"

namespace {

using namespace skinning;
using skinning::test::frameworkLbs;
using skinning::test::ScratchFolder;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

void spit(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string numbers(const std::vector<double>& values) {
  std::ostringstream out;
  out.precision(17);
  for (std::size_t i = 0; i < values.size(); ++i) out << (i ? " " : "") << values[i];
  return out.str();
}

// Collada matrices are written row by row.
std::vector<double> rows(const Eigen::Matrix4d& m) {
  std::vector<double> out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out.push_back(m(r, c));
  return out;
}

Eigen::Matrix4d trs(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = q.toRotationMatrix();
  m.topRightCorner<3, 1>() = t;
  return m;
}

Eigen::Quaterniond axisAngle(double degrees, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * kPi / 180.0, axis.normalized()));
}

// The fixture: a tube along +Y (7 rings of 8 vertices, y = 0 ... 3, radius 0.3, 96 triangles) in an Armature
// rotated 20 degrees about Z and moved by (0.2, 0, 0); three joints Root (y = 0), Mid (y = 1), Tip (y = 2) under it.
// The mesh node has the Armature's transform and the skin's bind_shape_matrix is that transform too, so the tube
// sits on its bones. One animation "wave" with matrix keys at 0, 0.5 and 1 s: Root translates and turns about Y,
// Mid turns about Z, Tip turns about X and moves along its bone.
struct Fixture {
  static constexpr int kRings = 7, kSides = 8;
  std::string text;
  int vertexCount = kRings * kSides;
  int faceCount = 2 * (kRings - 1) * kSides;
};

// The tube's weights at height y: hats centered at 0.5 (Root), 1.5 (Mid) and 2.5 (Tip), summing to 1.
void hatWeights(double y, double w[3]) {
  w[0] = w[1] = w[2] = 0;
  if (y <= 0.5) {
    w[0] = 1;
  } else if (y <= 1.5) {
    w[1] = y - 0.5;
    w[0] = 1 - w[1];
  } else if (y <= 2.5) {
    w[2] = y - 1.5;
    w[1] = 1 - w[2];
  } else {
    w[2] = 1;
  }
}

Fixture colladaTube(bool unnormalizedWeights = false) {
  Fixture fx;
  const Eigen::Matrix4d armature = trs(Eigen::Vector3d(0.2, 0, 0), axisAngle(20, Eigen::Vector3d::UnitZ()));
  const std::vector<Eigen::Matrix4d> restLocal = {trs(Eigen::Vector3d(0, 0, 0), Eigen::Quaterniond::Identity()),
                                                  trs(Eigen::Vector3d(0, 1, 0), Eigen::Quaterniond::Identity()),
                                                  trs(Eigen::Vector3d(0, 1, 0), Eigen::Quaterniond::Identity())};
  std::vector<Eigen::Matrix4d> world(3);
  for (int j = 0; j < 3; ++j) world[j] = (j == 0 ? armature : world[j - 1]) * restLocal[j];

  std::vector<double> positions, weightValues;
  std::vector<int> vcount, v;
  for (int r = 0; r < Fixture::kRings; ++r) {
    const double y = 0.5 * r;
    double w[3];
    hatWeights(y, w);
    for (int s = 0; s < Fixture::kSides; ++s) {
      const double a = 2 * kPi * s / Fixture::kSides;
      positions.insert(positions.end(), {0.3 * std::cos(a), y, 0.3 * std::sin(a)});
      int n = 0;
      for (int j = 0; j < 3; ++j) {
        if (w[j] == 0) continue;
        const double scale = unnormalizedWeights && s == 0 ? 0.5 : 1.0;
        v.push_back(j);
        v.push_back(static_cast<int>(weightValues.size()));
        weightValues.push_back(scale * w[j]);
        ++n;
      }
      vcount.push_back(n);
    }
  }
  std::vector<int> triangles;
  for (int r = 0; r + 1 < Fixture::kRings; ++r)
    for (int s = 0; s < Fixture::kSides; ++s) {
      const int a = r * Fixture::kSides + s, b = r * Fixture::kSides + (s + 1) % Fixture::kSides;
      const int c = a + Fixture::kSides, d = b + Fixture::kSides;
      triangles.insert(triangles.end(), {a, c, b, b, c, d});
    }
  std::vector<double> inverseBinds;
  for (int j = 0; j < 3; ++j) {
    const std::vector<double> m = rows(world[j].inverse());
    inverseBinds.insert(inverseBinds.end(), m.begin(), m.end());
  }
  auto ints = [](const std::vector<int>& values) {
    std::string out;
    for (std::size_t i = 0; i < values.size(); ++i) out.append(i ? " " : "").append(std::to_string(values[i]));
    return out;
  };
  // Keys of the three joints' local matrices.
  const std::vector<double> times = {0, 0.5, 1.0};
  std::vector<std::vector<Eigen::Matrix4d>> keys(3);
  for (int k = 0; k < 3; ++k) {
    const double s = times[k];
    keys[0].push_back(
        trs(Eigen::Vector3d(0.3 * s, 0.2 * std::sin(kPi * s), 0.1 * s), axisAngle(50 * s, Eigen::Vector3d::UnitY())));
    keys[1].push_back(trs(Eigen::Vector3d(0, 1, 0), axisAngle(40 * s + 10 * k * k, Eigen::Vector3d(0.2, 0.1, 1))));
    keys[2].push_back(
        trs(Eigen::Vector3d(0, 1 + 0.2 * s, 0), axisAngle(k == 1 ? -25 : 45 * s, Eigen::Vector3d::UnitX())));
  }
  const char* joint[3] = {"Root", "Mid", "Tip"};
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
    << "<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
    << "  <asset><unit name=\"meter\" meter=\"1\"/><up_axis>Y_UP</up_axis></asset>\n"
    << "  <library_geometries>\n"
    << "    <geometry id=\"tube-mesh\" name=\"tube\"><mesh>\n"
    << "      <source id=\"tube-positions\"><float_array id=\"tube-positions-array\" count=\"" << positions.size()
    << "\">" << numbers(positions) << "</float_array>\n"
    << "        <technique_common><accessor source=\"#tube-positions-array\" count=\"" << fx.vertexCount
    << "\" stride=\"3\"><param name=\"X\" type=\"float\"/><param name=\"Y\" type=\"float\"/>"
    << "<param name=\"Z\" type=\"float\"/></accessor></technique_common></source>\n"
    << "      <vertices id=\"tube-vertices\"><input semantic=\"POSITION\" source=\"#tube-positions\"/></vertices>\n"
    << "      <triangles count=\"" << fx.faceCount << "\"><input semantic=\"VERTEX\" source=\"#tube-vertices\" "
    << "offset=\"0\"/><p>" << ints(triangles) << "</p></triangles>\n"
    << "    </mesh></geometry>\n"
    << "  </library_geometries>\n"
    << "  <library_controllers>\n"
    << "    <controller id=\"tube-skin\" name=\"skin\"><skin source=\"#tube-mesh\">\n"
    << "      <bind_shape_matrix>" << numbers(rows(armature)) << "</bind_shape_matrix>\n"
    << "      <source id=\"tube-joints\"><Name_array id=\"tube-joints-array\" count=\"3\">Root Mid Tip</Name_array>\n"
    << "        <technique_common><accessor source=\"#tube-joints-array\" count=\"3\" stride=\"1\">"
    << "<param name=\"JOINT\" type=\"name\"/></accessor></technique_common></source>\n"
    << "      <source id=\"tube-binds\"><float_array id=\"tube-binds-array\" count=\"48\">" << numbers(inverseBinds)
    << "</float_array>\n"
    << "        <technique_common><accessor source=\"#tube-binds-array\" count=\"3\" stride=\"16\">"
    << "<param name=\"TRANSFORM\" type=\"float4x4\"/></accessor></technique_common></source>\n"
    << "      <source id=\"tube-weights\"><float_array id=\"tube-weights-array\" count=\"" << weightValues.size()
    << "\">" << numbers(weightValues) << "</float_array>\n"
    << "        <technique_common><accessor source=\"#tube-weights-array\" count=\"" << weightValues.size()
    << "\" stride=\"1\"><param name=\"WEIGHT\" type=\"float\"/></accessor></technique_common></source>\n"
    << "      <joints><input semantic=\"JOINT\" source=\"#tube-joints\"/>"
    << "<input semantic=\"INV_BIND_MATRIX\" source=\"#tube-binds\"/></joints>\n"
    << "      <vertex_weights count=\"" << fx.vertexCount << "\"><input semantic=\"JOINT\" source=\"#tube-joints\" "
    << "offset=\"0\"/><input semantic=\"WEIGHT\" source=\"#tube-weights\" offset=\"1\"/>\n"
    << "        <vcount>" << ints(vcount) << "</vcount><v>" << ints(v) << "</v></vertex_weights>\n"
    << "    </skin></controller>\n"
    << "  </library_controllers>\n"
    << "  <library_animations>\n"
    << "    <animation id=\"wave\" name=\"wave\">\n";
  for (int j = 0; j < 3; ++j) {
    std::vector<double> out;
    for (const Eigen::Matrix4d& m : keys[j]) {
      const std::vector<double> r = rows(m);
      out.insert(out.end(), r.begin(), r.end());
    }
    const std::string id = std::string(joint[j]) + "-anim";
    x << "      <animation id=\"" << id << "\">\n"
      << "        <source id=\"" << id << "-in\"><float_array id=\"" << id << "-in-array\" count=\"3\">"
      << numbers(times) << "</float_array><technique_common><accessor source=\"#" << id
      << "-in-array\" count=\"3\" stride=\"1\"><param name=\"TIME\" type=\"float\"/></accessor></technique_common>"
      << "</source>\n"
      << "        <source id=\"" << id << "-out\"><float_array id=\"" << id << "-out-array\" count=\"48\">"
      << numbers(out) << "</float_array><technique_common><accessor source=\"#" << id
      << "-out-array\" count=\"3\" stride=\"16\"><param name=\"TRANSFORM\" type=\"float4x4\"/></accessor>"
      << "</technique_common></source>\n"
      << "        <source id=\"" << id << "-interp\"><Name_array id=\"" << id << "-interp-array\" count=\"3\">"
      << "LINEAR LINEAR LINEAR</Name_array><technique_common><accessor source=\"#" << id
      << "-interp-array\" count=\"3\" stride=\"1\"><param name=\"INTERPOLATION\" type=\"name\"/></accessor>"
      << "</technique_common></source>\n"
      << "        <sampler id=\"" << id << "-sampler\"><input semantic=\"INPUT\" source=\"#" << id << "-in\"/>"
      << "<input semantic=\"OUTPUT\" source=\"#" << id << "-out\"/><input semantic=\"INTERPOLATION\" source=\"#" << id
      << "-interp\"/></sampler>\n"
      << "        <channel source=\"#" << id << "-sampler\" target=\"" << joint[j] << "/transform\"/>\n"
      << "      </animation>\n";
  }
  x << "    </animation>\n"
    << "  </library_animations>\n"
    << "  <library_visual_scenes><visual_scene id=\"Scene\" name=\"Scene\">\n"
    << "    <node id=\"Armature\" name=\"Armature\" type=\"NODE\"><matrix sid=\"transform\">" << numbers(rows(armature))
    << "</matrix>\n";
  for (int j = 0; j < 3; ++j)
    x << "      <node id=\"" << joint[j] << "\" name=\"" << joint[j] << "\" sid=\"" << joint[j]
      << "\" type=\"JOINT\"><matrix sid=\"transform\">" << numbers(rows(restLocal[j])) << "</matrix>\n";
  x << "      </node></node></node>\n"
    << "    </node>\n"
    << "    <node id=\"Tube\" name=\"Tube\" type=\"NODE\"><matrix sid=\"transform\">" << numbers(rows(armature))
    << "</matrix>\n"
    << "      <instance_controller url=\"#tube-skin\"><skeleton>#Root</skeleton></instance_controller>\n"
    << "    </node>\n"
    << "  </visual_scene></library_visual_scenes>\n"
    << "  <scene><instance_visual_scene url=\"#Scene\"/></scene>\n"
    << "</COLLADA>\n";
  fx.text = x.str();
  return fx;
}

// ---- The reference: Assimp's own scene, skinned by code written here. -------------------------------------------

Eigen::Matrix4d toEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out(r, c) = m[r][c];
  return out;
}

// Reads the file with the reader's settings; the importer owns the scene.
const aiScene* importScene(Assimp::Importer& importer, const fs::path& file) {
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_REMOVE_EMPTY_BONES, false);
  return importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_ValidateDataStructure);
}

template <class Key>
std::pair<std::size_t, double> bracket(const Key* keys, unsigned n, double ticks) {
  if (ticks <= keys[0].mTime) return {0, 0.0};
  for (unsigned k = 0; k + 1 < n; ++k)
    if (ticks < keys[k + 1].mTime) return {k, (ticks - keys[k].mTime) / (keys[k + 1].mTime - keys[k].mTime)};
  return {n - 1, 0.0};
}

Eigen::Vector3d vec(const aiVector3D& v) { return Eigen::Vector3d(v.x, v.y, v.z); }

template <class Key>
Eigen::Vector3d lerpKeys(const Key* keys, unsigned n, double ticks) {
  const auto [k, f] = bracket(keys, n, ticks);
  if (k + 1 >= n || f == 0) return vec(keys[k].mValue);
  return (1 - f) * vec(keys[k].mValue) + f * vec(keys[k + 1].mValue);
}

Eigen::Quaterniond slerpKeys(const aiQuatKey* keys, unsigned n, double ticks) {
  auto q = [&](std::size_t k) {
    const aiQuaternion& v = keys[k].mValue;
    return Eigen::Quaterniond(v.w, v.x, v.y, v.z).normalized();
  };
  const auto [k, f] = bracket(keys, n, ticks);
  if (k + 1 >= n || f == 0) return q(k);
  return q(k).slerp(f, q(k + 1));  // Eigen takes the shorter arc, as Assimp does
}

// Globals of every node at `fileSeconds` of animation a (-1: rest), by name.
void nodeGlobals(const aiScene* scene, int a, double fileSeconds, const aiNode* node, const Eigen::Matrix4d& parent,
                 std::map<std::string, Eigen::Matrix4d>& out) {
  Eigen::Matrix4d local = toEigen(node->mTransformation);
  if (a >= 0) {
    const aiAnimation* anim = scene->mAnimations[a];
    const double tps = anim->mTicksPerSecond > 0 ? anim->mTicksPerSecond : 25.0;
    const double ticks = fileSeconds * tps;
    for (unsigned c = 0; c < anim->mNumChannels; ++c) {
      const aiNodeAnim* ch = anim->mChannels[c];
      if (std::string(ch->mNodeName.C_Str()) != node->mName.C_Str()) continue;
      aiVector3D s, t;
      aiQuaternion r;
      node->mTransformation.Decompose(s, r, t);
      const Eigen::Vector3d T =
          ch->mNumPositionKeys ? lerpKeys(ch->mPositionKeys, ch->mNumPositionKeys, ticks) : vec(t);
      const Eigen::Vector3d S = ch->mNumScalingKeys ? lerpKeys(ch->mScalingKeys, ch->mNumScalingKeys, ticks) : vec(s);
      const Eigen::Quaterniond R = ch->mNumRotationKeys ? slerpKeys(ch->mRotationKeys, ch->mNumRotationKeys, ticks)
                                                        : Eigen::Quaterniond(r.w, r.x, r.y, r.z);
      local.setIdentity();
      local.topLeftCorner<3, 3>() = R.toRotationMatrix() * S.asDiagonal();
      local.topRightCorner<3, 1>() = T;
    }
  }
  const Eigen::Matrix4d global = parent * local;
  out.emplace(node->mName.C_Str(), global);
  for (unsigned c = 0; c < node->mNumChildren; ++c) nodeGlobals(scene, a, fileSeconds, node->mChildren[c], global, out);
}

// First key time of animation a in seconds (NodeAnimation's time 0).
double clipStart(const aiScene* scene, int a) {
  const aiAnimation* anim = scene->mAnimations[a];
  const double tps = anim->mTicksPerSecond > 0 ? anim->mTicksPerSecond : 25.0;
  double start = std::numeric_limits<double>::infinity();
  for (unsigned c = 0; c < anim->mNumChannels; ++c) {
    const aiNodeAnim* ch = anim->mChannels[c];
    if (ch->mNumPositionKeys) start = std::min(start, ch->mPositionKeys[0].mTime / tps);
    if (ch->mNumRotationKeys) start = std::min(start, ch->mRotationKeys[0].mTime / tps);
    if (ch->mNumScalingKeys) start = std::min(start, ch->mScalingKeys[0].mTime / tps);
  }
  return std::isfinite(start) ? start : 0.0;
}

// The nodes instancing each mesh (pre-order) that are, or lie below, a node named like one of `bones`.
void meshesBelowBones(const aiNode* node, const std::set<std::string>& bones, bool below,
                      std::vector<std::vector<std::string>>& out) {
  below = below || bones.count(node->mName.C_Str()) > 0;
  if (below)
    for (unsigned k = 0; k < node->mNumMeshes; ++k) out[node->mMeshes[k]].push_back(node->mName.C_Str());
  for (unsigned c = 0; c < node->mNumChildren; ++c) meshesBelowBones(node->mChildren[c], bones, below, out);
}

// In the scene's mesh order: v' = sum_j w_j (Global_j(t) * Offset_j) v for every mesh with bones (weights divided by
// their sum), and v' = Global_node(t) * v for every node below a bone that instances a mesh without bones (where
// Assimp's scene draws it).
Eigen::MatrixXd assimpSkinning(const aiScene* scene, int a, double fileSeconds) {
  std::map<std::string, Eigen::Matrix4d> global;
  nodeGlobals(scene, a, fileSeconds, scene->mRootNode, Eigen::Matrix4d::Identity(), global);
  std::set<std::string> bones;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m)
    for (unsigned b = 0; b < scene->mMeshes[m]->mNumBones; ++b)
      bones.insert(scene->mMeshes[m]->mBones[b]->mName.C_Str());
  std::vector<std::vector<std::string>> rigid(scene->mNumMeshes);
  meshesBelowBones(scene->mRootNode, bones, false, rigid);
  std::vector<Eigen::Vector3d> out;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (mesh->mNumBones == 0) {
      for (const std::string& node : rigid[m])
        for (unsigned v = 0; v < mesh->mNumVertices; ++v)
          out.push_back((global.at(node) * vec(mesh->mVertices[v]).homogeneous()).head<3>());
      continue;
    }
    std::vector<Eigen::Vector3d> sum(mesh->mNumVertices, Eigen::Vector3d::Zero());
    std::vector<double> total(mesh->mNumVertices, 0.0);
    for (unsigned b = 0; b < mesh->mNumBones; ++b) {
      const aiBone* bone = mesh->mBones[b];
      const Eigen::Matrix4d M = global.at(bone->mName.C_Str()) * toEigen(bone->mOffsetMatrix);
      for (unsigned w = 0; w < bone->mNumWeights; ++w) {
        const aiVertexWeight& vw = bone->mWeights[w];
        sum[vw.mVertexId] += vw.mWeight * (M * vec(mesh->mVertices[vw.mVertexId]).homogeneous()).head<3>();
        total[vw.mVertexId] += vw.mWeight;
      }
    }
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) out.push_back(sum[v] / total[v]);
  }
  Eigen::MatrixXd V(static_cast<Eigen::Index>(out.size()), 3);
  for (std::size_t i = 0; i < out.size(); ++i) V.row(static_cast<Eigen::Index>(i)) = out[i].transpose();
  return V;
}

// Largest LBS difference, relative to the diagonal, over the clip's keys, midpoints, thirds, and beyond its ends.
double worstLbsError(const Character& c, const aiScene* scene) {
  double worst = 0;
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  for (std::size_t a = 0; a < c.clips.size(); ++a) {
    const PoseClip& clip = *c.clips[a].clip;
    const double start = clipStart(scene, static_cast<int>(a));
    std::vector<double> times = {-0.1, clip.duration() + 0.2};
    const std::vector<double> keys = clip.keyTimes();
    for (std::size_t k = 0; k < keys.size(); ++k) {
      times.push_back(keys[k]);
      if (k + 1 < keys.size())
        for (double f : {1.0 / 3, 0.5, 2.0 / 3}) times.push_back(keys[k] + f * (keys[k + 1] - keys[k]));
    }
    for (double t : times) {
      const Eigen::MatrixXd expected = assimpSkinning(scene, static_cast<int>(a), std::max(0.0, t) + start);
      const Eigen::MatrixXd actual = frameworkLbs(c, clip, t);
      EXPECT_EQ(expected.rows(), actual.rows());
      if (expected.rows() != actual.rows()) return 1e9;
      worst = std::max(worst, (expected - actual).rowwise().norm().maxCoeff() / diagonal);
    }
  }
  return worst;
}

void expectRowsSumToOne(const Character& c) {
  ASSERT_TRUE(c.weights.has_value());
  ASSERT_EQ(c.weights->rows(), c.mesh.vertexCount());
  ASSERT_EQ(c.weights->cols(), c.skeleton.boneCount());
  EXPECT_LT((c.weights->rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
  EXPECT_GE(c.weights->minCoeff(), 0.0);
}

fs::path writeTube(const fs::path& dir, const std::string& name, bool unnormalized = false) {
  const fs::path file = dir / name;
  spit(file, colladaTube(unnormalized).text);
  return file;
}

// ---- Tests. ---------------------------------------------------------------------------------------------------

TEST(AssimpReader, InfoNamesFbxAndColladaOnly) {
  const CharacterReaderInfo info = plugins::AssimpReader::info();
  EXPECT_EQ(info.name, "assimp");
  EXPECT_EQ(info.fileExtensions, (std::vector<std::string>{".fbx", ".dae"}));
}

TEST(AssimpCollada, CountsNamesAndSkeleton) {
  ScratchFolder dir("assimp_counts");
  const fs::path file = writeTube(dir.path(), "tube.dae");
  const Fixture fx = colladaTube();
  WarningCollector warnings;
  const Character c = plugins::AssimpReader().read(file);
  EXPECT_EQ(c.mesh.faceCount(), fx.faceCount);
  Assimp::Importer importer;
  const aiScene* scene = importScene(importer, file);
  ASSERT_NE(scene, nullptr);
  EXPECT_EQ(c.mesh.vertexCount(), static_cast<Eigen::Index>(scene->mMeshes[0]->mNumVertices));
  EXPECT_GE(c.mesh.vertexCount(), fx.vertexCount);
  ASSERT_EQ(c.skeleton.boneCount(), 3);
  EXPECT_EQ(c.boneNames, (std::vector<std::string>{"Root", "Mid", "Tip"}));
  EXPECT_EQ(c.directory, file);
  expectRowsSumToOne(c);
  // Heads at the joints' bind positions in world space: (0.2, 0, 0) + Rz(20) * (0, y, 0).
  const Eigen::Matrix3d R = Eigen::AngleAxisd(20 * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d expected = Eigen::Vector3d(0.2, 0, 0) + R * Eigen::Vector3d(0, j, 0);
    EXPECT_LT((c.skeleton.heads().row(j).transpose() - expected).norm(), 1e-5) << "bone " << j;
  }
  // The rest mesh is the tube placed by its node: every vertex within 0.3 of the bone axis.
  const Eigen::Vector3d axis = R * Eigen::Vector3d::UnitY();
  for (Eigen::Index i = 0; i < c.mesh.vertexCount(); ++i) {
    const Eigen::Vector3d p = c.mesh.V.row(i).transpose() - Eigen::Vector3d(0.2, 0, 0);
    EXPECT_NEAR((p - p.dot(axis) * axis).norm(), 0.3, 1e-5);
  }
  // Tails: Root -> Mid, Mid -> Tip, Tip along its +Y by half of Mid's length.
  EXPECT_LT((c.skeleton.tails().row(0) - c.skeleton.heads().row(1)).norm(), 1e-9);
  EXPECT_LT((c.skeleton.tails().row(1) - c.skeleton.heads().row(2)).norm(), 1e-9);
  EXPECT_NEAR((c.skeleton.tails().row(2) - c.skeleton.heads().row(2)).norm(), 0.5, 1e-5);
  ASSERT_EQ(c.clips.size(), 1u);
  EXPECT_NE(c.clips[0].name.find("wave"), std::string::npos) << c.clips[0].name;  // Assimp names it "wave_wave"
  EXPECT_NEAR(c.clips[0].clip->duration(), 1.0, 1e-6);
}

TEST(AssimpCollada, FrameworkLbsEqualsAssimpsSkinningFormula) {
  ScratchFolder dir("assimp_lbs");
  const fs::path file = writeTube(dir.path(), "tube.dae");
  WarningCollector warnings;
  const Character c = plugins::AssimpReader().read(file);
  Assimp::Importer importer;
  const aiScene* scene = importScene(importer, file);
  ASSERT_NE(scene, nullptr);
  ASSERT_EQ(c.clips.size(), 1u);
  const double error = worstLbsError(c, scene);
  EXPECT_LT(error, 1e-6);
  std::printf("collada tube: largest LBS difference %.3g of the diagonal\n", error);
  // The clip does move the tube (the check is not vacuous).
  const double moved = (frameworkLbs(c, *c.clips[0].clip, 1.0) - c.mesh.V).rowwise().norm().maxCoeff();
  EXPECT_GT(moved, 0.1);
}

TEST(AssimpCollada, UnnormalizedWeightsAreRenormalizedWithOneWarning) {
  ScratchFolder dir("assimp_renorm");
  const fs::path file = writeTube(dir.path(), "tube.dae", true);
  WarningCollector warnings;
  const Character c = plugins::AssimpReader().read(file);
  expectRowsSumToOne(c);
  int renormalized = 0;
  for (const std::string& w : warnings.warnings()) renormalized += w.find("renormalized") != std::string::npos;
  EXPECT_EQ(renormalized, 1);
}

// Exports the Collada tube with Assimp's exporter `format` ("fbx" binary, "fbxa" ASCII) and checks the reader on it.
void fbxRoundTrip(const std::string& format) {
  ScratchFolder dir("assimp_" + format);
  const fs::path dae = writeTube(dir.path(), "tube.dae");
  Assimp::Importer source;
  const aiScene* scene = importScene(source, dae);
  ASSERT_NE(scene, nullptr);
  Assimp::Exporter exporter;
  bool hasFbx = false;
  for (std::size_t i = 0; i < exporter.GetExportFormatCount(); ++i)
    hasFbx = hasFbx || std::string(exporter.GetExportFormatDescription(i)->id) == format;
  if (!hasFbx) GTEST_SKIP() << "this Assimp build has no FBX exporter";
  const fs::path fbx = dir.path() / "tube.fbx";
  ASSERT_EQ(exporter.Export(scene, format, fbx.string()), aiReturn_SUCCESS) << exporter.GetErrorString();
  WarningCollector warnings;
  Character c;
  try {
    c = plugins::AssimpReader().read(fbx);
  } catch (const FileError& e) {
    // Debian's Assimp 5.2 cannot read back its own binary FBX ("FBX-Tokenize ... block offset is out of range").
    if (std::string(e.what()).find("FBX-Tokenize") != std::string::npos) GTEST_SKIP() << e.what();
    throw;
  }
  EXPECT_EQ(c.mesh.faceCount(), colladaTube().faceCount);
  EXPECT_EQ(c.skeleton.boneCount(), 3);
  expectRowsSumToOne(c);
  Assimp::Importer back;
  const aiScene* read = importScene(back, fbx);
  ASSERT_NE(read, nullptr);
  ASSERT_EQ(c.clips.size(), static_cast<std::size_t>(read->mNumAnimations));
  EXPECT_GE(c.clips.size(), 1u);
  // Debian's Assimp 5.2 FBX export keeps one key per channel (the Collada's three keys at 0, 0.5 and 1 s come back
  // as one key at 0), so this clip holds the first pose: the check covers the FBX mesh, bones and bind, not motion.
  const double error = worstLbsError(c, read);
  EXPECT_LT(error, 1e-6);
  std::printf("%s tube: largest LBS difference %.3g of the diagonal\n", format.c_str(), error);
}

TEST(AssimpFbx, BinaryExportOfTheTubeReadsBackAndSkinsLikeAssimp) { fbxRoundTrip("fbx"); }
TEST(AssimpFbx, AsciiExportOfTheTubeReadsBackAndSkinsLikeAssimp) { fbxRoundTrip("fbxa"); }

TEST(AssimpErrors, MissingEmptyGarbageAndFolderAreFileErrors) {
  ScratchFolder dir("assimp_errors");
  plugins::AssimpReader reader;
  WarningCollector warnings;
  auto expectFileError = [&](const fs::path& file) {
    try {
      reader.read(file);
      ADD_FAILURE() << file << " was read";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
  };
  expectFileError(dir.path() / "missing.dae");
  expectFileError(dir.path());
  spit(dir.path() / "empty.dae", "");
  expectFileError(dir.path() / "empty.dae");
  spit(dir.path() / "garbage.fbx", std::string("\x01\x02garbage\xff\xfe not a file", 24));
  expectFileError(dir.path() / "garbage.fbx");
  spit(dir.path() / "garbage.dae", "<COLLADA><unclosed");
  expectFileError(dir.path() / "garbage.dae");
  const std::string text = colladaTube().text;
  spit(dir.path() / "half.dae", text.substr(0, text.size() / 2));
  expectFileError(dir.path() / "half.dae");
}

// A weight index beyond the skin's weight array (the second number of the first <v> pair) makes Assimp abort
// (SIGABRT in ColladaLoader): contained in a child, the read is a FileError, also when the host ignores SIGCHLD
// (its children would be reaped unseen, and the file was then parsed in-process, unguarded: the host aborted).
TEST(AssimpErrors, ACrashOfAssimpIsContainedEvenWhenTheHostIgnoresSigchld) {
  ScratchFolder dir("assimp_crash");
  std::string text = colladaTube().text;
  const std::size_t v = text.find("<v>");
  ASSERT_NE(v, std::string::npos);
  const std::size_t weight = text.find(' ', v) + 1;  // "<v>J W J W ...": the first weight index
  text.replace(weight, text.find(' ', weight) - weight, "65536");
  const fs::path file = dir.path() / "weight_index.dae";
  spit(file, text);
  plugins::AssimpReader reader;
  WarningCollector quiet;
  auto expectContained = [&] {
    try {
      reader.read(file);
      ADD_FAILURE() << "read";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find("Assimp crashed reading it (signal 6"), std::string::npos) << e.what();
    }
  };
  expectContained();
  struct sigaction ignore {
  }, previous{};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  ASSERT_EQ(::sigaction(SIGCHLD, &ignore, &previous), 0);
  expectContained();
  struct sigaction now {};
  ::sigaction(SIGCHLD, nullptr, &now);
  EXPECT_EQ(now.sa_handler, SIG_IGN) << "the host's disposition is restored";
  ::sigaction(SIGCHLD, &previous, nullptr);
}

TEST(AssimpErrors, SceneWithoutBonesIsNoSkinnedMesh) {
  ScratchFolder dir("assimp_static");
  const fs::path file = dir.path() / "static.dae";
  spit(file,
       "<?xml version=\"1.0\"?>\n<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">"
       "<library_geometries><geometry id=\"g\"><mesh><source id=\"p\"><float_array id=\"pa\" count=\"9\">0 0 0 1 0 0 "
       "0 1 0</float_array><technique_common><accessor source=\"#pa\" count=\"3\" stride=\"3\"><param name=\"X\" "
       "type=\"float\"/><param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/></accessor>"
       "</technique_common></source><vertices id=\"v\"><input semantic=\"POSITION\" source=\"#p\"/></vertices>"
       "<triangles count=\"1\"><input semantic=\"VERTEX\" source=\"#v\" offset=\"0\"/><p>0 1 2</p></triangles>"
       "</mesh></geometry></library_geometries><library_visual_scenes><visual_scene id=\"s\"><node id=\"n\">"
       "<instance_geometry url=\"#g\"/></node></visual_scene></library_visual_scenes><scene>"
       "<instance_visual_scene url=\"#s\"/></scene></COLLADA>\n");
  WarningCollector warnings;
  try {
    plugins::AssimpReader().read(file);
    ADD_FAILURE() << "a scene without bones was read";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("no skinned mesh"), std::string::npos) << e.what();
  }
}

// ---- Whole characters: several meshes, generated as Collada text. ------------------------------------------------

// A mesh of a generated scene: skinned when it has joints (a controller with its own joint list, inverse bind
// matrices and bind shape matrix), else a plain geometry. `lines` adds a <lines> element (Assimp makes it a mesh of
// its own with the same bones).
struct DaeMesh {
  std::string name;
  std::vector<Eigen::Vector3d> positions;
  std::vector<int> triangles;
  std::vector<int> lines;
  std::vector<std::string> joints;
  std::vector<Eigen::Matrix4d> inverseBinds;
  Eigen::Matrix4d bindShape = Eigen::Matrix4d::Identity();
  std::vector<std::vector<std::pair<int, double>>> weights;  // per vertex: (index into joints, weight)
};

// A node: a joint or a plain node, under `parent` ("" for the scene root), optionally instancing mesh `mesh`, with
// matrix keys at the scene's key times (empty: not animated).
struct DaeNode {
  std::string name, parent;
  bool joint = false;
  Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
  int mesh = -1;
  std::vector<Eigen::Matrix4d> keys;
};

struct DaeScene {
  std::vector<DaeMesh> meshes;
  std::vector<DaeNode> nodes;
  std::vector<double> times = {0, 0.5, 1.0};
};

std::string ints(const std::vector<int>& values) {
  std::string out;
  for (std::size_t i = 0; i < values.size(); ++i) out.append(i ? " " : "").append(std::to_string(values[i]));
  return out;
}

std::string source(const std::string& id, const std::vector<double>& values, int stride, const std::string& params) {
  std::ostringstream x;
  x << "<source id=\"" << id << "\"><float_array id=\"" << id << "-array\" count=\"" << values.size() << "\">"
    << numbers(values) << "</float_array><technique_common><accessor source=\"#" << id << "-array\" count=\""
    << values.size() / static_cast<std::size_t>(stride) << "\" stride=\"" << stride << "\">" << params
    << "</accessor></technique_common></source>\n";
  return x.str();
}

std::string collada(const DaeScene& scene) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
    << "<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
    << "  <asset><unit name=\"meter\" meter=\"1\"/><up_axis>Y_UP</up_axis></asset>\n  <library_geometries>\n";
  const std::string xyz =
      "<param name=\"X\" type=\"float\"/><param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/>";
  for (const DaeMesh& m : scene.meshes) {
    std::vector<double> p;
    for (const Eigen::Vector3d& v : m.positions) p.insert(p.end(), {v.x(), v.y(), v.z()});
    x << "    <geometry id=\"" << m.name << "-mesh\" name=\"" << m.name << "\"><mesh>\n      "
      << source(m.name + "-positions", p, 3, xyz) << "      <vertices id=\"" << m.name
      << "-vertices\"><input semantic=\"POSITION\" source=\"#" << m.name << "-positions\"/></vertices>\n"
      << "      <triangles count=\"" << m.triangles.size() / 3 << "\"><input semantic=\"VERTEX\" source=\"#" << m.name
      << "-vertices\" offset=\"0\"/><p>" << ints(m.triangles) << "</p></triangles>\n";
    if (!m.lines.empty())
      x << "      <lines count=\"" << m.lines.size() / 2 << "\"><input semantic=\"VERTEX\" source=\"#" << m.name
        << "-vertices\" offset=\"0\"/><p>" << ints(m.lines) << "</p></lines>\n";
    x << "    </mesh></geometry>\n";
  }
  x << "  </library_geometries>\n  <library_controllers>\n";
  for (const DaeMesh& m : scene.meshes) {
    if (m.joints.empty()) continue;
    std::string names;
    for (const std::string& j : m.joints) names += (names.empty() ? "" : " ") + j;
    std::vector<double> binds, weights;
    for (const Eigen::Matrix4d& b : m.inverseBinds) {
      const std::vector<double> r = rows(b);
      binds.insert(binds.end(), r.begin(), r.end());
    }
    std::vector<int> vcount, v;
    for (const auto& row : m.weights) {
      vcount.push_back(static_cast<int>(row.size()));
      for (const auto& [j, w] : row) {
        v.push_back(j);
        v.push_back(static_cast<int>(weights.size()));
        weights.push_back(w);
      }
    }
    const std::string id = m.name + "-skin";
    x << "    <controller id=\"" << id << "\" name=\"" << id << "\"><skin source=\"#" << m.name << "-mesh\">\n"
      << "      <bind_shape_matrix>" << numbers(rows(m.bindShape)) << "</bind_shape_matrix>\n"
      << "      <source id=\"" << id << "-joints\"><Name_array id=\"" << id << "-joints-array\" count=\""
      << m.joints.size() << "\">" << names << "</Name_array><technique_common><accessor source=\"#" << id
      << "-joints-array\" count=\"" << m.joints.size()
      << "\" stride=\"1\"><param name=\"JOINT\" type=\"name\"/></accessor></technique_common></source>\n      "
      << source(id + "-binds", binds, 16, "<param name=\"TRANSFORM\" type=\"float4x4\"/>") << "      "
      << source(id + "-weights", weights, 1, "<param name=\"WEIGHT\" type=\"float\"/>")
      << "      <joints><input semantic=\"JOINT\" source=\"#" << id << "-joints\"/><input semantic=\"INV_BIND_MATRIX\" "
      << "source=\"#" << id << "-binds\"/></joints>\n"
      << "      <vertex_weights count=\"" << m.weights.size() << "\"><input semantic=\"JOINT\" source=\"#" << id
      << "-joints\" offset=\"0\"/><input semantic=\"WEIGHT\" source=\"#" << id << "-weights\" offset=\"1\"/>"
      << "<vcount>" << ints(vcount) << "</vcount><v>" << ints(v) << "</v></vertex_weights>\n"
      << "    </skin></controller>\n";
  }
  x << "  </library_controllers>\n  <library_animations>\n    <animation id=\"move\" name=\"move\">\n";
  for (const DaeNode& n : scene.nodes) {
    if (n.keys.empty()) continue;
    std::vector<double> out;
    for (const Eigen::Matrix4d& m : n.keys) {
      const std::vector<double> r = rows(m);
      out.insert(out.end(), r.begin(), r.end());
    }
    std::vector<std::string> linear(n.keys.size(), "LINEAR");
    std::string interp;
    for (const std::string& l : linear) interp += (interp.empty() ? "" : " ") + l;
    const std::string id = n.name + "-anim";
    x << "      <animation id=\"" << id << "\">\n        "
      << source(id + "-in", scene.times, 1, "<param name=\"TIME\" type=\"float\"/>") << "        "
      << source(id + "-out", out, 16, "<param name=\"TRANSFORM\" type=\"float4x4\"/>") << "        <source id=\"" << id
      << "-interp\"><Name_array id=\"" << id << "-interp-array\" count=\"" << n.keys.size() << "\">" << interp
      << "</Name_array><technique_common><accessor source=\"#" << id << "-interp-array\" count=\"" << n.keys.size()
      << "\" stride=\"1\"><param name=\"INTERPOLATION\" type=\"name\"/></accessor></technique_common></source>\n"
      << "        <sampler id=\"" << id << "-sampler\"><input semantic=\"INPUT\" source=\"#" << id << "-in\"/>"
      << "<input semantic=\"OUTPUT\" source=\"#" << id << "-out\"/><input semantic=\"INTERPOLATION\" source=\"#" << id
      << "-interp\"/></sampler>\n"
      << "        <channel source=\"#" << id << "-sampler\" target=\"" << n.name << "/transform\"/>\n"
      << "      </animation>\n";
  }
  x << "    </animation>\n  </library_animations>\n"
    << "  <library_visual_scenes><visual_scene id=\"Scene\" name=\"Scene\">\n";
  std::string root;
  for (const DaeNode& n : scene.nodes)
    if (n.joint && root.empty()) root = n.name;
  const std::function<void(const std::string&)> children = [&](const std::string& parent) {
    for (const DaeNode& n : scene.nodes) {
      if (n.parent != parent) continue;
      x << "<node id=\"" << n.name << "\" name=\"" << n.name << "\" sid=\"" << n.name << "\" type=\""
        << (n.joint ? "JOINT" : "NODE") << "\"><matrix sid=\"transform\">" << numbers(rows(n.local)) << "</matrix>\n";
      if (n.mesh >= 0) {
        const DaeMesh& m = scene.meshes[static_cast<std::size_t>(n.mesh)];
        if (m.joints.empty())
          x << "<instance_geometry url=\"#" << m.name << "-mesh\"/>\n";
        else
          x << "<instance_controller url=\"#" << m.name << "-skin\"><skeleton>#" << root
            << "</skeleton></instance_controller>\n";
      }
      children(n.name);
      x << "</node>\n";
    }
  };
  children("");
  x << "  </visual_scene></library_visual_scenes>\n  <scene><instance_visual_scene url=\"#Scene\"/></scene>\n"
    << "</COLLADA>\n";
  return x.str();
}

Eigen::Vector3d apply(const Eigen::Matrix4d& m, const Eigen::Vector3d& v) { return (m * v.homogeneous()).head<3>(); }

// The character of the whole-character tests: an Armature (rotated 20 degrees about Z, moved by (0.2, 0, 0)) with
// the joints Root, Mid, Tip 1 apart along +Y, animated as the tube fixture's "wave", and no meshes yet.
struct Rig {
  Eigen::Matrix4d armature = trs(Eigen::Vector3d(0.2, 0, 0), axisAngle(20, Eigen::Vector3d::UnitZ()));
  std::vector<std::string> joints = {"Root", "Mid", "Tip"};
  std::vector<Eigen::Matrix4d> world;  // bind (rest) globals of the joints
  DaeScene scene;

  Rig() {
    scene.nodes.push_back({"Armature", "", false, armature, -1, {}});
    const std::vector<double>& t = scene.times;
    for (int j = 0; j < 3; ++j) {
      DaeNode n{joints[j], j == 0 ? "Armature" : joints[j - 1],
                true,      trs(Eigen::Vector3d(0, j == 0 ? 0 : 1, 0), Eigen::Quaterniond::Identity()),
                -1,        {}};
      for (std::size_t k = 0; k < t.size(); ++k) {
        const double s = t[k];
        if (j == 0)
          n.keys.push_back(trs(Eigen::Vector3d(0.3 * s, 0.2 * std::sin(kPi * s), 0.1 * s),
                               axisAngle(50 * s, Eigen::Vector3d::UnitY())));
        if (j == 1)
          n.keys.push_back(
              trs(Eigen::Vector3d(0, 1, 0), axisAngle(40 * s + 10.0 * k * k, Eigen::Vector3d(0.2, 0.1, 1))));
        if (j == 2)
          n.keys.push_back(
              trs(Eigen::Vector3d(0, 1 + 0.2 * s, 0), axisAngle(k == 1 ? -25 : 45 * s, Eigen::Vector3d::UnitX())));
      }
      world.push_back((j == 0 ? armature : world[j - 1]) * n.local);
      scene.nodes.push_back(n);
    }
  }

  // A tube of `radius` along the bones (7 rings, y = 0 ... 3 in the armature), hat weights on Root, Mid, Tip, bound
  // with the joints in `order`, its geometry written in the space `local` (the vertices are local^-1 * world), the
  // inverse bind matrices world_j^-1 * bind and the bind shape matrix `shape`, on a node with matrix `node`.
  DaeMesh tube(const std::string& name, double radius, const std::vector<int>& order, const Eigen::Matrix4d& local,
               const Eigen::Matrix4d& bind, const Eigen::Matrix4d& shape) const {
    DaeMesh m;
    m.name = name;
    m.bindShape = shape;
    for (int j : order) {
      m.joints.push_back(joints[j]);
      m.inverseBinds.push_back(world[j].inverse() * bind);
    }
    std::vector<int> slot(3);
    for (int i = 0; i < 3; ++i) slot[order[i]] = i;
    const int rings = 7, sides = 8;
    for (int r = 0; r < rings; ++r) {
      const double y = 0.5 * r;
      double w[3];
      hatWeights(y, w);
      for (int s = 0; s < sides; ++s) {
        const double a = 2 * kPi * s / sides;
        const Eigen::Vector3d world(radius * std::cos(a), y, radius * std::sin(a));
        m.positions.push_back(apply(local.inverse() * armature, world));
        std::vector<std::pair<int, double>> row;
        for (int j = 0; j < 3; ++j)
          if (w[j] > 0) row.push_back({slot[j], w[j]});
        m.weights.push_back(row);
      }
    }
    for (int r = 0; r + 1 < rings; ++r)
      for (int s = 0; s < sides; ++s) {
        const int a = r * sides + s, b = r * sides + (s + 1) % sides;
        m.triangles.insert(m.triangles.end(), {a, a + sides, b, b, a + sides, b + sides});
      }
    return m;
  }

  void add(const DaeMesh& mesh, const std::string& node, const std::string& parent, const Eigen::Matrix4d& local) {
    scene.meshes.push_back(mesh);
    scene.nodes.push_back({node, parent, false, local, static_cast<int>(scene.meshes.size()) - 1, {}});
  }
};

// A box of half size h around c (8 vertices, 12 triangles), no bones.
DaeMesh box(const std::string& name, const Eigen::Vector3d& c, double h) {
  DaeMesh m;
  m.name = name;
  for (int i = 0; i < 8; ++i)
    m.positions.push_back(c + h * Eigen::Vector3d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  m.triangles = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  return m;
}

struct Read {
  fs::path file;
  Character c;
  std::vector<std::string> warnings;
};

Read readScene(const ScratchFolder& dir, const DaeScene& scene, const std::string& name) {
  Read r;
  r.file = dir.path() / name;
  spit(r.file, collada(scene));
  if (const char* keep = std::getenv("SKINNING_ASSIMP_KEEP"))
    fs::copy_file(r.file, fs::path(keep) / name, fs::copy_options::overwrite_existing);
  WarningCollector warnings;
  r.c = plugins::AssimpReader().read(r.file);
  r.warnings = warnings.warnings();
  return r;
}

// The first part whose text contains `part`, or nullptr.
const ImportedPart* findPart(const Character& c, const std::string& part) {
  for (const ImportedPart& p : c.parts)
    if (p.part.find(part) != std::string::npos) return &p;
  return nullptr;
}

std::string partsText(const Character& c) {
  std::string out;
  for (const ImportedPart& p : c.parts) out += "  " + p.part + " -> " + p.outcome + "\n";
  return out;
}

std::string refusal(const ScratchFolder& dir, const DaeScene& scene, const std::string& name) {
  const fs::path file = dir.path() / name;
  spit(file, collada(scene));
  WarningCollector warnings;
  try {
    plugins::AssimpReader().read(file);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

TEST(AssimpWhole, TwoSkinnedMeshesBindingSharedBonesAlikeAreBothRead) {
  ScratchFolder dir("assimp_two");
  Rig rig;
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  // Outer: on a node with the armature's transform, bind shape the same. Inner: joints in another order, on a node
  // moved by (0.5, 0, 0) from the armature with the bind shape that node's transform: the same binds in world space.
  const Eigen::Matrix4d innerNode = rig.armature * trs(Eigen::Vector3d(0.5, 0, 0), Eigen::Quaterniond::Identity());
  rig.add(rig.tube("Outer", 0.3, {0, 1, 2}, rig.armature, I, rig.armature), "OuterNode", "", rig.armature);
  rig.add(rig.tube("Inner", 0.15, {2, 0, 1}, innerNode, I, innerNode), "InnerNode", "", innerNode);
  const Read r = readScene(dir, rig.scene, "two.dae");
  Assimp::Importer importer;
  const aiScene* scene = importScene(importer, r.file);
  ASSERT_NE(scene, nullptr);
  ASSERT_EQ(scene->mNumMeshes, 2u);
  EXPECT_EQ(r.c.mesh.vertexCount(), scene->mMeshes[0]->mNumVertices + scene->mMeshes[1]->mNumVertices);
  EXPECT_EQ(r.c.skeleton.boneCount(), 3);
  expectRowsSumToOne(r.c);
  const double error = worstLbsError(r.c, scene);
  EXPECT_LT(error, 1e-6);
  const double moved = (frameworkLbs(r.c, *r.c.clips[0].clip, 1.0) - r.c.mesh.V).rowwise().norm().maxCoeff();
  EXPECT_GT(moved, 0.1);
  std::printf("two skinned meshes: %lld vertices, largest LBS difference %.3g of the diagonal\n",
              static_cast<long long>(r.c.mesh.vertexCount()), error);
  const ImportedPart* outer = findPart(r.c, "('Outer-mesh')");
  const ImportedPart* inner = findPart(r.c, "('Inner-mesh')");
  ASSERT_NE(outer, nullptr) << partsText(r.c);
  ASSERT_NE(inner, nullptr) << partsText(r.c);
  EXPECT_EQ(outer->outcome.rfind("skinned (the skeleton's first skinned mesh: bones 0..2): vertices 0..", 0), 0u)
      << outer->outcome;
  EXPECT_NE(inner->outcome.find("3 bones shared with mesh"), std::string::npos) << inner->outcome;
  EXPECT_NE(inner->outcome.find("the same offset matrices"), std::string::npos) << inner->outcome;
  const ImportedPart* skeleton = findPart(r.c, "skeleton: 3 bones");
  ASSERT_NE(skeleton, nullptr) << partsText(r.c);
  for (const std::string& w : r.warnings) EXPECT_EQ(w.find("disagree"), std::string::npos) << w;
}

TEST(AssimpWhole, MeshBoundInAnotherSpaceIsTransformedAndExact) {
  ScratchFolder dir("assimp_space");
  Rig rig;
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  // Inner's geometry is written in a space X (rotated and moved), its inverse bind matrices world_j^-1 * X, on a
  // node at the origin: every shared bone's offset differs from Outer's by the one transform X.
  const Eigen::Matrix4d X =
      rig.armature * trs(Eigen::Vector3d(0.1, -0.4, 0.3), axisAngle(35, Eigen::Vector3d(1, 0.5, 0)));
  rig.add(rig.tube("Outer", 0.3, {0, 1, 2}, rig.armature, I, rig.armature), "OuterNode", "", rig.armature);
  rig.add(rig.tube("Inner", 0.15, {1, 2, 0}, X, X, I), "InnerNode", "", I);
  const Read r = readScene(dir, rig.scene, "space.dae");
  Assimp::Importer importer;
  const aiScene* scene = importScene(importer, r.file);
  ASSERT_NE(scene, nullptr);
  ASSERT_EQ(scene->mNumMeshes, 2u);
  EXPECT_EQ(r.c.skeleton.boneCount(), 3);
  const double error = worstLbsError(r.c, scene);
  EXPECT_LT(error, 1e-6);
  // Without the transform (the old reader: the first mesh's binds, Inner's vertices as they are) the rest mesh of
  // Inner would be off by |X v - v|.
  const aiMesh* innerMesh = std::string(scene->mMeshes[1]->mName.C_Str()).find("Inner") != std::string::npos
                                ? scene->mMeshes[1]
                                : scene->mMeshes[0];
  double off = 0;
  for (unsigned v = 0; v < innerMesh->mNumVertices; ++v) {
    const Eigen::Vector3d p = vec(innerMesh->mVertices[v]);
    off = std::max(off, (apply(X, p) - p).norm());
  }
  const double diagonal = boundingBoxDiagonal(r.c.mesh.V);
  EXPECT_GT(off / diagonal, 0.1);
  std::printf("mesh bound in another space: largest LBS difference %.3g of the diagonal (without the transform %.3g)\n",
              error, off / diagonal);
  const ImportedPart* inner = findPart(r.c, "('Inner-mesh')");
  ASSERT_NE(inner, nullptr) << partsText(r.c);
  EXPECT_NE(inner->outcome.find("bound in another space: its vertices transformed by T = ["), std::string::npos)
      << inner->outcome;
}

TEST(AssimpWhole, InconsistentOffsetsAreRefusedNamingTheBone) {
  ScratchFolder dir("assimp_refuse");
  Rig rig;
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  rig.add(rig.tube("Outer", 0.3, {0, 1, 2}, rig.armature, I, rig.armature), "OuterNode", "", rig.armature);
  DaeMesh inner = rig.tube("Inner", 0.15, {0, 1, 2}, rig.armature, I, rig.armature);
  inner.inverseBinds[1] = trs(Eigen::Vector3d(0, 0.3, 0), Eigen::Quaterniond::Identity()) * inner.inverseBinds[1];
  rig.add(inner, "InnerNode", "", rig.armature);
  const std::string message = refusal(dir, rig.scene, "refuse.dae");
  ASSERT_FALSE(message.empty()) << "inconsistent offset matrices were read";
  EXPECT_NE(message.find("bind bone 'Mid' differently"), std::string::npos) << message;
  EXPECT_NE(message.find("('Outer-mesh')"), std::string::npos) << message;
  EXPECT_NE(message.find("('Inner-mesh')"), std::string::npos) << message;
  EXPECT_NE(message.find("its offset matrix is ["), std::string::npos) << message;
  EXPECT_NE(message.find("2 other shared bones bind alike"), std::string::npos) << message;
  std::printf("refused: %s\n", message.c_str());
}

// Outer skinned; a Hat (box) on a pivot node below Tip, a Visor on the Tip joint node itself, a Ground at the root.
Rig rigidRig() {
  Rig rig;
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  rig.add(rig.tube("Outer", 0.3, {0, 1, 2}, rig.armature, I, rig.armature), "OuterNode", "", rig.armature);
  DaeMesh hat = box("Hat", Eigen::Vector3d(0, 0.2, 0), 0.1);
  hat.lines = {0, 7, 1, 6};
  Eigen::Matrix4d scaled = trs(Eigen::Vector3d(0, 0.1, 0), axisAngle(-15, Eigen::Vector3d(1, 0, 0)));
  scaled.topLeftCorner<3, 3>() *= 1.5;
  rig.scene.nodes.push_back({"HatPivot",
                             "Tip",
                             false,
                             trs(Eigen::Vector3d(0.1, 0.6, -0.05), axisAngle(30, Eigen::Vector3d(0, 0, 1))),
                             -1,
                             {}});
  rig.add(hat, "HatNode", "HatPivot", scaled);
  rig.add(box("Visor", Eigen::Vector3d(0.2, 0, 0), 0.05), "VisorNode", "Mid", I);
  rig.add(box("Ground", Eigen::Vector3d(0, -0.5, 0), 1.0), "GroundNode", "", I);
  // A badge on the Root joint node itself.
  rig.scene.meshes.push_back(box("Badge", Eigen::Vector3d(0.3, 0.2, 0), 0.05));
  for (DaeNode& n : rig.scene.nodes)
    if (n.name == "Root") n.mesh = static_cast<int>(rig.scene.meshes.size()) - 1;
  return rig;
}

TEST(AssimpWhole, MeshWithoutBonesBelowABoneFollowsItRigidly) {
  ScratchFolder dir("assimp_rigid");
  Rig rig = rigidRig();
  const Read r = readScene(dir, rig.scene, "rigid.dae");
  Assimp::Importer importer;
  const aiScene* scene = importScene(importer, r.file);
  ASSERT_NE(scene, nullptr);
  std::printf("parts of rigid.dae:\n%s", partsText(r.c).c_str());
  // Every mesh Assimp made, and the vertices the reader took.
  unsigned skinned = 0, hat = 0, ground = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const std::string name = scene->mMeshes[m]->mName.C_Str();
    (scene->mMeshes[m]->mNumBones > 0           ? skinned
     : name.find("Ground") != std::string::npos ? ground
                                                : hat) += scene->mMeshes[m]->mNumVertices;
  }
  EXPECT_GT(hat, 0u);
  EXPECT_EQ(ground, 36u);  // Collada: one vertex per face corner
  EXPECT_EQ(r.c.mesh.vertexCount(), skinned + hat);
  std::printf(
      "rigid: %u skinned + %u rigid (hat, lines, visor, badge) vertices read (%u before: skinned only), ground's %u "
      "not read\n",
      skinned, hat, skinned, ground);
  expectRowsSumToOne(r.c);
  // The hat: weight 1 on Tip; LBS draws it at G_HatPivot(t) * v_local at every time.
  const ImportedPart* hatPart = findPart(r.c, "('Hat-mesh')");
  ASSERT_NE(hatPart, nullptr) << partsText(r.c);
  EXPECT_NE(hatPart->outcome.find("follows bone 'Tip' rigidly (bone 2, weight 1"), std::string::npos)
      << hatPart->outcome;
  const ImportedPart* groundPart = findPart(r.c, "('Ground-mesh')");
  ASSERT_NE(groundPart, nullptr) << partsText(r.c);
  EXPECT_EQ(groundPart->outcome, "not read: it does not move with the skeleton (no bones, no bone above it)");
  EXPECT_NE(findPart(r.c, "skeleton: 3 bones"), nullptr) << partsText(r.c);
  const ImportedPart* badge = findPart(r.c, "('Badge-mesh')");
  ASSERT_NE(badge, nullptr) << partsText(r.c);
  EXPECT_NE(badge->outcome.find("follows bone 'Root' rigidly (bone 0, weight 1"), std::string::npos) << badge->outcome;
  int groundWarnings = 0;
  for (const std::string& w : r.warnings)
    groundWarnings += w.find("not read: no bones and no bone above") != std::string::npos;
  EXPECT_EQ(groundWarnings, 1);
  const double error = worstLbsError(r.c, scene);
  EXPECT_LT(error, 1e-6);
  std::printf("rigid hat: largest LBS difference %.3g of the diagonal (skinned meshes and the hat)\n", error);
  // The hat's vertices (the range its part names) move and keep their shape (the check is not vacuous).
  const std::size_t at = hatPart->outcome.rfind("vertices ");
  ASSERT_NE(at, std::string::npos) << hatPart->outcome;
  const Eigen::Index first = std::stol(hatPart->outcome.substr(at + 9));
  const Eigen::Index last = std::stol(hatPart->outcome.substr(hatPart->outcome.find("..", at) + 2));
  ASSERT_EQ(last - first + 1, 36);
  for (Eigen::Index i = first; i <= last; ++i) EXPECT_EQ(r.c.weights->row(i).maxCoeff(), 1.0);
  const Eigen::MatrixXd at1 = frameworkLbs(r.c, *r.c.clips[0].clip, 1.0);
  EXPECT_GT((at1 - r.c.mesh.V).middleRows(first, 36).rowwise().norm().minCoeff(), 0.1);
  const double side = (at1.row(first) - at1.row(first + 7)).norm(),
               rest = (r.c.mesh.V.row(first) - r.c.mesh.V.row(first + 7)).norm();
  EXPECT_NEAR(side, rest, 1e-6);  // rigid (the keys are float32)
}

// The rigid scene exported by Assimp to ASCII FBX and read back: the FBX reader path of the rule (one key per
// channel after Debian's 5.2 export, so this checks the bind and the placement, not motion).
TEST(AssimpWhole, RigidMeshesSurviveTheAsciiFbxExport) {
  ScratchFolder dir("assimp_rigid_fbx");
  Rig rig = rigidRig();
  const fs::path dae = dir.path() / "rigid.dae";
  spit(dae, collada(rig.scene));
  Assimp::Importer source;
  const aiScene* scene = importScene(source, dae);
  ASSERT_NE(scene, nullptr);
  const fs::path fbx = dir.path() / "rigid.fbx";
  Assimp::Exporter exporter;
  ASSERT_EQ(exporter.Export(scene, "fbxa", fbx.string()), aiReturn_SUCCESS) << exporter.GetErrorString();
  WarningCollector warnings;
  const Character c = plugins::AssimpReader().read(fbx);
  std::printf("parts of rigid.fbx:\n%s", partsText(c).c_str());
  Assimp::Importer back;
  const aiScene* read = importScene(back, fbx);
  ASSERT_NE(read, nullptr);
  const double error = worstLbsError(c, read);
  EXPECT_LT(error, 1e-6);
  std::printf("rigid fbxa: %lld vertices, largest LBS difference %.3g of the diagonal\n",
              static_cast<long long>(c.mesh.vertexCount()), error);
  const ImportedPart* hat = findPart(c, "Hat");
  ASSERT_NE(hat, nullptr) << partsText(c);
  EXPECT_NE(hat->outcome.find("follows bone 'Tip' rigidly"), std::string::npos) << hat->outcome;
  const ImportedPart* ground = findPart(c, "Ground");
  ASSERT_NE(ground, nullptr) << partsText(c);
  EXPECT_EQ(ground->outcome.rfind("not read", 0), 0u) << ground->outcome;
}

TEST(AssimpWhole, PointsAndLinesAreListedAsLeftOut) {
  ScratchFolder dir("assimp_lines");
  Rig rig = rigidRig();
  const Read r = readScene(dir, rig.scene, "lines.dae");
  bool listed = false;
  for (const ImportedPart& p : r.c.parts)
    listed = listed || (p.part.find("points and lines") != std::string::npos &&
                        p.outcome.rfind("left out: they are not triangles", 0) == 0);
  EXPECT_TRUE(listed) << partsText(r.c);
}

TEST(AssimpWhole, AnimatedNodeBetweenBoneAndMeshIsRefused) {
  ScratchFolder dir("assimp_pivot");
  for (const std::string animated : {"HatPivot", "HatNode"}) {
    Rig rig = rigidRig();
    for (DaeNode& n : rig.scene.nodes)
      if (n.name == animated)
        for (double t : rig.scene.times)
          n.keys.push_back(n.local * trs(Eigen::Vector3d(0, t, 0), Eigen::Quaterniond::Identity()));
    const std::string message = refusal(dir, rig.scene, animated + ".dae");
    ASSERT_FALSE(message.empty()) << "a mesh below animated " << animated << " was read";
    EXPECT_NE(message.find("hangs below bone 'Tip'"), std::string::npos) << message;
    EXPECT_NE(
        message.find("('" + animated + "')" + (animated == "HatNode" ? " itself" : " between them") + " is animated"),
        std::string::npos)
        << message;
    std::printf("refused: %s\n", message.c_str());
  }
}

// A fixed-seed loop of truncations and mutations of the tube: every read succeeds with a consistent character or
// throws skinning::Error.
TEST(AssimpRobustness, TruncationsAndMutationsGiveErrorsNeverCrashes) {
  ScratchFolder dir("assimp_fuzz");
  ::setenv("SKINNING_ASSIMP_TIMEOUT", "3", 1);
  const std::string text = colladaTube().text;
  std::mt19937 random(20261216);
  const char alphabet[] = "<>/=\" 0123456789.-eE#abcdefxyzCOLLADAnode";
  int read = 0, failed = 0;
  WarningCollector warnings;
  for (int i = 0; i < 200; ++i) {
    std::string bytes = text;
    auto at = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(random); };
    switch (i % 4) {
      case 0:
        bytes.resize(at(bytes.size()));
        break;
      case 1:
        for (int k = 0; k < 1 + static_cast<int>(at(8)); ++k)
          bytes[at(bytes.size())] = alphabet[at(sizeof(alphabet) - 1)];
        break;
      case 2: {
        const std::size_t from = at(bytes.size());
        bytes.erase(from, 1 + at(200));
        break;
      }
      default: {
        const std::size_t from = at(bytes.size()), to = at(bytes.size());
        bytes.insert(to, bytes.substr(from, 1 + at(100)));
        break;
      }
    }
    const fs::path file = dir.path() / ("case" + std::to_string(i) + ".dae");
    spit(file, bytes);
    try {
      const Character c = plugins::AssimpReader().read(file);
      ++read;
      ASSERT_TRUE(c.mesh.V.allFinite()) << "case " << i;
      ASSERT_GT(c.mesh.faceCount(), 0);
      ASSERT_GE(c.mesh.F.minCoeff(), 0);
      ASSERT_LT(c.mesh.F.maxCoeff(), c.mesh.vertexCount());
      ASSERT_TRUE(c.weights.has_value());
      ASSERT_EQ(c.weights->rows(), c.mesh.vertexCount());
      ASSERT_EQ(c.weights->cols(), c.skeleton.boneCount());
      ASSERT_LT((c.weights->rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-9) << "case " << i;
      for (const AnimationClip& clip : c.clips) (void)clip.clip->at(0.5 * clip.clip->duration());
    } catch (const Error&) {
      ++failed;
    }
    fs::remove(file);
  }
  ::unsetenv("SKINNING_ASSIMP_TIMEOUT");
  EXPECT_EQ(read + failed, 200);
  EXPECT_GT(failed, 0);
  std::printf("assimp fuzz: %d read, %d errors\n", read, failed);
}

}  // namespace
