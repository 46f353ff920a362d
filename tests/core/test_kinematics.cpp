// Forward kinematics: analytic chains, the rest pose, world translation, joint
// continuity and the skeleton mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core_test_util.h"
#include "skinning/animation.h"
#include "skinning/synthetic.h"

using namespace skinning;
using skinning::test::about;
using skinning::test::throwsError;
using skinning::test::twoBoneChain;

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d posedTail(const Skeleton& s, const SkeletonPose& pose, int bone) {
  return pose.bones[bone].apply(s.tails().row(bone).transpose());
}
Eigen::Vector3d posedHead(const Skeleton& s, const SkeletonPose& pose, int bone) {
  return pose.bones[bone].apply(s.heads().row(bone).transpose());
}

}  // namespace

TEST(ForwardKinematics, TwoBoneChainRootRotation) {
  const Skeleton s = twoBoneChain();
  PoseParameters p = PoseParameters::rest(2);
  p.local[0] = about(Eigen::Vector3d::UnitZ(), 90);
  const SkeletonPose pose = forwardKinematics(s, p);
  EXPECT_TRUE(posedTail(s, pose, 0).isApprox(Eigen::Vector3d(0, 1, 0), 1e-15));
  EXPECT_TRUE(posedHead(s, pose, 1).isApprox(Eigen::Vector3d(0, 1, 0), 1e-15));
  EXPECT_LT((posedTail(s, pose, 1) - Eigen::Vector3d(0, 2, 0)).norm(), 1e-15);
  // The head of the root stays where it is.
  EXPECT_LT(posedHead(s, pose, 0).norm(), 1e-15);
  // Both bones carry the same absolute rotation.
  EXPECT_NEAR(std::abs(pose.bones[1].rotation.dot(p.local[0])), 1.0, 1e-15);
}

TEST(ForwardKinematics, TwoBoneChainChildRotatesAboutItsOwnHead) {
  const Skeleton s = twoBoneChain();
  PoseParameters p = PoseParameters::rest(2);
  p.local[1] = about(Eigen::Vector3d::UnitZ(), 90);
  const SkeletonPose pose = forwardKinematics(s, p);
  EXPECT_LT((posedHead(s, pose, 1) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((posedTail(s, pose, 1) - Eigen::Vector3d(1, 1, 0)).norm(), 1e-15);
  EXPECT_LT((posedTail(s, pose, 0) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);  // parent untouched
}

TEST(ForwardKinematics, TwoBoneChainComposesParentThenChild) {
  // Root 90 degrees about z, child 90 degrees about z in the parent's frame: the
  // child points along -x from (0, 1, 0), so its tail is at (-1, 1, 0).
  const Skeleton s = twoBoneChain();
  PoseParameters p = PoseParameters::rest(2);
  p.local[0] = about(Eigen::Vector3d::UnitZ(), 90);
  p.local[1] = about(Eigen::Vector3d::UnitZ(), 90);
  SkeletonPose pose = forwardKinematics(s, p);
  EXPECT_LT((posedTail(s, pose, 1) - Eigen::Vector3d(-1, 1, 0)).norm(), 1e-15);
  // Non-commuting rotations: R_1 = R_0 * q_1 (rest-pose coordinates). Root 90 about
  // z, child 90 about y: a rest-frame y rotation of the child applied first, then
  // the parent's z rotation: tail offset (1,0,0) -> (0,0,-1) -> (0,0,-1).
  p.local[1] = about(Eigen::Vector3d::UnitY(), 90);
  pose = forwardKinematics(s, p);
  EXPECT_LT((posedTail(s, pose, 1) - Eigen::Vector3d(0, 1, -1)).norm(), 1e-15);
  const Eigen::Quaterniond expected = p.local[0] * p.local[1];
  EXPECT_NEAR(std::abs(pose.bones[1].rotation.dot(expected)), 1.0, 1e-15);
}

TEST(ForwardKinematics, RestPoseGivesIdentityTransforms) {
  for (int bones : {1, 3, 7}) {
    const Skeleton s = makeTube(TubeOptions{.bones = bones}).character.skeleton;
    const SkeletonPose pose = forwardKinematics(s, PoseParameters::rest(bones));
    ASSERT_EQ(pose.bones.size(), static_cast<std::size_t>(bones));
    for (const auto& T : pose.bones) {
      EXPECT_NEAR(std::abs(T.rotation.w()), 1.0, 1e-15);
      EXPECT_LT(T.rotation.vec().norm(), 1e-15);
      EXPECT_LT(T.translation.norm(), 1e-15);
    }
  }
}

TEST(ForwardKinematics, WorldTranslationIsAddedToEveryBone) {
  const Skeleton s = twoBoneChain();
  PoseParameters p = PoseParameters::rest(2);
  p.local[0] = about(Eigen::Vector3d::UnitZ(), 90);
  p.worldTranslation = Eigen::Vector3d(10, -20, 30);
  const SkeletonPose pose = forwardKinematics(s, p);
  EXPECT_LT((posedTail(s, pose, 1) - Eigen::Vector3d(10, -18, 30)).norm(), 1e-13);
  EXPECT_LT((posedHead(s, pose, 0) - Eigen::Vector3d(10, -20, 30)).norm(), 1e-13);
  // The rest pose with a translation is a pure translation.
  PoseParameters t = PoseParameters::rest(2);
  t.worldTranslation = Eigen::Vector3d(1, 2, 3);
  for (const auto& T : forwardKinematics(s, t).bones) EXPECT_EQ(T.translation, Eigen::Vector3d(1, 2, 3));
}

TEST(ForwardKinematics, ChildHeadsFollowParentTailsAndBonesKeepTheirLength) {
  // Tube chain: head of bone k is the tail of bone k - 1 at rest, so every pose
  // keeps the joints connected.
  const Skeleton s = makeTube(TubeOptions{.bones = 6}).character.skeleton;
  std::mt19937 rng(3);
  std::normal_distribution<double> n;
  for (int trial = 0; trial < 20; ++trial) {
    PoseParameters p = PoseParameters::rest(6);
    for (auto& q : p.local) q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    p.worldTranslation = Eigen::Vector3d(n(rng), n(rng), n(rng));
    const SkeletonPose pose = forwardKinematics(s, p);
    Eigen::MatrixXd H, T;
    posedBones(s, pose, H, T);
    ASSERT_EQ(H.rows(), 6);
    ASSERT_EQ(T.cols(), 3);
    EXPECT_LT((H.row(0).transpose() - (s.heads().row(0).transpose() + p.worldTranslation)).norm(), 1e-14);
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR((T.row(k) - H.row(k)).norm(), (s.tails().row(k) - s.heads().row(k)).norm(), 1e-13);
      if (k > 0) {
        EXPECT_LT((H.row(k) - T.row(k - 1)).norm(), 1e-13) << "joint " << k;
      }
    }
  }
}

TEST(ForwardKinematics, RootsMoveIndependently) {
  // Two roots; rotating one must not move the other.
  Eigen::MatrixXd heads(2, 3), tails(2, 3);
  heads << 0, 0, 0, 5, 0, 0;
  tails << 1, 0, 0, 5, 1, 0;
  const Skeleton s(heads, tails, Eigen::MatrixXi(0, 2));
  PoseParameters p = PoseParameters::rest(2);
  p.local[0] = about(Eigen::Vector3d::UnitZ(), 90);
  const SkeletonPose pose = forwardKinematics(s, p);
  EXPECT_LT((posedTail(s, pose, 0) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
  EXPECT_LT((posedTail(s, pose, 1) - Eigen::Vector3d(5, 1, 0)).norm(), 1e-15);
}

TEST(ForwardKinematics, WrongNumberOfRotationsIsAnError) {
  EXPECT_TRUE(throwsError([] { forwardKinematics(twoBoneChain(), PoseParameters::rest(3)); },
                          "pose has 3 rotations for 2 bones"));
}

TEST(ForwardKinematics, TubeAnimationBendsAboutZInThePlane) {
  // The synthetic tube animates every joint about +z: posed joints stay in z = 0.
  const SyntheticCharacter tube = makeTube();
  const Animation& a = *tube.character.animation;
  for (int l = 0; l < a.frameCount(); ++l) {
    Eigen::MatrixXd H, T;
    posedBones(tube.character.skeleton, forwardKinematics(tube.character.skeleton, a.frame(l)), H, T);
    EXPECT_LT(H.col(2).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT(T.col(2).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(SkeletonMesh, OneCylinderPerBoneAndSpheresAtTheJoints) {
  Eigen::MatrixXd heads(2, 3), tails(2, 3);
  heads << 0, 0, 0, 1, 0, 0;
  tails << 1, 0, 0, 1, 2, 0;
  const int sides = 8;
  const Mesh m = skeletonMesh(heads, tails, 0.1, sides);
  const int sphereVerts = 2 + 5 * sides, sphereFaces = 2 * sides * 5;
  EXPECT_EQ(m.vertexCount(), 2 * (2 * sides + 2 * sphereVerts));
  EXPECT_EQ(m.faceCount(), 2 * (2 * sides + 2 * sphereFaces));
  EXPECT_GE(m.F.minCoeff(), 0);
  EXPECT_LT(m.F.maxCoeff(), m.vertexCount());
  EXPECT_TRUE(m.V.allFinite());
  // Everything lies within the largest radius (1.6 r) of a bone segment.
  for (Eigen::Index i = 0; i < m.vertexCount(); ++i) {
    double best = 1e9;
    for (int b = 0; b < 2; ++b) {
      const Eigen::Vector3d h = heads.row(b).transpose(), d = (tails.row(b) - heads.row(b)).transpose();
      const double t = std::clamp((m.V.row(i).transpose() - h).dot(d) / d.squaredNorm(), 0.0, 1.0);
      best = std::min(best, (m.V.row(i).transpose() - (h + t * d)).norm());
    }
    EXPECT_LE(best, 0.16 + 1e-12) << "vertex " << i;
  }
}
