// Posing a bone about its own axes, and the twist/bend stress poses.
#include <gtest/gtest.h>

#include <cmath>

#include "core_test_util.h"
#include "skinning/bone_posing.h"
#include "skinning/error.h"

using namespace skinning;

namespace {

// Where bone b's transform takes point x.
Eigen::Vector3d moved(const SkeletonPose& pose, int b, const Eigen::Vector3d& x) {
  return pose.affine[b].leftCols<3>() * x + pose.affine[b].col(3);
}

}  // namespace

TEST(BonePosing, AxesAreOrthonormalAndTheTwistAxisIsTheBone) {
  const Skeleton s = test::twoBoneChain();
  const BoneAxes axes = boneAxes(s, 1);
  EXPECT_NEAR((axes.twist - Eigen::Vector3d::UnitX()).norm(), 0, 1e-15);
  EXPECT_NEAR(axes.twist.dot(axes.bend), 0, 1e-15);
  EXPECT_NEAR(axes.twist.dot(axes.side), 0, 1e-15);
  EXPECT_NEAR(axes.bend.norm(), 1, 1e-15);
  EXPECT_NEAR(axes.twist.cross(axes.bend).dot(axes.side), 1, 1e-15);  // right-handed
  EXPECT_THROW(boneAxes(s, 2), Error);
}

TEST(BonePosing, TwistSpinsAboutTheBoneAndBendSwingsTheTail) {
  const Skeleton s = test::twoBoneChain();
  std::vector<BoneRotation> edits(2);
  edits[1].twist = 90;
  PoseParameters p = PoseParameters::rest(2);
  applyBoneRotations(s, edits, p);
  const SkeletonPose twisted = forwardKinematics(s, p);
  // Points on the axis stay; a point off the axis turns by 90 degrees about +x.
  EXPECT_NEAR((moved(twisted, 1, {2, 0, 0}) - Eigen::Vector3d(2, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((moved(twisted, 1, {1.5, 0, 1}) - Eigen::Vector3d(1.5, -1, 0)).norm(), 0, 1e-12);
  // Bone 0 is untouched.
  EXPECT_NEAR((moved(twisted, 0, {0.5, 0, 1}) - Eigen::Vector3d(0.5, 0, 1)).norm(), 0, 1e-12);

  edits[1] = BoneRotation{0, 90, 0};
  p = PoseParameters::rest(2);
  applyBoneRotations(s, edits, p);
  const SkeletonPose bent = forwardKinematics(s, p);
  // The tail swings a quarter turn about the head, perpendicular to the bone.
  const Eigen::Vector3d tail = moved(bent, 1, {2, 0, 0});
  EXPECT_NEAR((tail - Eigen::Vector3d(1, 0, 0)).norm(), 1, 1e-12);
  EXPECT_NEAR((tail - Eigen::Vector3d(1, 0, 0)).dot(Eigen::Vector3d::UnitX()), 0, 1e-12);
  EXPECT_THROW(applyBoneRotations(s, std::vector<BoneRotation>(3), p), Error);
}

TEST(BonePosing, StressPoseTwistsThenBends) {
  const Skeleton s = test::twoBoneChain();
  const auto angle = [&](double t) { return Eigen::AngleAxisd(stressPose(s, 1, t).local[1]).angle() * 180 / M_PI; };
  EXPECT_NEAR(angle(0), 0, 1e-9);
  EXPECT_NEAR(angle(0.25), 90, 1e-9);
  EXPECT_NEAR(angle(0.5), 180, 1e-9);
  EXPECT_NEAR(angle(1.0), 150, 1e-9);
  // At s = 1 the rotation is a pure bend: its axis is perpendicular to the bone.
  const Eigen::AngleAxisd bend(stressPose(s, 1, 1.0).local[1]);
  EXPECT_NEAR(bend.axis().dot(Eigen::Vector3d::UnitX()), 0, 1e-12);
  EXPECT_TRUE(stressPose(s, 1, 0.3).local[0].isApprox(Eigen::Quaterniond::Identity()));
  EXPECT_THROW(stressPose(s, 5, 0.3), Error);
}
