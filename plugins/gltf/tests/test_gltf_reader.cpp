// The glTF reader against the glTF 2.0 specification: RiggedSimple (Khronos sample, in ../shared/data/gltf) and
// generated characters with the hard cases, checked by an independent implementation of the specification's
// skinning formula (gltf_test_models.h); and the errors of malformed files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>

#include "deformer_fixtures.h"
#include "gltf_reader.h"
#include "gltf_test_models.h"
#include "scratch_folder.h"
#include "skinning/animation.h"
#include "skinning/error.h"
#include "skinning/node_animation.h"
#include "skinning/session.h"
#include "test_data.h"

namespace {

using namespace skinning;
using skinning::test::frameworkLbs;
using skinning::test::ScratchFolder;
namespace fs = std::filesystem;
namespace gt = skinning::gltf_test;

Character readFile(const fs::path& file) { return plugins::GltfReader().read(file); }

double maxRowDistance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return (A - B).rowwise().norm().maxCoeff();
}

// Times to check a clip at: its keys, the midpoints and thirds between them, and the end.
std::vector<double> checkTimes(const PoseClip& clip) {
  const std::vector<double> keys = clip.keyTimes();
  std::vector<double> times;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    times.push_back(keys[k]);
    if (k + 1 < keys.size())
      for (double f : {0.3, 0.5, 0.77}) times.push_back(keys[k] + f * (keys[k + 1] - keys[k]));
  }
  times.push_back(clip.duration());
  return times;
}

// Every clip of the character, at many times, against the specification's formula; returns the number of checks.
int expectFrameworkMatchesSpec(const Character& c, const tinygltf::Model& model, bool normalizeWeights) {
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  int checks = 0;
  for (std::size_t a = 0; a < c.clips.size(); ++a) {
    const PoseClip& clip = *c.clips[a].clip;
    const double start = gt::firstKeyTime(model, static_cast<int>(a));
    for (double t : checkTimes(clip)) {
      const gt::SpecSkinning spec = gt::specSkinning(model, static_cast<int>(a), start + t, normalizeWeights);
      const double error = maxRowDistance(frameworkLbs(c, clip, t), spec.posed) / diagonal;
      EXPECT_LT(error, 1e-6) << "clip " << a << " ('" << c.clips[a].name << "') at " << t << " s";
      ++checks;
    }
  }
  return checks;
}

// The reader's rest mesh and weights are the file's, in the file's vertex order.
void expectFileOrderAndWeights(const Character& c, const tinygltf::Model& model, bool weightsSumToOne) {
  const gt::SpecSkinning rest = gt::specSkinning(model, -1, 0.0, false);
  ASSERT_EQ(c.mesh.V.rows(), rest.restPositions.rows());
  EXPECT_EQ(maxRowDistance(c.mesh.V, rest.restPositions), 0.0);
  ASSERT_TRUE(c.weights.has_value());
  ASSERT_EQ(c.weights->rows(), c.mesh.V.rows());
  ASSERT_EQ(c.weights->cols(), c.skeleton.boneCount());
  EXPECT_LT((c.weights->rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
  EXPECT_GE(c.weights->minCoeff(), 0.0);
  Eigen::MatrixXd normalized = rest.weights;
  for (Eigen::Index i = 0; i < normalized.rows(); ++i) normalized.row(i) /= normalized.row(i).sum();
  EXPECT_LT((*c.weights - normalized).cwiseAbs().maxCoeff(), 1e-12);
  if (weightsSumToOne) {
    EXPECT_LT((rest.weights.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-6);
  }
}

fs::path riggedSimple() { return test::sharedDataDir() / "gltf" / "RiggedSimple" / "RiggedSimple.gltf"; }

#define REQUIRE_RIGGED_SIMPLE() \
  if (!fs::exists(riggedSimple())) GTEST_SKIP() << riggedSimple() << " not found (is ../shared beside the checkout?)"

// ---------------------------------------------------------------------------------------------------------------
// RiggedSimple

TEST(GltfRiggedSimple, CountsClipsNamesAndWeights) {
  REQUIRE_RIGGED_SIMPLE();
  WarningCollector warnings;
  const Character c = readFile(riggedSimple());
  EXPECT_EQ(c.directory, riggedSimple());
  EXPECT_EQ(c.mesh.vertexCount(), 96);
  EXPECT_EQ(c.mesh.faceCount(), 564 / 3);
  EXPECT_EQ(c.skeleton.boneCount(), 2);
  EXPECT_EQ(c.skeleton.parent(0), -1);
  EXPECT_EQ(c.skeleton.parent(1), 0);
  ASSERT_EQ(c.clips.size(), 2u);
  EXPECT_EQ(c.clips[0].name, "animation 0");
  EXPECT_EQ(c.clips[1].name, "animation 1");
  EXPECT_FALSE(c.animation.has_value());                                     // the host picks the clip
  EXPECT_EQ(c.boneNames, (std::vector<std::string>{"joint 0", "joint 1"}));  // the joints have no names
  const tinygltf::Model model = gt::loadModel(riggedSimple());
  expectFileOrderAndWeights(c, model, true);
  // Bone 1's head (the child joint) is bone 0's tail.
  EXPECT_LT((c.skeleton.tails().row(0) - c.skeleton.heads().row(1)).norm(), 1e-12);
  EXPECT_GT((c.skeleton.tails().row(1) - c.skeleton.heads().row(1)).norm(), 0.0);
  EXPECT_TRUE(warnings.warnings().empty()) << warnings.warnings().front();
}

TEST(GltfRiggedSimple, FrameworkLbsEqualsTheSpecificationsSkinningFormula) {
  REQUIRE_RIGGED_SIMPLE();
  const Character c = readFile(riggedSimple());
  const tinygltf::Model model = gt::loadModel(riggedSimple());
  EXPECT_GT(expectFrameworkMatchesSpec(c, model, false), 10);
  // The clip matrices themselves: NodeAnimation's G_j * IBM_j equal the independent ones (checked on vertices
  // above); the joints really move.
  const auto* clip = dynamic_cast<const NodeAnimation*>(c.clips[1].clip.get());
  ASSERT_NE(clip, nullptr);
  EXPECT_GT(clip->duration(), 1.0);
  const Eigen::MatrixXd start = frameworkLbs(c, *clip, 0.0), middle = frameworkLbs(c, *clip, 0.5 * clip->duration());
  EXPECT_GT(maxRowDistance(start, middle) / boundingBoxDiagonal(c.mesh.V), 0.05);
}

TEST(GltfRiggedSimple, LoadsThroughTheRegistryLikeEveryHost) {
  REQUIRE_RIGGED_SIMPLE();
  Registry registry;
  registry.add(plugins::GltfReader::info());
  const Character all = loadCharacter(registry, riggedSimple());
  ASSERT_TRUE(all.animation.has_value());
  ASSERT_NE(all.animation->clip(), nullptr);
  const Character second = loadCharacter(registry, riggedSimple(), "1");
  ASSERT_TRUE(second.animation.has_value());
  EXPECT_NEAR(second.animation->defaultDuration(), second.clips[1].clip->duration(), 1e-12);
}

// ---------------------------------------------------------------------------------------------------------------
// Generated characters

TEST(GltfGenerated, RegistersForGltfAndGlb) {
  const CharacterReaderInfo info = plugins::GltfReader::info();
  EXPECT_EQ(info.name, "gltf");
  EXPECT_EQ(info.fileExtensions, (std::vector<std::string>{".gltf", ".glb"}));
  ASSERT_TRUE(info.create);
  EXPECT_NE(info.create(info.defaults()), nullptr);
}

TEST(GltfGenerated, HardCasesFollowTheSpecificationsSkinningFormula) {
  const ScratchFolder dir("gltf_hard");
  const tinygltf::Model model = gt::makeCharacter();
  for (auto container : {gt::Container::kGltfExternal, gt::Container::kGlb}) {
    const fs::path file = gt::write(model, dir.path(), "hard", container);
    const Character c = readFile(file);
    const tinygltf::Model written = gt::loadModel(file);
    expectFileOrderAndWeights(c, written, true);
    EXPECT_GE(expectFrameworkMatchesSpec(c, written, false), 20) << file;
  }
}

TEST(GltfGenerated, ScalingJointDrivesLbsWithTheAffineTransform) {
  const ScratchFolder dir("gltf_scale");
  const fs::path file = gt::write(gt::makeCharacter(), dir.path(), "scale", gt::Container::kGlb);
  const Character c = readFile(file);
  // "walk" scales the head by (1.5, 0.7, 1.2) from 0.5 s (STEP): the pose stretches, and LBS follows it exactly.
  const PoseParameters p = c.clips[0].clip->at(0.8);
  ASSERT_FALSE(p.stretch.empty());
  EXPECT_TRUE(forwardKinematics(c.skeleton, p).stretched);
  const gt::SpecSkinning spec = gt::specSkinning(gt::loadModel(file), 0, 0.8, false);
  EXPECT_LT(maxRowDistance(frameworkLbs(c, *c.clips[0].clip, 0.8), spec.posed) / boundingBoxDiagonal(c.mesh.V), 1e-6);
}

TEST(GltfGenerated, SkeletonParentsHeadsTailsAndNames) {
  const ScratchFolder dir("gltf_skeleton");
  const tinygltf::Model model = gt::makeCharacter();
  const Character c = readFile(gt::write(model, dir.path(), "rig", gt::Container::kGlb));
  const Skeleton& s = c.skeleton;
  ASSERT_EQ(s.boneCount(), 5);
  EXPECT_EQ(c.boneNames, (std::vector<std::string>{"hip", "spine", "twin", "head", "prop"}));
  // hip and prop are roots (the helper "Armature" is no bone); spine's parent is hip through "hip_offset".
  EXPECT_EQ(s.parents(), (Eigen::VectorXi(5) << -1, 0, 1, 1, -1).finished());
  EXPECT_EQ(s.roots(), (std::vector<int>{0, 4}));
  // Heads: the translation of inverse(IBM) of each joint.
  const tinygltf::Accessor& ibm = model.accessors[model.skins[0].inverseBindMatrices];
  ASSERT_EQ(ibm.count, 5u);
  for (int k = 0; k < 5; ++k) {
    const auto& data = model.buffers[0].data;
    const auto& view = model.bufferViews[ibm.bufferView];
    Eigen::Matrix4f m;
    std::memcpy(m.data(), data.data() + view.byteOffset + 64 * k, 64);
    const Eigen::Vector3d head = m.cast<double>().inverse().topRightCorner<3, 1>();
    EXPECT_LT((s.heads().row(k).transpose() - head).norm(), 1e-12) << "bone " << k;
  }
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  auto length = [&](int k) { return (s.tails().row(k) - s.heads().row(k)).norm(); };
  // hip -> spine's head; spine skips twin (same place) and ends at head's head.
  EXPECT_LT((s.tails().row(0) - s.heads().row(1)).norm(), 1e-12);
  EXPECT_LT((s.heads().row(2) - s.heads().row(1)).norm(), 1e-9);
  EXPECT_LT((s.tails().row(1) - s.heads().row(3)).norm(), 1e-12);
  // Leaves: half the parent's length along the joint's +Y; the root leaf prop: 10% of the diagonal.
  EXPECT_NEAR(length(2), 0.5 * length(1), 1e-12);
  EXPECT_NEAR(length(3), 0.5 * length(1), 1e-12);
  EXPECT_NEAR(length(4), 0.1 * diagonal, 1e-12);
  for (int k = 0; k < 5; ++k) EXPECT_GT(length(k), 0.0);
  // head's +Y in bind space is the Armature's rotated +Y (10 degrees about Z, 5 about X on the way).
  const Eigen::Vector3d direction = (s.tails().row(3) - s.heads().row(3)).normalized().transpose();
  EXPECT_GT(direction.y(), 0.95);
  EXPECT_LT(direction.x(), -0.1);
}

TEST(GltfGenerated, PrimitivesConcatenateInFileOrderAndLinesAreSkipped) {
  const ScratchFolder dir("gltf_primitives");
  gt::CharacterOptions options;
  const tinygltf::Model model = gt::makeCharacter(options);
  WarningCollector warnings;
  const Character c = readFile(gt::write(model, dir.path(), "prims", gt::Container::kGltfExternal));
  const int R = options.rings, S = options.sides, split = R / 2;
  const int v0 = (split + 1) * S, v1 = (R - split) * S, v2 = S + 2;
  EXPECT_EQ(c.mesh.vertexCount(), v0 + v1 + v2);
  // TRIANGLES: 2 per quad; the strip: 2 per quad too (the joins' degenerate triangles are dropped); the fan: S.
  EXPECT_EQ(c.mesh.faceCount(), 2 * split * S + 2 * (R - 1 - split) * S + S);
  EXPECT_TRUE(warnings.contains("LINES")) << "the LINES primitive is reported";
  EXPECT_TRUE(warnings.contains("morph-target weight channels ignored"));
  for (Eigen::Index f = 0; f < c.mesh.faceCount(); ++f) {
    EXPECT_GE(c.mesh.F.row(f).minCoeff(), 0);
    EXPECT_LT(c.mesh.F.row(f).maxCoeff(), c.mesh.vertexCount());
  }
  // Each primitive's faces use only its own vertices (offsets applied).
  EXPECT_LT(c.mesh.F.topRows(2 * split * S).maxCoeff(), v0);
  EXPECT_GE(c.mesh.F.bottomRows(S).minCoeff(), v0 + v1);
  // Strip and fan orientation per the specification: every triangle's normal points away from the tube's axis
  // (the TRIANGLES list is wound that way), except the cap's, which point along the axis.
  const tinygltf::Node& armature = model.nodes[0];
  const Eigen::Quaterniond q(armature.rotation[3], armature.rotation[0], armature.rotation[1], armature.rotation[2]);
  const Eigen::Vector3d origin(armature.translation[0], armature.translation[1], armature.translation[2]);
  const Eigen::Vector3d axis = q * Eigen::Vector3d::UnitY();
  const Eigen::Index wall = c.mesh.faceCount() - S;
  for (Eigen::Index f = 0; f < c.mesh.faceCount(); ++f) {
    const Eigen::Vector3d a = c.mesh.V.row(c.mesh.F(f, 0)), b = c.mesh.V.row(c.mesh.F(f, 1)),
                          d = c.mesh.V.row(c.mesh.F(f, 2));
    const Eigen::Vector3d normal = (b - a).cross(d - a), centroid = (a + b + d) / 3 - origin;
    const Eigen::Vector3d outward = f < wall ? Eigen::Vector3d(centroid - centroid.dot(axis) * axis) : axis;
    EXPECT_GT(normal.dot(outward), 0.0) << "face " << f << (f < wall ? " (wall)" : " (cap)");
  }
}

TEST(GltfGenerated, ClipNamesDurationsAndTimeShift) {
  const ScratchFolder dir("gltf_clips");
  const Character c = readFile(gt::write(gt::makeCharacter(), dir.path(), "clips", gt::Container::kGlb));
  ASSERT_EQ(c.clips.size(), 2u);
  EXPECT_EQ(c.clips[0].name, "walk");
  EXPECT_EQ(c.clips[1].name, "animation 1");
  EXPECT_NEAR(c.clips[0].clip->duration(), 1.25, 1e-7);
  EXPECT_NEAR(c.clips[1].clip->duration(), 0.8, 1e-7);  // keys 0.2 .. 1.0: the clip starts at its first key
  EXPECT_NEAR(c.clips[1].clip->keyTimes().front(), 0.0, 1e-12);
}

TEST(GltfGenerated, UnnormalizedWeightsAreRenormalizedWithOneWarning) {
  const ScratchFolder dir("gltf_unnormalized");
  gt::CharacterOptions options;
  options.unnormalized = true;
  const fs::path file = gt::write(gt::makeCharacter(options), dir.path(), "heavy", gt::Container::kGlb);
  WarningCollector warnings;
  const Character c = readFile(file);
  int count = 0;
  for (const auto& w : warnings.warnings())
    if (w.find("do not sum to 1") != std::string::npos) ++count;
  EXPECT_EQ(count, 1);
  // Every third vertex of primitive 0 (27 of 45) carries 1.25 x its weights, prop's share aside.
  const int affected = ((options.rings / 2 + 1) * options.sides + 1) / 3;
  EXPECT_TRUE(warnings.contains(std::to_string(affected) + " of " + std::to_string(c.mesh.vertexCount())))
      << warnings.warnings().front();
  const tinygltf::Model model = gt::loadModel(file);
  expectFileOrderAndWeights(c, model, false);
  expectFrameworkMatchesSpec(c, model, true);
}

TEST(GltfGenerated, GlbAndBothGltfFormsReadIdentically) {
  const ScratchFolder dir("gltf_containers");
  const tinygltf::Model model = gt::makeCharacter();
  const Character glb = readFile(gt::write(model, dir.path(), "same", gt::Container::kGlb));
  for (auto container : {gt::Container::kGltfExternal, gt::Container::kGltfEmbedded}) {
    const Character other = readFile(gt::write(model, dir.path(), "same", container));
    EXPECT_EQ(glb.mesh.V, other.mesh.V);
    EXPECT_EQ(glb.mesh.F, other.mesh.F);
    EXPECT_EQ(*glb.weights, *other.weights);
    EXPECT_EQ(glb.skeleton.heads(), other.skeleton.heads());
    EXPECT_EQ(glb.skeleton.tails(), other.skeleton.tails());
    EXPECT_EQ(glb.skeleton.parents(), other.skeleton.parents());
    EXPECT_EQ(glb.boneNames, other.boneNames);
    ASSERT_EQ(glb.clips.size(), other.clips.size());
    for (std::size_t a = 0; a < glb.clips.size(); ++a) {
      EXPECT_EQ(glb.clips[a].name, other.clips[a].name);
      for (double t : checkTimes(*glb.clips[a].clip)) {
        const PoseParameters p = glb.clips[a].clip->at(t), q = other.clips[a].clip->at(t);
        for (std::size_t k = 0; k < p.local.size(); ++k) {
          EXPECT_EQ(p.local[k].coeffs(), q.local[k].coeffs());
          EXPECT_EQ(p.translation[k], q.translation[k]);
        }
      }
    }
  }
}

TEST(GltfGenerated, NoInverseBindMatricesMeansIdentity) {
  const ScratchFolder dir("gltf_noibm");
  gt::CharacterOptions options;
  options.inverseBind = false;
  const fs::path file = gt::write(gt::makeCharacter(options), dir.path(), "noibm", gt::Container::kGltfEmbedded);
  const Character c = readFile(file);  // no error
  // Every head is at the origin (inverse(identity)); the tails still give non-zero bones.
  EXPECT_EQ(c.skeleton.heads().cwiseAbs().maxCoeff(), 0.0);
  for (int k = 0; k < c.skeleton.boneCount(); ++k)
    EXPECT_GT((c.skeleton.tails().row(k) - c.skeleton.heads().row(k)).norm(), 0.0);
  expectFrameworkMatchesSpec(c, gt::loadModel(file), false);
}

TEST(GltfGenerated, SeveralSkinnedNodesWithOneSkinAreMerged) {
  const ScratchFolder dir("gltf_merge");
  tinygltf::Model model = gt::makeCharacter();
  // A second skinned node with a copy of the mesh (as exporters write clothes), and a third sharing mesh 0.
  model.meshes.push_back(model.meshes[0]);
  tinygltf::Node clothes;
  clothes.name = "clothes";
  clothes.mesh = 1;
  clothes.skin = 0;
  tinygltf::Node instance = clothes;
  instance.mesh = 0;
  model.nodes.push_back(clothes);
  model.nodes.push_back(instance);
  const Character one = readFile(gt::write(gt::makeCharacter(), dir.path(), "one", gt::Container::kGlb));
  const fs::path file = gt::write(model, dir.path(), "two", gt::Container::kGlb);
  const Character two = readFile(file);
  EXPECT_EQ(two.mesh.vertexCount(), 2 * one.mesh.vertexCount());  // mesh 0 once, then mesh 1
  EXPECT_EQ(two.mesh.faceCount(), 2 * one.mesh.faceCount());
  EXPECT_EQ(two.mesh.V.bottomRows(one.mesh.vertexCount()), one.mesh.V);
  expectFrameworkMatchesSpec(two, gt::loadModel(file), false);
}

TEST(GltfGenerated, SparsePositionsAreSubstituted) {
  const ScratchFolder dir("gltf_sparse");
  tinygltf::Model model = gt::makeCharacter();
  gt::ModelBuilder extra;
  extra.model = model;
  // Move vertex 3 of primitive 0 to (7, 8, 9) through a sparse substitution.
  const int indices = extra.integers({3}, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  const int values = extra.floats({7, 8, 9}, TINYGLTF_TYPE_VEC3);
  tinygltf::Accessor& position = extra.model.accessors[extra.model.meshes[0].primitives[0].attributes["POSITION"]];
  position.sparse.isSparse = true;
  position.sparse.count = 1;
  position.sparse.indices.bufferView = extra.model.accessors[indices].bufferView;
  position.sparse.indices.byteOffset = 0;
  position.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  position.sparse.values.bufferView = extra.model.accessors[values].bufferView;
  position.sparse.values.byteOffset = 0;
  // tinygltf 2.7 writes sparse accessors; read the file back.
  const Character c = readFile(gt::write(extra.model, dir.path(), "sparse", gt::Container::kGlb));
  EXPECT_EQ(c.mesh.V.row(3), Eigen::RowVector3d(7, 8, 9));
  EXPECT_NE(c.mesh.V.row(4), Eigen::RowVector3d(7, 8, 9));
}

// ---------------------------------------------------------------------------------------------------------------
// Malformed files: FileError naming the file and the problem.

// Reads the file, expecting a FileError whose message names the file and contains every fragment.
void expectFileError(const fs::path& file, const std::vector<std::string>& fragments) {
  try {
    readFile(file);
    ADD_FAILURE() << "no error for " << file;
  } catch (const FileError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.file(), file.string());
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    for (const auto& f : fragments) EXPECT_NE(message.find(f), std::string::npos) << "'" << f << "' in: " << message;
  }
}

int attribute(const tinygltf::Model& m, const std::string& name, int primitive = 0) {
  return m.meshes[0].primitives[primitive].attributes.at(name);
}

unsigned char* bytesOf(tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors[accessor];
  return m.buffers[0].data.data() + m.bufferViews[a.bufferView].byteOffset + a.byteOffset;
}

TEST(GltfBadFiles, TruncatedBin) {
  const ScratchFolder dir("gltf_truncated");
  const fs::path file = gt::write(gt::makeCharacter(), dir.path(), "cut", gt::Container::kGltfExternal);
  const fs::path bin = dir.path() / "cut.bin";
  fs::resize_file(bin, fs::file_size(bin) / 2);
  expectFileError(file, {"tinygltf cannot load it", "cut.bin"});
}

TEST(GltfBadFiles, BufferViewBeyondTheBuffer) {
  const ScratchFolder dir("gltf_view");
  tinygltf::Model model = gt::makeCharacter();
  // The buffer itself is consistent with its byteLength; the view of primitive 1's positions is not.
  const int view = model.accessors[attribute(model, "POSITION", 1)].bufferView;
  model.bufferViews[view].byteLength += model.buffers[0].data.size();
  expectFileError(
      gt::write(model, dir.path(), "view", gt::Container::kGlb),
      {"POSITION of mesh 0 ('tube') primitive 1", "bufferView " + std::to_string(view), "beyond the end of buffer 0"});
}

TEST(GltfBadFiles, AccessorBeyondItsBufferView) {
  const ScratchFolder dir("gltf_accessor");
  tinygltf::Model model = gt::makeCharacter();
  const int position = attribute(model, "POSITION", 1);
  model.accessors[position].count += 1;
  expectFileError(gt::write(model, dir.path(), "acc", gt::Container::kGlb),
                  {"POSITION of mesh 0 ('tube') primitive 1", "accessor " + std::to_string(position),
                   "beyond the end of bufferView"});
  model = gt::makeCharacter();
  model.accessors[attribute(model, "WEIGHTS_0")].byteOffset = 8;
  expectFileError(gt::write(model, dir.path(), "offset", gt::Container::kGlb), {"WEIGHTS_0", "beyond the end"});
}

TEST(GltfBadFiles, WrongAccessorTypeOrComponentType) {
  const ScratchFolder dir("gltf_types");
  tinygltf::Model model = gt::makeCharacter();
  model.accessors[attribute(model, "POSITION")].type = TINYGLTF_TYPE_VEC4;
  expectFileError(gt::write(model, dir.path(), "vec4", gt::Container::kGlb), {"POSITION", "is VEC4, expected VEC3"});
  model = gt::makeCharacter();
  model.accessors[attribute(model, "JOINTS_0")].componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  expectFileError(gt::write(model, dir.path(), "float", gt::Container::kGlb),
                  {"JOINTS_0", "FLOAT, expected UNSIGNED_BYTE, UNSIGNED_SHORT"});
  model = gt::makeCharacter();
  model.accessors[model.skins[0].inverseBindMatrices].type = TINYGLTF_TYPE_MAT3;
  expectFileError(gt::write(model, dir.path(), "mat3", gt::Container::kGlb), {"inverseBindMatrices", "MAT3"});
}

TEST(GltfBadFiles, JointIndexBeyondTheSkin) {
  const ScratchFolder dir("gltf_joint");
  tinygltf::Model model = gt::makeCharacter();
  const int joints = attribute(model, "JOINTS_0");
  bytesOf(model, joints)[4 * 2 + 1] = 5;  // vertex 2, second influence: joint 5 of 0..4
  expectFileError(gt::write(model, dir.path(), "joint", gt::Container::kGlb),
                  {"JOINTS_0 of mesh 0 ('tube') primitive 0", "accessor " + std::to_string(joints), "vertex 2",
                   "joint 5", "5 joints"});
}

TEST(GltfBadFiles, NanPosition) {
  const ScratchFolder dir("gltf_nan");
  tinygltf::Model model = gt::makeCharacter();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bytesOf(model, attribute(model, "POSITION")) + 12 * 7 + 4, &nan, 4);
  expectFileError(gt::write(model, dir.path(), "nan", gt::Container::kGltfEmbedded),
                  {"POSITION", "element 7 is not finite"});
}

TEST(GltfBadFiles, NoSkinnedMesh) {
  const ScratchFolder dir("gltf_noskin");
  tinygltf::Model model = gt::makeCharacter();
  for (auto& n : model.nodes) n.skin = -1;
  expectFileError(gt::write(model, dir.path(), "static", gt::Container::kGlb), {"no skinned mesh"});
}

TEST(GltfBadFiles, IndexBeyondThePrimitive) {
  const ScratchFolder dir("gltf_index");
  tinygltf::Model model = gt::makeCharacter();
  const int indices = model.meshes[0].primitives[0].indices;
  const std::uint16_t big = 60000;
  std::memcpy(bytesOf(model, indices) + 2 * 5, &big, 2);
  expectFileError(gt::write(model, dir.path(), "index", gt::Container::kGlb),
                  {"indices of mesh 0 ('tube') primitive 0", "index 60000 at position 5"});
}

TEST(GltfBadFiles, NodeHierarchyErrors) {
  const ScratchFolder dir("gltf_nodes");
  tinygltf::Model model = gt::makeCharacter();
  model.nodes[3].children.push_back(1);  // spine -> hip: a cycle (hip is also Armature's child: two parents)
  expectFileError(gt::write(model, dir.path(), "twice", gt::Container::kGlb), {"is a child of both"});
  model = gt::makeCharacter();
  model.nodes[0].children.push_back(99);
  expectFileError(gt::write(model, dir.path(), "missing", gt::Container::kGlb), {"lists child 99"});
  model = gt::makeCharacter();
  model.skins[0].joints.push_back(1);
  expectFileError(gt::write(model, dir.path(), "dup", gt::Container::kGlb), {"twice"});
}

TEST(GltfBadFiles, AnimationErrors) {
  const ScratchFolder dir("gltf_anim");
  tinygltf::Model model = gt::makeCharacter();
  model.animations[0].samplers[0].interpolation = "BEZIER";
  expectFileError(gt::write(model, dir.path(), "bezier", gt::Container::kGlb), {"animation 0 ('walk')", "BEZIER"});
  model = gt::makeCharacter();
  model.animations[0].samplers[1].output = model.animations[0].samplers[0].output;  // VEC3 for a rotation
  expectFileError(gt::write(model, dir.path(), "vec3", gt::Container::kGlb), {"output of", "expected VEC4"});
  model = gt::makeCharacter();
  model.animations[0].channels[0].target_node = 42;
  expectFileError(gt::write(model, dir.path(), "target", gt::Container::kGlb), {"targets node 42"});
}

TEST(GltfBadFiles, NotAGltfFile) {
  const ScratchFolder dir("gltf_garbage");
  const fs::path text = dir.path() / "garbage.gltf";
  std::ofstream(text) << "this is not JSON {";
  expectFileError(text, {"is not valid JSON", "line 1, column 2"});
  const fs::path glb = dir.path() / "short.glb";
  std::ofstream(glb) << "glTF";
  expectFileError(glb, {});
  const fs::path empty = dir.path() / "empty.glb";
  std::ofstream{empty};
  expectFileError(empty, {"too short"});
  expectFileError(dir.path() / "absent.gltf", {"no such file"});
  fs::create_directories(dir.path() / "folder.gltf");
  expectFileError(dir.path() / "folder.gltf", {"is a folder"});
}

// ---------------------------------------------------------------------------------------------------------------
// The whole character: every skinned mesh with its skin, meshes that hang below joints, and what became of each part.

// Rest-pose positions of the joints' nodes as nodes (the makeCharacter rig): 0 Armature, 1 hip, 2 hip_offset,
// 3 spine, 4 twin, 5 head, 6 prop, 7 body.
constexpr int kArmature = 0, kHip = 1, kSpine = 3, kHead = 5;

// With SKINNING_GLTF_KEEP=DIR set, a copy of a generated file goes to DIR (to look at it with `skinning info`).
void keepForInspection(const fs::path& file) {
  const char* dir = std::getenv("SKINNING_GLTF_KEEP");
  if (dir == nullptr || *dir == 0) return;
  fs::create_directories(dir);
  fs::copy_file(file, fs::path(dir) / file.filename(), fs::copy_options::overwrite_existing);
}

// The largest distance between the framework's LBS and the specification's skinning over every clip, at the times
// checkTimes gives, divided by the bounding-box diagonal.
double worstSpecError(const Character& c, const tinygltf::Model& model, bool normalizeWeights) {
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  double worst = 0;
  for (std::size_t a = 0; a < c.clips.size(); ++a) {
    const double start = gt::firstKeyTime(model, static_cast<int>(a));
    for (double t : checkTimes(*c.clips[a].clip)) {
      const gt::SpecSkinning spec = gt::specSkinning(model, static_cast<int>(a), start + t, normalizeWeights);
      worst = std::max(worst, maxRowDistance(frameworkLbs(c, *c.clips[a].clip, t), spec.posed) / diagonal);
    }
  }
  return worst;
}

int vertexCountOfTriangles(const tinygltf::Model& m, int mesh) {
  int count = 0;
  for (const auto& p : m.meshes[mesh].primitives)
    if (p.mode >= TINYGLTF_MODE_TRIANGLES) count += static_cast<int>(m.accessors[p.attributes.at("POSITION")].count);
  return count;
}

// makeCharacter plus `copies` copies of the tube, each on its own node with its own skin: the same joints and
// inverse bind matrices listed in another order (JOINTS_n index each skin's own list), and in the last copy "prop"
// replaced by a new joint "tail" below hip (a bone only that skin brings).
tinygltf::Model multiSkin(int copies) {
  gt::ModelBuilder b;
  b.model = gt::makeCharacter();
  tinygltf::Model& m = b.model;
  const std::vector<int> joints0 = m.skins[0].joints;
  const std::vector<Eigen::Matrix4d> ibm0 = gt::inverseBindMatrices(m, 0);
  const int tail = b.node("tail", {0.3, 0.1, 0});
  m.nodes[kHip].children.push_back(tail);
  for (int c = 0; c < copies; ++c) {
    std::vector<int> joints;
    std::vector<Eigen::Matrix4d> ibm;
    for (std::size_t k = 0; k < joints0.size(); ++k) {
      const std::size_t j = (k + static_cast<std::size_t>(c) + 1) % joints0.size();
      joints.push_back(joints0[j]);
      ibm.push_back(ibm0[j]);
      if (c == copies - 1 && joints.back() == joints0[4]) {
        joints.back() = tail;
        ibm.back() = gt::restGlobal(m, tail).inverse();
      }
    }
    const int skin = gt::addSkin(b, "skin copy " + std::to_string(c), joints, ibm);
    m.meshes.push_back(m.meshes[0]);
    m.meshes.back().name = "tube " + std::to_string(c + 1);
    const int node = b.node("body " + std::to_string(c + 1));
    m.nodes[node].mesh = static_cast<int>(m.meshes.size()) - 1;
    m.nodes[node].skin = skin;
    m.nodes[kArmature].children.push_back(node);
  }
  return m;
}

TEST(GltfWholeCharacter, EverySkinnedMeshIsReadAndSkinsSharingJointsAreOneSkeleton) {
  const ScratchFolder dir("gltf_multiskin");
  const int copies = 5;
  const tinygltf::Model model = multiSkin(copies);
  const fs::path file = gt::write(model, dir.path(), "multi", gt::Container::kGlb);
  keepForInspection(file);
  WarningCollector warnings;
  const Character c = readFile(file);
  const tinygltf::Model written = gt::loadModel(file);
  int total = 0;
  for (int mesh = 0; mesh <= copies; ++mesh) total += vertexCountOfTriangles(written, mesh);
  // Before: only the first skin's mesh (total / 6 vertices) was read.
  EXPECT_EQ(c.mesh.vertexCount(), total);
  EXPECT_EQ(total, (copies + 1) * vertexCountOfTriangles(written, 0));
  // Bones: skin 0's five joints in its order, then "tail" from the last copy.
  EXPECT_EQ(c.boneNames, (std::vector<std::string>{"hip", "spine", "twin", "head", "prop", "tail"}));
  EXPECT_EQ(c.skeleton.parents(), (Eigen::VectorXi(6) << -1, 0, 1, 1, -1, 0).finished());
  const gt::SpecSkinning rest = gt::specSkinning(written, -1, 0.0, false);
  EXPECT_EQ(rest.bones, (std::vector<int>{1, 3, 4, 5, 6, 8}));
  expectFileOrderAndWeights(c, written, true);  // positions as in the file, JOINTS_n remapped to the merged bones
  EXPECT_GE(expectFrameworkMatchesSpec(c, written, false), 20);
  std::cout << "  multi-skin: " << c.mesh.vertexCount()
            << " vertices read (the first skin's mesh: " << vertexCountOfTriangles(written, 0)
            << "), max LBS error / diagonal " << worstSpecError(c, written, false) << "\n";
  // The copies reuse the tube's JOINTS_n data, but their skins list the joints in another order: JOINTS_n index k of
  // copy c names joint (k + c + 1) % 5 of skin 0, so its weights are the tube's with the columns moved there.
  const Eigen::Index n0 = vertexCountOfTriangles(written, 0);
  for (int copy = 0; copy + 1 < copies; ++copy)
    for (int k = 0; k < 5; ++k)
      EXPECT_EQ(c.weights->col((k + copy + 1) % 5).segment((copy + 1) * n0, n0), c.weights->col(k).head(n0))
          << "copy " << copy << " joint " << k;
  EXPECT_FALSE(warnings.contains("use other skins"));
}

TEST(GltfWholeCharacter, PartsListEveryMeshNodeAndSkin) {
  const ScratchFolder dir("gltf_parts");
  tinygltf::Model model = multiSkin(2);
  // A second node with mesh 0 and skin 0 (read once) and one with mesh 0 and skin 1 (read again, with skin 1).
  for (int skin : {0, 1}) {
    tinygltf::Node node;
    node.name = "again " + std::to_string(skin);
    node.mesh = 0;
    node.skin = skin;
    model.nodes.push_back(node);
  }
  // An unused skin.
  model.skins.push_back(model.skins[0]);
  model.skins.back().name = "spare";
  const fs::path file = gt::write(model, dir.path(), "parts", gt::Container::kGlb);
  const Character c = readFile(file);
  const int n0 = vertexCountOfTriangles(model, 0);
  EXPECT_EQ(c.mesh.vertexCount(), 4 * n0);  // mesh 0 (skin 0), tube 1, tube 2, mesh 0 with skin 1
  for (const auto& p : c.parts) std::cout << "  " << p.part << " -> " << p.outcome << "\n";
  // Mesh nodes: body, body 1, body 2, again 0, again 1 (each LINES primitive once per mesh), the 4 skins, and the
  // morph-target weight channel of animation 1.
  ASSERT_EQ(c.parts.size(), 5u + 3u + 4u + 1u);
  EXPECT_EQ(c.parts[12].part, "animations: 1 morph-target weight channels");
  EXPECT_EQ(c.parts[12].outcome, "ignored: morph targets are not supported");
  const std::string n = std::to_string(n0);
  EXPECT_EQ(c.parts[0].part, "mesh 0 ('tube') on node 7 ('body'): " + n + " vertices");
  EXPECT_EQ(c.parts[0].outcome, "skinned by skin 0 ('rig'): vertices 0.." + std::to_string(n0 - 1));
  EXPECT_EQ(c.parts[1].part, "mesh 0 ('tube') primitive 3: LINES");
  EXPECT_EQ(c.parts[1].outcome, "left out: it draws no triangles");
  EXPECT_EQ(c.parts[2].outcome, "skinned by skin 1 ('skin copy 0'): vertices " + n + ".." + std::to_string(2 * n0 - 1));
  EXPECT_EQ(c.parts[6].part, "mesh 0 ('tube') on node 11 ('again 0'): " + n + " vertices");
  EXPECT_EQ(c.parts[6].outcome, "skinned by skin 0 ('rig'): the vertices 0.." + std::to_string(n0 - 1) +
                                    " of node 7 ('body') (the same mesh and skin, read once)");
  EXPECT_EQ(c.parts[7].outcome, "skinned by skin 1 ('skin copy 0'): vertices " + std::to_string(3 * n0) + ".." +
                                    std::to_string(4 * n0 - 1));
  EXPECT_EQ(c.parts[8].part, "skin 0 ('rig'): 5 joints");
  EXPECT_EQ(c.parts[8].outcome, "the skeleton's first skin: bones 0..4");
  EXPECT_EQ(c.parts[9].outcome,
            "merged into the skeleton (the same joints and inverse bind matrices as skin 0 ('rig'))");
  EXPECT_EQ(c.parts[10].outcome,
            "merged into the skeleton (4 joints shared with skin 0 ('rig'), the same inverse bind matrices); 1 more "
            "joint as bone 5");
  EXPECT_EQ(c.parts[11].part, "skin 3 ('spare'): 5 joints");
  EXPECT_EQ(c.parts[11].outcome, "not read: no mesh node uses it");
  expectFrameworkMatchesSpec(c, gt::loadModel(file), false);
}

// Skin 1 binds the same joints as skin 0 in another mesh space: IBM_1 = IBM_0 * T, its mesh stored as T^-1 v; with
// a new joint of its own ("tail", IBM in skin 1's space).
TEST(GltfWholeCharacter, SkinsBoundInAnotherMeshSpaceAreTransformedExactly) {
  const ScratchFolder dir("gltf_meshspace");
  gt::ModelBuilder b;
  b.model = gt::makeCharacter();
  tinygltf::Model& m = b.model;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = 1.5 * Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.2, 1, 0.3).normalized()).toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(1, -2, 0.5);
  const int tail = b.node("tail", {0.3, 0.1, 0});
  m.nodes[kHip].children.push_back(tail);
  std::vector<int> joints = m.skins[0].joints;
  std::vector<Eigen::Matrix4d> ibm = gt::inverseBindMatrices(m, 0);
  joints.push_back(tail);
  ibm.push_back(gt::restGlobal(m, tail).inverse());
  for (auto& x : ibm) x = x * T;
  const int skin = gt::addSkin(b, "other space", joints, ibm);
  m.meshes.push_back(m.meshes[0]);
  const int mesh = static_cast<int>(m.meshes.size()) - 1;
  gt::transformPositions(b, mesh, T.inverse());
  const int node = b.node("clothes");
  m.nodes[node].mesh = mesh;
  m.nodes[node].skin = skin;
  const fs::path file = gt::write(m, dir.path(), "space", gt::Container::kGlb);
  keepForInspection(file);
  const Character c = readFile(file);
  const tinygltf::Model written = gt::loadModel(file);
  const Eigen::Index n0 = vertexCountOfTriangles(written, 0);
  ASSERT_EQ(c.mesh.vertexCount(), 2 * n0);
  // In skin 0's space the second mesh is the first one again (float32 storage of T^-1 v aside).
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  const double same = maxRowDistance(c.mesh.V.bottomRows(n0), c.mesh.V.topRows(n0)) / diagonal;
  EXPECT_LT(same, 1e-6);
  EXPECT_EQ(c.skeleton.boneCount(), 6);
  const double worst = worstSpecError(c, written, false);
  EXPECT_LT(worst, 1e-6);
  std::cout << "  mesh-space merge: max LBS error / diagonal " << worst << ", copy vs original " << same << "\n";
  const auto skin1 = std::find_if(c.parts.begin(), c.parts.end(),
                                  [](const ImportedPart& p) { return p.part == "skin 1 ('other space'): 6 joints"; });
  ASSERT_NE(skin1, c.parts.end());
  EXPECT_EQ(skin1->outcome,
            "merged into the skeleton, bound in another mesh space: its meshes transformed into skin 0 ('rig')'s (5 "
            "joints shared with skin 0 ('rig')); 1 more joint as bone 5");
  const auto clothes = std::find_if(c.parts.begin(), c.parts.end(), [](const ImportedPart& p) {
    return p.part.find("on node 9 ('clothes')") != std::string::npos;
  });
  ASSERT_NE(clothes, c.parts.end());
  EXPECT_EQ(clothes->outcome, "skinned by skin 1 ('other space') (moved into the first skin's mesh space): vertices " +
                                  std::to_string(n0) + ".." + std::to_string(2 * n0 - 1));
}

TEST(GltfWholeCharacter, SkinsBindingASharedJointInconsistentlyAreRefusedByName) {
  const ScratchFolder dir("gltf_inconsistent");
  for (int variant = 0; variant < 2; ++variant) {
    gt::ModelBuilder b;
    b.model = gt::makeCharacter();
    tinygltf::Model& m = b.model;
    std::vector<Eigen::Matrix4d> ibm = gt::inverseBindMatrices(m, 0);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topRightCorner<3, 1>() = Eigen::Vector3d(0.25, 0, 0);
    if (variant == 0) {
      ibm[1] = ibm[1] * T;  // spine alone bound elsewhere
    } else {
      for (auto& x : ibm) x = x * T;  // another mesh space ...
      ibm[3] = ibm[3] * T;            // ... except head, moved twice
    }
    const int skin = gt::addSkin(b, "odd", m.skins[0].joints, ibm);
    m.meshes.push_back(m.meshes[0]);
    const int node = b.node("clothes");
    m.nodes[node].mesh = static_cast<int>(m.meshes.size()) - 1;
    m.nodes[node].skin = skin;
    const std::string joint = variant == 0 ? "node 3 ('spine')" : "node 5 ('head')";
    expectFileError(
        gt::write(m, dir.path(), "odd" + std::to_string(variant), gt::Container::kGlb),
        {"skin 1 ('odd') and skin 0 ('rig') bind joint " + joint + " differently", "cannot be one skeleton"});
  }
}

// A hat below the head through a non-joint pivot: no skin, it follows the head rigidly; the ground has no joint
// above it and is not read.
tinygltf::Model withHat(bool animatedPivot) {
  gt::ModelBuilder b;
  b.model = gt::makeCharacter();
  tinygltf::Model& m = b.model;
  const int pivot = b.node("hat_pivot", {0, 0.3, 0.1}, Eigen::Vector4d(std::sin(0.2), 0, 0, std::cos(0.2)));
  const int hat = b.node("hat", {0.1, 0.2, 0}, Eigen::Vector4d(0, std::sin(0.3), 0, std::cos(0.3)), {1, 0.5, 1});
  m.nodes[kHead].children.push_back(pivot);
  m.nodes[pivot].children.push_back(hat);
  m.nodes[hat].mesh = gt::addBox(b, "hat", {0, 0.1, 0}, 0.3);
  const int ground = b.node("ground", {0, -1, 0});
  m.nodes[ground].mesh = gt::addBox(b, "ground", Eigen::Vector3d::Zero(), 5);
  m.scenes[0].nodes.push_back(ground);
  if (animatedPivot) {
    tinygltf::Animation& walk = m.animations[0];
    tinygltf::AnimationSampler s = walk.samplers[0];
    s.output = b.floats({0, 0.3f, 0.1f, 0, 0.5f, 0.1f, 0, 0.3f, 0.2f}, TINYGLTF_TYPE_VEC3);
    walk.samplers.push_back(s);
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(walk.samplers.size()) - 1;
    channel.target_node = pivot;
    channel.target_path = "translation";
    walk.channels.push_back(channel);
  }
  return m;
}

TEST(GltfWholeCharacter, MeshBelowAJointFollowsItRigidlyAndStaticMeshesAreListedNotRead) {
  const ScratchFolder dir("gltf_rigid");
  const fs::path file = gt::write(withHat(false), dir.path(), "hat", gt::Container::kGlb);
  keepForInspection(file);
  WarningCollector warnings;
  const Character c = readFile(file);
  const tinygltf::Model written = gt::loadModel(file);
  const int n0 = vertexCountOfTriangles(written, 0);
  ASSERT_EQ(c.mesh.vertexCount(), n0 + 8);  // the tube and the hat; not the ground
  EXPECT_EQ(c.mesh.faceCount() - 12,
            readFile(gt::write(gt::makeCharacter(), dir.path(), "plain", gt::Container::kGlb)).mesh.faceCount());
  // The hat's rows: weight 1 on the head.
  EXPECT_EQ(c.weights->bottomRows(8).col(3), Eigen::VectorXd::Ones(8));
  EXPECT_EQ(c.weights->bottomRows(8).sum(), 8.0);
  // At every time of both clips (the head translates with hip, rotates with spine, scales) the hat is where glTF
  // draws it, G_hat(t) v, and the tube follows the specification's formula.
  EXPECT_GE(expectFrameworkMatchesSpec(c, written, false), 20);
  std::cout << "  rigid hat: max LBS error / diagonal " << worstSpecError(c, written, false) << "\n";
  // And at rest, the hat in bind space is G_hat(rest) v (the bind pose of this rig is its rest pose).
  const Eigen::Matrix4d G = gt::restGlobal(written, 9);
  const gt::SpecSkinning rest = gt::specSkinning(written, -1, 0.0, false);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d expected = (G * rest.restPositions.row(n0 + i).transpose().homogeneous()).head<3>();
    EXPECT_LT((c.mesh.V.row(n0 + i).transpose() - expected).norm(), 1e-6);
  }
  // Parts: body, its LINES primitive, hat, ground, skin 0, the morph weight channel.
  ASSERT_EQ(c.parts.size(), 6u);
  EXPECT_EQ(c.parts[2].part, "mesh 1 ('hat') on node 9 ('hat'): 8 vertices");
  EXPECT_EQ(c.parts[2].outcome, "follows joint node 5 ('head') rigidly (bone 3, weight 1): vertices " +
                                    std::to_string(n0) + ".." + std::to_string(n0 + 7));
  EXPECT_EQ(c.parts[3].part, "mesh 2 ('ground') on node 10 ('ground'): 8 vertices");
  EXPECT_EQ(c.parts[3].outcome, "not read: it does not move with the skeleton (no skin, no joint above it)");
  EXPECT_TRUE(warnings.contains("1 mesh node not read"))
      << (warnings.warnings().empty() ? "" : warnings.warnings().back());
}

TEST(GltfWholeCharacter, MeshBelowAJointThroughAnAnimatedNodeIsRefused) {
  const ScratchFolder dir("gltf_rigid_animated");
  expectFileError(gt::write(withHat(true), dir.path(), "hat", gt::Container::kGlb),
                  {"mesh 1 on node 9 ('hat') hangs below joint node 5 ('head')", "node 8 ('hat_pivot') between them",
                   "animation 0 ('walk')", "would not follow the joint rigidly"});
}

TEST(GltfWholeCharacter, Gltf1IsRefusedWithAConversionHint) {
  const ScratchFolder dir("gltf_one");
  const fs::path file = dir.path() / "old.gltf";
  std::ofstream(file) << R"({"asset": {"version": "1.0"}, "scene": "defaultScene",
    "scenes": {"defaultScene": {"nodes": ["node_1"]}},
    "nodes": {"node_1": {"meshes": ["mesh_1"], "name": "box", "children": []}},
    "meshes": {"mesh_1": {"primitives": [{"attributes": {"POSITION": "accessor_1"}, "indices": "accessor_2",
                                           "material": "material_1", "mode": 4}]}},
    "accessors": {"accessor_1": {"bufferView": "view_1", "byteOffset": 0, "byteStride": 12, "componentType": 5126,
                                 "count": 3, "type": "VEC3"},
                  "accessor_2": {"bufferView": "view_1", "byteOffset": 36, "componentType": 5123, "count": 3,
                                 "type": "SCALAR"}},
    "bufferViews": {"view_1": {"buffer": "buffer_1", "byteOffset": 0, "byteLength": 42}},
    "buffers": {"buffer_1": {"uri": "old.bin", "byteLength": 42, "type": "arraybuffer"}},
    "materials": {"material_1": {"values": {}}}})";
  expectFileError(file, {"is glTF 1.0 (asset.version 1.0); only glTF 2.0 is supported: convert it, e.g. with the "
                         "Khronos glTF 1.0-to-2.0 converter"});
  // Binary glTF 1.0 (KHR_binary_glTF): version 1 in the header.
  const fs::path glb = dir.path() / "old.glb";
  const std::string json = R"({"asset":{"version":"1.0"}})";
  std::string bytes = "glTF";
  auto u32 = [&](std::uint32_t v) { bytes.append(reinterpret_cast<const char*>(&v), 4); };
  u32(1);
  u32(static_cast<std::uint32_t>(20 + json.size()));
  u32(static_cast<std::uint32_t>(json.size()));
  u32(0);
  bytes += json;
  std::ofstream(glb, std::ios::binary) << bytes;
  expectFileError(glb, {"is glTF 1.0 (binary glTF version 1); only glTF 2.0 is supported"});
}

// CesiumMan: Khronos glTF sample model by Cesium (https://cesium.com/), CC BY 4.0 (see the README.md beside it in
// the shared data folder; the file is read from there, never copied into the repository).
fs::path cesiumMan() { return test::sharedDataDir() / "gltf" / "CesiumMan" / "CesiumMan.glb"; }

TEST(GltfCesiumMan, EveryVertexIsReadAndFollowsTheSpecification) {
  if (!fs::exists(cesiumMan())) GTEST_SKIP() << cesiumMan() << " not found";
  const Character c = readFile(cesiumMan());
  const tinygltf::Model model = gt::loadModel(cesiumMan());
  int total = 0, meshNodes = 0;
  for (const auto& node : model.nodes)
    if (node.mesh >= 0) {
      ++meshNodes;
      total += vertexCountOfTriangles(model, node.mesh);
    }
  EXPECT_EQ(meshNodes, 1);
  EXPECT_EQ(c.mesh.vertexCount(), total);
  EXPECT_EQ(total, 3273);
  EXPECT_EQ(c.skeleton.boneCount(), 19);
  EXPECT_EQ(connectedComponents(c.mesh).count, 138);
  expectFileOrderAndWeights(c, model, false);
  EXPECT_GE(expectFrameworkMatchesSpec(c, model, true), 20);
  std::cout << "  CesiumMan: max LBS error / diagonal " << worstSpecError(c, model, true) << "\n";
  ASSERT_FALSE(c.parts.empty());
  EXPECT_EQ(c.parts.front().outcome.rfind("skinned by skin 0", 0), 0u) << c.parts.front().outcome;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// Texture coordinates and the base-colour texture (CesiumMan, Khronos sample, CC BY 4.0: ../shared/data/gltf)

namespace {

// Width and height from a baseline or progressive JPEG's SOF marker, read here without an image library.
std::pair<int, int> jpegSize(const std::vector<unsigned char>& b) {
  for (std::size_t i = 2; i + 9 < b.size();) {
    if (b[i] != 0xff) return {0, 0};
    const int marker = b[i + 1];
    const std::size_t length = (std::size_t{b[i + 2]} << 8) | b[i + 3];
    if (marker == 0xc0 || marker == 0xc1 || marker == 0xc2)
      return {(b[i + 7] << 8) | b[i + 8], (b[i + 5] << 8) | b[i + 6]};
    i += 2 + length;
  }
  return {0, 0};
}

}  // namespace

TEST(GltfTexture, CesiumManCoordinatesAreTheFilesAccessorOneVertexPerPositionAndUv) {
  if (!fs::exists(cesiumMan())) GTEST_SKIP() << cesiumMan() << " not found";
  const Character c = readFile(cesiumMan());
  // The file, read independently: TEXCOORD_0 of mesh 0 primitive 0, FLOAT VEC2, straight from its buffer.
  const tinygltf::Model model = gt::loadModel(cesiumMan());
  const tinygltf::Primitive& prim = model.meshes[0].primitives[0];
  const tinygltf::Accessor& accessor = model.accessors[static_cast<std::size_t>(prim.attributes.at("TEXCOORD_0"))];
  ASSERT_EQ(accessor.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(accessor.bufferView)];
  const std::size_t stride = view.byteStride ? view.byteStride : 8;
  const unsigned char* base =
      model.buffers[static_cast<std::size_t>(view.buffer)].data.data() + view.byteOffset + accessor.byteOffset;
  ASSERT_TRUE(c.textureCoordinates.has_value());
  const Eigen::MatrixXd& uv = *c.textureCoordinates;
  ASSERT_EQ(uv.rows(), static_cast<Eigen::Index>(accessor.count));
  ASSERT_EQ(uv.rows(), c.mesh.vertexCount());
  ASSERT_EQ(uv.cols(), 2);
  EXPECT_EQ(uv.rows(), 3273);
  for (std::size_t i = 0; i < accessor.count; ++i) {
    float u = 0, v = 0;
    std::memcpy(&u, base + i * stride, 4);
    std::memcpy(&v, base + i * stride + 4, 4);
    ASSERT_EQ(uv(static_cast<Eigen::Index>(i), 0), static_cast<double>(u)) << "vertex " << i;
    ASSERT_EQ(uv(static_cast<Eigen::Index>(i), 1), static_cast<double>(v)) << "vertex " << i;
  }
  // The range is the accessor's min and max.
  EXPECT_FLOAT_EQ(static_cast<float>(uv.col(0).minCoeff()), static_cast<float>(accessor.minValues[0]));
  EXPECT_FLOAT_EQ(static_cast<float>(uv.col(1).minCoeff()), static_cast<float>(accessor.minValues[1]));
  EXPECT_FLOAT_EQ(static_cast<float>(uv.col(0).maxCoeff()), static_cast<float>(accessor.maxValues[0]));
  EXPECT_FLOAT_EQ(static_cast<float>(uv.col(1).maxCoeff()), static_cast<float>(accessor.maxValues[1]));
  // Seams stay: vertices at one position with different UVs are separate vertices (brute force over pairs).
  int seamPairs = 0;
  for (Eigen::Index i = 0; i < uv.rows(); ++i)
    for (Eigen::Index j = i + 1; j < uv.rows(); ++j)
      if ((c.mesh.V.row(i) - c.mesh.V.row(j)).squaredNorm() == 0 && (uv.row(i) - uv.row(j)).squaredNorm() > 0)
        ++seamPairs;
  EXPECT_GT(seamPairs, 0) << "CesiumMan has UV seams: one position with several UVs";
}

TEST(GltfTexture, CesiumManBaseColorTextureIsTheFilesJpegAndEveryPartIsNamed) {
  if (!fs::exists(cesiumMan())) GTEST_SKIP() << cesiumMan() << " not found";
  const Character c = readFile(cesiumMan());
  ASSERT_TRUE(c.baseColorTexture.has_value());
  const EncodedImage& image = *c.baseColorTexture;
  EXPECT_EQ(image.mimeType, "image/jpeg");
  EXPECT_TRUE(image.file.empty()) << "embedded in the GLB";
  // The bytes are image 0's bufferView, byte for byte.
  const tinygltf::Model model = gt::loadModel(cesiumMan());
  const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(model.images[0].bufferView)];
  const auto& data = model.buffers[static_cast<std::size_t>(view.buffer)].data;
  ASSERT_EQ(image.encoded.size(), view.byteLength);
  EXPECT_TRUE(std::equal(image.encoded.begin(), image.encoded.end(),
                         data.begin() + static_cast<std::ptrdiff_t>(view.byteOffset)));
  EXPECT_EQ(jpegSize(image.encoded), std::make_pair(1024, 1024));
  EXPECT_EQ(imageMimeType(image.encoded), "image/jpeg");
  // What the file holds and the character does not use is named in the parts.
  auto outcomeOf = [&](const std::string& part) {
    for (const ImportedPart& p : c.parts)
      if (p.part.rfind(part, 0) == 0) return p.outcome;
    return std::string("(no part)");
  };
  EXPECT_NE(outcomeOf("TEXCOORD_0 of 1 primitive").find("texture coordinates of every vertex"), std::string::npos);
  EXPECT_NE(outcomeOf("attributes NORMAL (1 primitive)").find("not read"), std::string::npos);
  EXPECT_NE(outcomeOf("material 0 ('Cesium_Man-effect')").find("base colour: texture 0, the base-colour texture"),
            std::string::npos);
  EXPECT_NE(outcomeOf("material 0 ('Cesium_Man-effect')").find("not read: its colour factors"), std::string::npos);
}

TEST(GltfTexture, ACharacterWithoutTexcoordHasNoCoordinatesAndNoTexture) {
  if (!fs::exists(riggedSimple())) GTEST_SKIP() << riggedSimple() << " not found";
  const Character c = readFile(riggedSimple());
  EXPECT_FALSE(c.textureCoordinates.has_value());
  EXPECT_FALSE(c.baseColorTexture.has_value());
}
