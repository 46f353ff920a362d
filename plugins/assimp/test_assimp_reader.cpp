// The `assimp` reader on generated fixtures: a skinned Collada tube written as XML text here (and, when Debian's
// Assimp can export FBX, the same scene exported to .fbx and read back). The central check: the framework's linear
// blend skinning of the read character equals sum_j w_j (Global_j(t) * Offset_j) v computed in this file from
// Assimp's own aiScene (node globals from mTransformation, keys interpolated here), to 1e-6 of the diagonal.
// Malformed files (truncated, mutated, garbage, empty, missing) give skinning::Error, never a crash.
#include <gtest/gtest.h>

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
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "assimp_reader.h"
#include "deformer_fixtures.h"
#include "scratch_folder.h"
#include "skinning/animation.h"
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
    // Hat weights centered at 0.5 (Root), 1.5 (Mid), 2.5 (Tip).
    double w[3] = {0, 0, 0};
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

// v' = sum_j w_j (Global_j(t) * Offset_j) v over every mesh with bones (scene order), weights divided by their sum.
Eigen::MatrixXd assimpSkinning(const aiScene* scene, int a, double fileSeconds) {
  std::map<std::string, Eigen::Matrix4d> global;
  nodeGlobals(scene, a, fileSeconds, scene->mRootNode, Eigen::Matrix4d::Identity(), global);
  std::vector<Eigen::Vector3d> out;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (mesh->mNumBones == 0) continue;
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
