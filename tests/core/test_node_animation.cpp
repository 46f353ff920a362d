// General joint transforms (per-joint translation and stretch in forward
// kinematics) and imported clips (NodeAnimation): each result is checked against
// matrices composed independently in the test.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "core_test_util.h"
#include "skinning/animation.h"
#include "skinning/node_animation.h"
#include "skinning/skin_import.h"

using namespace skinning;
using skinning::test::about;
using skinning::test::throwsError;
using skinning::test::twoBoneChain;

namespace {

Eigen::Matrix4d homogeneous(const Eigen::Matrix<double, 3, 4>& X) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topRows<3>() = X;
  return M;
}

// L_b as a 4 x 4 matrix, written from its definition h + t + q S (x - h).
Eigen::Matrix4d localMatrix(const Eigen::Vector3d& h, const Eigen::Vector3d& t, const Eigen::Quaterniond& q,
                            const Eigen::Matrix3d& S) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = q.toRotationMatrix() * S;
  M.topRightCorner<3, 1>() = h + t - q.toRotationMatrix() * S * h;
  return M;
}

}  // namespace

TEST(GeneralKinematics, JointTranslationMovesTheHeadAndTheChildrenFollow) {
  const Skeleton s = twoBoneChain();
  PoseParameters p = PoseParameters::rest(2);
  p.translation = {Eigen::Vector3d(0, 0.5, 0), Eigen::Vector3d(0.25, 0, 0)};  // a hip, a stretching elbow
  p.local[0] = about(Eigen::Vector3d::UnitZ(), 90);
  const SkeletonPose pose = forwardKinematics(s, p);
  EXPECT_FALSE(pose.stretched);
  // Root: rotated about its moved head (0, 0.5, 0).
  EXPECT_LT((pose.bones[0].apply(Eigen::Vector3d(0, 0, 0)) - Eigen::Vector3d(0, 0.5, 0)).norm(), 1e-15);
  EXPECT_LT((pose.bones[0].apply(Eigen::Vector3d(1, 0, 0)) - Eigen::Vector3d(0, 1.5, 0)).norm(), 1e-15);
  // Child: its head sits 1.25 along the rotated parent axis.
  EXPECT_LT((pose.bones[1].apply(Eigen::Vector3d(1, 0, 0)) - Eigen::Vector3d(0, 1.75, 0)).norm(), 1e-15);
  for (int b = 0; b < 2; ++b) {
    EXPECT_LT((homogeneous(pose.affine[b]).topLeftCorner<3, 3>() - pose.bones[b].rotation.toRotationMatrix()).norm(),
              1e-15);
    EXPECT_LT((pose.affine[b].col(3) - pose.bones[b].translation).norm(), 1e-15);
  }
}

TEST(GeneralKinematics, StretchComposesAsAffineMatricesAndBonesKeepTheRigidPart) {
  const Skeleton s = twoBoneChain();
  PoseParameters p = PoseParameters::rest(2);
  p.local = {about(Eigen::Vector3d(0, 0, 1), 30), about(Eigen::Vector3d(1, 1, 0), -50)};
  p.translation = {Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(0, 0.05, 0)};
  Eigen::Matrix3d S0 = Eigen::Vector3d(2.0, 1.0, 0.5).asDiagonal();
  Eigen::Matrix3d S1 = Eigen::Matrix3d::Identity();
  S1(0, 1) = S1(1, 0) = 0.2;  // symmetric, positive definite
  p.stretch = {S0, S1};
  p.worldTranslation = Eigen::Vector3d(5, 0, 0);
  const SkeletonPose pose = forwardKinematics(s, p);
  EXPECT_TRUE(pose.stretched);
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();
  world.topRightCorner<3, 1>() = p.worldTranslation;
  const Eigen::Matrix4d X0 = localMatrix(s.heads().row(0).transpose(), p.translation[0], p.local[0], S0);
  const Eigen::Matrix4d X1 = X0 * localMatrix(s.heads().row(1).transpose(), p.translation[1], p.local[1], S1);
  EXPECT_LT((homogeneous(pose.affine[0]) - world * X0).norm(), 1e-14);
  EXPECT_LT((homogeneous(pose.affine[1]) - world * X1).norm(), 1e-14);
  // The rigid part: the polar rotation of A, and the head where the affine puts it.
  for (int b = 0; b < 2; ++b) {
    const Eigen::Matrix3d A = pose.affine[b].leftCols<3>();
    const Eigen::Matrix3d R = pose.bones[b].rotation.toRotationMatrix();
    const Eigen::Matrix3d P = R.transpose() * A;  // must be symmetric positive definite
    EXPECT_LT((P - P.transpose()).norm(), 1e-12) << b;
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(P).eigenvalues().minCoeff(), 0.0) << b;
    const Eigen::Vector3d h = s.heads().row(b).transpose();
    EXPECT_LT((pose.bones[b].apply(h) - (A * h + pose.affine[b].col(3))).norm(), 1e-14) << b;
  }
}

TEST(GeneralKinematics, MismatchedJointListsAreErrors) {
  const Skeleton s = twoBoneChain();
  PoseParameters p = PoseParameters::rest(2);
  p.translation = {Eigen::Vector3d::Zero()};
  EXPECT_TRUE(throwsError([&] { forwardKinematics(s, p); }, "1 joint translations for 2 bones"));
  p.translation.clear();
  p.stretch = {Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()};
  EXPECT_TRUE(throwsError([&] { forwardKinematics(s, p); }, "3 joint stretches for 2 bones"));
}

// ---- NodeAnimation ---------------------------------------------------------------------

namespace {

// Node 0: an unanimated "Armature" root translated by (0, 0, 1); node 1: joint 0
// at the armature's origin; node 2: joint 1 one unit along x. The skin is bound in
// this rest pose (IBM = inverse rest global), so the rest pose is the bind pose.
struct Rig {
  NodeHierarchy nodes;
  std::vector<int> joints{1, 2};
  std::vector<Eigen::Matrix4d> inverseBind;
  Skeleton skeleton;
};

Rig makeRig() {
  Rig r;
  r.nodes.parent = {-1, 0, 1};
  r.nodes.rest.resize(3);
  r.nodes.rest[0].translation = Eigen::Vector3d(0, 0, 1);
  r.nodes.rest[2].translation = Eigen::Vector3d(1, 0, 0);
  const Eigen::Matrix4d G0 = r.nodes.rest[0].matrix(), G1 = G0 * r.nodes.rest[1].matrix(),
                        G2 = G1 * r.nodes.rest[2].matrix();
  r.inverseBind = {G1.inverse(), G2.inverse()};
  Eigen::MatrixXd heads(2, 3), tails(2, 3);
  heads << 0, 0, 1, 1, 0, 1;
  tails << 1, 0, 1, 2, 0, 1;
  Eigen::MatrixXi edges(1, 2);
  edges << 0, 1;
  r.skeleton = Skeleton(heads, tails, edges);
  return r;
}

// G_j * IBM_j composed by hand from node-local transforms.
std::vector<Eigen::Matrix4d> expectedSkinning(const Rig& r, const std::vector<NodeTransform>& local) {
  const Eigen::Matrix4d G0 = local[0].matrix(), G1 = G0 * local[1].matrix(), G2 = G1 * local[2].matrix();
  return {G1 * r.inverseBind[0], G2 * r.inverseBind[1]};
}

double maxDifference(const SkeletonPose& pose, const std::vector<Eigen::Matrix4d>& M) {
  double worst = 0;
  for (std::size_t j = 0; j < M.size(); ++j) worst = std::max(worst, (homogeneous(pose.affine[j]) - M[j]).norm());
  return worst;
}

}  // namespace

TEST(NodeAnimation, LinearTracksReproduceTheSkinningMatricesExactly) {
  Rig r = makeRig();
  std::vector<NodeTracks> tracks(3);
  // Joint 0 rotates (SLERP) and translates (a hip) from t = 1 s to 3 s; joint 1 scales.
  tracks[1].rotation.times = {1.0, 3.0};
  tracks[1].rotation.values = {Eigen::Quaterniond::Identity(), about(Eigen::Vector3d(0, 1, 1), 120)};
  tracks[1].translation.times = {1.0, 2.0, 3.0};
  tracks[1].translation.values = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 1, 0)};
  tracks[2].scale.times = {1.0, 3.0};
  tracks[2].scale.values = {Eigen::Vector3d::Ones(), Eigen::Vector3d(2, 0.5, 1)};
  const NodeAnimation clip(r.nodes, r.joints, r.inverseBind, r.skeleton, tracks, "walk");
  EXPECT_DOUBLE_EQ(clip.duration(), 2.0);
  EXPECT_EQ(clip.keyTimes(), (std::vector<double>{0.0, 1.0, 2.0}));
  for (double t : {0.0, 0.3, 1.0, 1.7, 2.0}) {
    SCOPED_TRACE(t);
    // Independent evaluation at file time 1 + t: lerp, shortest-arc SLERP, lerp.
    std::vector<NodeTransform> local = r.nodes.rest;
    const double s = t / 2.0;
    local[1].rotation = Eigen::Quaterniond::Identity().slerp(s, tracks[1].rotation.values[1]);
    local[1].translation = t <= 1.0 ? Eigen::Vector3d(0, t, 0) : Eigen::Vector3d(t - 1.0, 1, 0);
    local[2].scale = (1 - s) * Eigen::Vector3d::Ones() + s * Eigen::Vector3d(2, 0.5, 1);
    const auto expected = expectedSkinning(r, local);
    const auto M = clip.skinningMatrices(t);
    for (int j = 0; j < 2; ++j) EXPECT_LT((M[j] - expected[j]).norm(), 1e-13);
    // Forward kinematics of the clip's pose parameters gives the same matrices.
    EXPECT_LT(maxDifference(forwardKinematics(r.skeleton, clip.at(t)), expected), 1e-12);
  }
  // At the first key the pose is the bind pose: identity transforms.
  const SkeletonPose rest = forwardKinematics(r.skeleton, clip.at(0.0));
  EXPECT_LT(maxDifference(rest, {Eigen::Matrix4d::Identity(), Eigen::Matrix4d::Identity()}), 1e-14);
  EXPECT_TRUE(forwardKinematics(r.skeleton, clip.at(1.0)).stretched);
}

TEST(NodeAnimation, StepAndCubicSplineFollowTheGltfDefinitions) {
  Rig r = makeRig();
  std::vector<NodeTracks> tracks(3);
  tracks[1].translation.interpolation = Interpolation::Step;
  tracks[1].translation.times = {0.0, 1.0};
  tracks[1].translation.values = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 2, 0)};
  // Cubic spline on joint 1's translation: in-tangent, value, out-tangent per key.
  tracks[2].translation.interpolation = Interpolation::CubicSpline;
  tracks[2].translation.times = {0.0, 2.0};
  const Eigen::Vector3d v0(1, 0, 0), b0(0, 1, 0), a1(0, 0, 1), v1(2, 0, 0);
  tracks[2].translation.values = {Eigen::Vector3d::Zero(), v0, b0, a1, v1, Eigen::Vector3d::Zero()};
  const NodeAnimation clip(r.nodes, r.joints, r.inverseBind, r.skeleton, tracks);
  for (double t : {0.0, 0.5, 0.999, 1.0, 1.5, 2.0}) {
    SCOPED_TRACE(t);
    std::vector<NodeTransform> local = r.nodes.rest;
    local[1].translation = t < 1.0 ? Eigen::Vector3d(0, 0, 0) : Eigen::Vector3d(0, 2, 0);
    const double s = t / 2.0, dt = 2.0;
    local[2].translation = (2 * s * s * s - 3 * s * s + 1) * v0 + dt * (s * s * s - 2 * s * s + s) * b0 +
                           (-2 * s * s * s + 3 * s * s) * v1 + dt * (s * s * s - s * s) * a1;
    EXPECT_LT(maxDifference(forwardKinematics(r.skeleton, clip.at(t)), expectedSkinning(r, local)), 1e-12);
  }
}

TEST(NodeAnimation, ClipsCombineOnOneTimelineAndAnimationPlaysThemInSeconds) {
  Rig r = makeRig();
  std::vector<NodeTracks> first(3), second(3);
  first[1].rotation.times = {0.0, 1.0};
  first[1].rotation.values = {Eigen::Quaterniond::Identity(), about(Eigen::Vector3d::UnitZ(), 90)};
  second[2].rotation.times = {0.0, 4.0};
  second[2].rotation.values = {Eigen::Quaterniond::Identity(), about(Eigen::Vector3d::UnitY(), 60)};
  auto a = std::make_shared<const NodeAnimation>(r.nodes, r.joints, r.inverseBind, r.skeleton, first, "a");
  auto b = std::make_shared<const NodeAnimation>(r.nodes, r.joints, r.inverseBind, r.skeleton, second, "b");
  auto all = NodeAnimation::combine({a, b}, r.skeleton);
  EXPECT_DOUBLE_EQ(all->duration(), 4.0);
  const Animation animation(all);
  EXPECT_DOUBLE_EQ(animation.defaultDuration(), 4.0);
  EXPECT_EQ(animation.frameCount(), 3);  // keys 0, 1, 4
  // Played over its own duration, t is the clip's time in seconds.
  std::vector<NodeTransform> local = r.nodes.rest;
  local[1].rotation = about(Eigen::Vector3d::UnitZ(), 90);  // clip a ended at 1 s
  local[2].rotation = Eigen::Quaterniond::Identity().slerp(0.5, about(Eigen::Vector3d::UnitY(), 60));
  EXPECT_LT(maxDifference(forwardKinematics(r.skeleton, animation.sample(2.0, 4.0)), expectedSkinning(r, local)),
            1e-12);
  // Played over 8 s, the same pose comes at t = 4 s.
  EXPECT_LT(maxDifference(forwardKinematics(r.skeleton, animation.sample(4.0, 8.0)), expectedSkinning(r, local)),
            1e-12);
}

// Scaling a parent to zero hides it and its children (a common trick of
// exporters): the poses stay finite and still reproduce the skinning matrices.
TEST(NodeAnimation, AParentScaledToZeroStaysExactAndFinite) {
  Rig r = makeRig();
  std::vector<NodeTracks> tracks(3);
  tracks[1].scale.times = {0.0, 1.0};
  tracks[1].scale.values = {Eigen::Vector3d::Ones(), Eigen::Vector3d::Zero()};
  tracks[2].rotation.times = {0.0, 1.0};
  tracks[2].rotation.values = {Eigen::Quaterniond::Identity(), about(Eigen::Vector3d::UnitZ(), 45)};
  const NodeAnimation clip(r.nodes, r.joints, r.inverseBind, r.skeleton, tracks);
  for (double t : {0.5, 0.999, 1.0}) {
    SCOPED_TRACE(t);
    const SkeletonPose pose = forwardKinematics(r.skeleton, clip.at(t));
    for (const auto& X : pose.affine) EXPECT_TRUE(X.allFinite());
    EXPECT_LT(maxDifference(pose, clip.skinningMatrices(t)), 1e-9);
  }
}

TEST(NodeAnimation, InconsistentInputIsAnError) {
  Rig r = makeRig();
  std::vector<NodeTracks> tracks(3);
  tracks[1].rotation.times = {0.0, 1.0};
  tracks[1].rotation.values = {Eigen::Quaterniond::Identity()};
  EXPECT_TRUE(throwsError([&] { NodeAnimation(r.nodes, r.joints, r.inverseBind, r.skeleton, tracks); },
                          "2 key times but 1 values"));
  tracks[1].rotation.values.push_back(Eigen::Quaterniond::Identity());
  tracks[1].rotation.times = {1.0, 0.5};
  EXPECT_TRUE(throwsError([&] { NodeAnimation(r.nodes, r.joints, r.inverseBind, r.skeleton, tracks); },
                          "not strictly increasing"));
  NodeHierarchy cyclic = r.nodes;
  cyclic.parent = {2, 0, 1};
  EXPECT_TRUE(throwsError([&] { NodeAnimation(cyclic, r.joints, r.inverseBind, r.skeleton, noTracks(3)); }, "cycle"));
  EXPECT_TRUE(throwsError(
      [&] {
        NodeAnimation(r.nodes, {1, 7}, r.inverseBind, r.skeleton, noTracks(3));
      },
      "joint node 7 outside"));
}

// ---- skin_import.h: the readers' shared rules -------------------------------------------

TEST(SkinImport, BonesFromJointsSkipNonJointNodesAndLeavesGetATail) {
  // Nodes: 0 armature (not a joint), 1 hip, 2 helper (not a joint), 3 knee, 4 twin at the knee.
  const std::vector<int> nodeParent{-1, 0, 1, 2, 3};
  const std::vector<int> joints{1, 3, 4};
  Eigen::MatrixXd heads(3, 3);
  heads << 0, 0, 0, 0, -1, 0, 0, -1, 0;
  const std::vector<Eigen::Vector3d> axes(3, Eigen::Vector3d(0, -1, 0));
  Eigen::MatrixXd V(2, 3);
  V << -1, -2, -1, 1, 0, 1;
  std::vector<int> parents;
  const Skeleton s = skeletonFromJoints(heads, axes, joints, nodeParent, V, &parents);
  EXPECT_EQ(parents, (std::vector<int>{-1, 0, 1}));
  EXPECT_LT((s.tails().row(0) - heads.row(1)).norm(), 1e-15);  // the knee
  // The knee's only child sits on it: its tail goes along +Y by half the hip's length.
  EXPECT_LT((s.tails().row(1) - Eigen::RowVector3d(0, -1.5, 0)).norm(), 1e-15);
  EXPECT_LT((s.tails().row(2) - Eigen::RowVector3d(0, -1.25, 0)).norm(), 1e-15);
  EXPECT_TRUE(throwsError([&] { skeletonFromJoints(heads, axes, {1, 3, 3}, nodeParent, V); }, "are the same node"));
}

TEST(SkinImport, WeightRowsSumToOneAndEmptyRowsGoToTheNearestHead) {
  Eigen::MatrixXd V(3, 3), heads(2, 3), W(3, 2);
  V << 0, 0, 0, 0, 1, 0, 0, 2, 0;
  heads << 0, 0, 0, 0, 2, 0;
  W << 0.5, 0.5, 0.6, 0.6, 0, 0;
  const SkinWeightReport report = normalizeSkinWeights(V, heads, W);
  EXPECT_EQ(report.renormalized, 1);
  EXPECT_EQ(report.unweighted, 1);
  EXPECT_DOUBLE_EQ(report.worstSum, 1.2);
  EXPECT_LT((W.rowwise().sum().array() - 1).abs().maxCoeff(), 1e-15);
  EXPECT_EQ(W(2, 1), 1.0);
  EXPECT_EQ(report.findings(3).size(), 2u);
  W(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(throwsError([&] { normalizeSkinWeights(V, heads, W); }, "overflow"));
}
