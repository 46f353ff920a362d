#include <gtest/gtest.h>

#include "deformer_fixtures.h"
#include "dual_quaternion_skinning.h"
#include "float32_checks.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/synthetic.h"

using namespace skinning;
using namespace skinning::test;

namespace {

using Tube = RampTube;

// Area of the polygon of one ring of the tube (its vector area, so it works for
// a slightly non-planar ring too).
double ringArea(const Eigen::MatrixXd& V, int ring, int sides) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int s = 0; s < sides; ++s) centre += V.row(ring * sides + s).transpose() / sides;
  for (int s = 0; s < sides; ++s) {
    const Eigen::Vector3d a = V.row(ring * sides + s).transpose() - centre;
    const Eigen::Vector3d b = V.row(ring * sides + (s + 1) % sides).transpose() - centre;
    sum += a.cross(b);
  }
  return 0.5 * sum.norm();
}

}  // namespace

TEST(DualQuaternionSkinning, AgreesWithTheWrittenOutBlend) {
  Tube t;
  plugins::DualQuaternionSkinning dqs;
  dqs.bind(t.input());
  for (int frame = 0; frame < t.c().animation->frameCount(); ++frame) {
    PoseParameters p = t.c().animation->frame(frame);
    p.worldTranslation = Eigen::Vector3d(-0.3, 0.5, 0.25);
    p.local[0] = Eigen::Quaterniond(Eigen::AngleAxisd(0.4 * frame, Eigen::Vector3d(1, 1, 0).normalized()));
    const SkeletonPose pose = forwardKinematics(t.c().skeleton, p);
    Eigen::MatrixXd V;
    dqs.deform(pose, V);
    EXPECT_LT(maxRowDistance(V, denseDqs(t.c().mesh.V, t.W, pose)), 1e-12) << "frame " << frame;
  }
}

// Two bones whose quaternions are almost antipodal in S^3 (the same small
// rotation written as q and -q): without the hemisphere fix the blend at the
// joint cancels to a tiny quaternion of a ~175 degree rotation and the vertex
// flips to the other side; with the fix it is the halfway rotation.
TEST(DualQuaternionSkinning, HemisphereFixHandlesTheDoubleCover) {
  TubeOptions o;
  o.bones = 2;
  Tube t(o);
  const Eigen::Quaterniond small(Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  SkeletonPose pose = restPose(t.c().skeleton);
  // Bone 1 rotates about its head (the joint) by 10 degrees, stored as -q.
  const Eigen::Vector3d joint = t.c().skeleton.heads().row(1).transpose();
  pose.bones[1].rotation = Eigen::Quaterniond(-small.coeffs());
  pose.bones[1].translation = joint - small * joint;
  ASSERT_LT(pose.bones[0].rotation.dot(pose.bones[1].rotation), -0.99);

  // Expected at the joint ring (weights 1/2, 1/2): the 5 degree rotation about the joint.
  const Eigen::Quaterniond half(Eigen::AngleAxisd(5.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  const int jointRing = o.ringsPerBone;
  double fixedError = 0, plainError = 0;
  plugins::DualQuaternionSkinning fixed;
  plugins::DualQuaternionOptions plainOptions;
  plainOptions.hemisphereFix = false;
  plugins::DualQuaternionSkinning plain(plainOptions);
  fixed.bind(t.input());
  plain.bind(t.input());
  Eigen::MatrixXd Vfixed, Vplain;
  fixed.deform(pose, Vfixed);
  plain.deform(pose, Vplain);
  for (int s = 0; s < o.sides; ++s) {
    const int v = jointRing * o.sides + s;
    ASSERT_NEAR(t.W(v, 0), 0.5, 1e-12);
    const Eigen::Vector3d rest = t.c().mesh.V.row(v).transpose();
    const Eigen::Vector3d expected = half * (rest - joint) + joint;
    fixedError = std::max(fixedError, (Vfixed.row(v).transpose() - expected).norm());
    plainError = std::max(plainError, (Vplain.row(v).transpose() - expected).norm());
  }
  EXPECT_LT(fixedError, 1e-12);
  EXPECT_GT(plainError, 0.3);  // the tube radius is 0.35: the plain blend is visibly wrong
  // Away from the joint both agree with the bone they follow.
  EXPECT_LT(maxRowDistance(Vfixed.topRows(3 * o.sides), t.c().mesh.V.topRows(3 * o.sides)), 1e-12);
}

// Bending the joint of a two-bone tube by 90 degrees: LBS blends the rotation
// matrices at the joint into 0.5 (I + R), which squashes the cross-section to
// cos(45 deg) of its area; DQS blends to the 45 degree rotation and keeps it.
// Twisting by 170 degrees shows the candy wrapper: LBS nearly collapses it.
TEST(DualQuaternionSkinning, KeepsTheJointCrossSectionWhereLbsCollapses) {
  TubeOptions o;
  o.bones = 2;
  Tube t(o, 0.4);
  plugins::DualQuaternionSkinning dqs;
  dqs.bind(t.input());
  const SparseWeights W = SparseWeights::fromDense(t.W);
  const int jointRing = o.ringsPerBone;
  const double restArea = ringArea(t.c().mesh.V, jointRing, o.sides);

  struct Case {
    Eigen::Vector3d axis;
    double degrees, maxLbsRatio, minRatioOfRatios;
  };
  for (const Case& test :
       {Case{Eigen::Vector3d::UnitZ(), 90.0, 0.75, 1.3}, Case{Eigen::Vector3d::UnitX(), 170.0, 0.1, 10.0}}) {
    PoseParameters p = PoseParameters::rest(2);
    p.local[1] = Eigen::Quaterniond(Eigen::AngleAxisd(test.degrees * M_PI / 180.0, test.axis));
    const SkeletonPose pose = forwardKinematics(t.c().skeleton, p);
    Eigen::MatrixXd Vdqs, Vlbs;
    dqs.deform(pose, Vdqs);
    BoneMatrices bones;
    packBoneMatrices(pose.bones, bones);
    linearBlend(W, bones, t.c().mesh.V, Vlbs);
    const double dqsRatio = ringArea(Vdqs, jointRing, o.sides) / restArea;
    const double lbsRatio = ringArea(Vlbs, jointRing, o.sides) / restArea;
    EXPECT_NEAR(dqsRatio, 1.0, 1e-9) << test.degrees << " degrees";
    EXPECT_LT(lbsRatio, test.maxLbsRatio) << test.degrees << " degrees";
    EXPECT_GT(dqsRatio / lbsRatio, test.minRatioOfRatios) << test.degrees << " degrees";
  }
}

TEST(DualQuaternionSkinning, ZeroWeightVertexStaysAtRestUnderTheRoot) {
  Tube t;
  Eigen::MatrixXd W = t.W;
  W.row(10).setZero();
  plugins::DualQuaternionSkinning dqs;
  WarningCollector warnings;
  dqs.bind({t.c().mesh, t.c().skeleton, W, t.tube.handles, t.c().examples});
  EXPECT_TRUE(warnings.contains("1 vertices have no bone influence"));
  PoseParameters p = bentTube(t.c().skeleton.boneCount(), 30);
  p.local[0] = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()));
  p.worldTranslation << 1, 2, 3;
  const SkeletonPose pose = forwardKinematics(t.c().skeleton, p);
  Eigen::MatrixXd V;
  dqs.deform(pose, V);
  ASSERT_TRUE(V.allFinite());
  const int root = t.c().skeleton.primaryRoot();
  EXPECT_LT((V.row(10).transpose() - pose.bones[root].apply(t.c().mesh.V.row(10).transpose())).norm(), 1e-13);
  const auto stats = dqs.statistics();
  EXPECT_EQ(stats[1].first, "zero-weight vertices");
  EXPECT_EQ(stats[1].second, 1.0);
  EXPECT_EQ(stats[2].second, 0.0);  // no degenerate blend with the fix
}

TEST(DualQuaternionSkinning, BadInputIsAClearError) {
  Tube t;
  plugins::DualQuaternionSkinning dqs;
  Eigen::MatrixXd V;
  EXPECT_THROW(dqs.deform(restPose(t.c().skeleton), V), Error);
  const Eigen::MatrixXd wrongShape = Eigen::MatrixXd::Ones(t.c().mesh.vertexCount(), 1);
  EXPECT_THROW(dqs.bind({t.c().mesh, t.c().skeleton, wrongShape, t.tube.handles, t.c().examples}), Error);
}

TEST(DualQuaternionSkinning, DeclaresItsParameters) {
  const DeformerInfo info = plugins::DualQuaternionSkinning::info();
  EXPECT_EQ(info.name, "dqs");
  EXPECT_FALSE(info.capabilities.needsExamples);
  ParameterSet p = info.defaults();
  EXPECT_TRUE(p.flag("hemisphere-fix"));
  EXPECT_EQ(p.text("precision"), "float64");
  EXPECT_THROW(p.assign("precision=float16"), Error);
  p.assign("max-influences=4");
  Tube t;
  auto d = info.create(p);
  d->bind(t.input());
  Eigen::MatrixXd V;
  d->deform(restPose(t.c().skeleton), V);
  EXPECT_LT(maxRowDistance(V, t.c().mesh.V), 1e-14);
}

// precision=float32: within 1e-6 of the diagonal of float64 on every course
// dataset, and the float kernel against the written-out equation (float32_checks.h).
TEST(DualQuaternionSkinning, Float32StaysWithin1e6OfTheDiagonalOnEveryCourseDataset) {
  expectFloat32NearFloat64OnCourseDatasets(plugins::DualQuaternionSkinning::info());
}

TEST(DualQuaternionSkinning, Float32FollowsTheReferenceAndRefusesAWrongSizedBuffer) {
  expectFloat32FollowsReference(plugins::DualQuaternionSkinning::info(), denseDqs);
}
