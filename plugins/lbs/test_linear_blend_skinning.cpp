#include <gtest/gtest.h>

#include "deformer_fixtures.h"
#include "float32_checks.h"
#include "linear_blend_skinning.h"
#include "skinning/synthetic.h"

using namespace skinning;
using namespace skinning::test;

namespace {

using Tube = RampTube;

// Eq. (3) written out with dense weights, the reference for the sparse kernel.
Eigen::MatrixXd denseLbs(const Eigen::MatrixXd& V, const Eigen::MatrixXd& W, const SkeletonPose& pose) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (Eigen::Index k = 0; k < W.cols(); ++k)
      out.row(i) += W(i, k) * pose.bones[k].apply(V.row(i).transpose()).transpose();
  return out;
}

}  // namespace

TEST(LinearBlendSkinning, SparseKernelAgreesWithDenseEquation3) {
  Tube t;
  plugins::LinearBlendSkinning lbs;
  lbs.bind(t.input());
  for (int frame = 0; frame < t.c().animation->frameCount(); ++frame) {
    PoseParameters p = t.c().animation->frame(frame);
    p.worldTranslation = Eigen::Vector3d(0.2, 0.1, -0.4);
    const SkeletonPose pose = forwardKinematics(t.c().skeleton, p);
    Eigen::MatrixXd V;
    lbs.deform(pose, V);
    EXPECT_LT(maxRowDistance(V, denseLbs(t.c().mesh.V, t.W, pose)), 1e-13) << "frame " << frame;
  }
  // The ramp weights have at most two influences per vertex.
  const auto stats = lbs.statistics();
  EXPECT_EQ(stats[0].first, "influences per vertex");
  EXPECT_GT(stats[0].second, 1.0);
  EXPECT_LE(stats[0].second, 2.0);
}

// Imported rigs scale joints: LBS follows the full affine transform of each bone,
// sum_k w_ik (A_k x + c_k), as glTF viewers do.
TEST(LinearBlendSkinning, FollowsTheAffineTransformOfScalingJoints) {
  Tube t;
  plugins::LinearBlendSkinning lbs;
  lbs.bind(t.input());
  const int K = t.c().skeleton.boneCount();
  PoseParameters p = t.c().animation->frame(t.c().animation->frameCount() - 1);
  p.translation.assign(K, Eigen::Vector3d(0, 0.05, 0));
  p.stretch.assign(K, Eigen::Matrix3d(Eigen::Vector3d(1.5, 0.8, 1.2).asDiagonal()));
  const SkeletonPose pose = forwardKinematics(t.c().skeleton, p);
  ASSERT_TRUE(pose.stretched);
  Eigen::MatrixXd V;
  lbs.deform(pose, V);
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < K; ++k)
      expected.row(i) +=
          t.W(i, k) *
          (pose.affine[k].leftCols<3>() * t.c().mesh.V.row(i).transpose() + pose.affine[k].col(3)).transpose();
  EXPECT_LT(maxRowDistance(V, expected), 1e-13);
  // ... which the rigid part alone does not give.
  EXPECT_GT(maxRowDistance(V, denseLbs(t.c().mesh.V, t.W, pose)), 1e-2);
}

TEST(LinearBlendSkinning, MaxInfluencesKeepsTheLargestWeightsRenormalized) {
  Tube t;
  // Give every vertex a small influence of every bone, then keep only one.
  Eigen::MatrixXd W = 0.9 * t.W;
  W.array() += 0.1 / t.c().skeleton.boneCount();
  plugins::LinearBlendSkinning one(1);
  one.bind({t.c().mesh, t.c().skeleton, W, t.tube.handles, t.c().examples});
  EXPECT_EQ(one.weights().nonZeros(), t.c().mesh.vertexCount());
  const SkeletonPose pose = forwardKinematics(t.c().skeleton, bentTube(t.c().skeleton.boneCount(), 40));
  Eigen::MatrixXd V;
  one.deform(pose, V);
  // One influence of weight 1: each vertex moves rigidly with its dominant bone.
  for (Eigen::Index i = 0; i < V.rows(); i += 11) {
    Eigen::Index k;
    W.row(i).maxCoeff(&k);
    EXPECT_LT((V.row(i).transpose() - pose.bones[k].apply(t.c().mesh.V.row(i).transpose())).norm(), 1e-13);
  }
  const auto stats = one.statistics();
  EXPECT_DOUBLE_EQ(stats[0].second, 1.0);
  EXPECT_EQ(stats[2].second, static_cast<double>(t.c().mesh.vertexCount()));  // truncated vertices
  EXPECT_GT(stats[3].second, 0.05);                                           // largest dropped weight

  // All influences kept: identical to the dense equation.
  plugins::LinearBlendSkinning all(0);
  all.bind({t.c().mesh, t.c().skeleton, W, t.tube.handles, t.c().examples});
  all.deform(pose, V);
  EXPECT_LT(maxRowDistance(V, denseLbs(t.c().mesh.V, W, pose)), 1e-13);
}

TEST(LinearBlendSkinning, ZeroWeightVertexFollowsTheRootAndIsReported) {
  Tube t;
  Eigen::MatrixXd W = t.W;
  W.row(3).setZero();
  W.row(400).setZero();
  plugins::LinearBlendSkinning lbs;
  WarningCollector warnings;
  lbs.bind({t.c().mesh, t.c().skeleton, W, t.tube.handles, t.c().examples});
  EXPECT_TRUE(warnings.contains("2 vertices have no bone influence"));
  const RigidTransform T = someRigidMotion();
  SkeletonPose pose = uniformPose(t.c().skeleton.boneCount(), RigidTransform{});
  pose.bones[t.c().skeleton.primaryRoot()] = T;
  Eigen::MatrixXd V;
  lbs.deform(pose, V);
  EXPECT_TRUE(V.allFinite());
  EXPECT_LT((V.row(400).transpose() - T.apply(t.c().mesh.V.row(400).transpose())).norm(), 1e-13);
  EXPECT_EQ(lbs.statistics()[1].second, 2.0);
}

TEST(LinearBlendSkinning, BadInputIsAClearError) {
  Tube t;
  plugins::LinearBlendSkinning lbs;
  Eigen::MatrixXd V;
  EXPECT_THROW(lbs.deform(restPose(t.c().skeleton), V), Error);  // before bind
  const Eigen::MatrixXd wrongShape = Eigen::MatrixXd::Ones(5, 2);
  try {
    lbs.bind({t.c().mesh, t.c().skeleton, wrongShape, t.tube.handles, t.c().examples});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("expected #V x K"), std::string::npos) << e.what();
  }
  Eigen::MatrixXd withNaN = t.W;
  withNaN(7, 1) = std::nan("");
  EXPECT_THROW(lbs.bind({t.c().mesh, t.c().skeleton, withNaN, t.tube.handles, t.c().examples}), Error);
  lbs.bind(t.input());
  SkeletonPose tooShort = restPose(t.c().skeleton);
  tooShort.bones.pop_back();
  EXPECT_THROW(lbs.deform(tooShort, V), Error);
  EXPECT_THROW(plugins::LinearBlendSkinning(-1), Error);
}

TEST(LinearBlendSkinning, DeclaresItsParameters) {
  const DeformerInfo info = plugins::LinearBlendSkinning::info();
  EXPECT_EQ(info.name, "lbs");
  EXPECT_FALSE(info.capabilities.needsExamples);
  ASSERT_EQ(info.parameters.size(), 2u);
  EXPECT_EQ(info.parameters[0].name, "max-influences");
  EXPECT_EQ(info.parameters[1].name, "precision");
  EXPECT_EQ(info.defaults().text("precision"), "float64");
  ParameterSet p = info.defaults();
  EXPECT_THROW(p.assign("max-influences=-3"), Error);
  p.assign("max-influences=8");
  auto deformer = info.create(p);
  Tube t;
  deformer->bind(t.input());
  Eigen::MatrixXd V;
  deformer->deform(restPose(t.c().skeleton), V);
  EXPECT_LT(maxRowDistance(V, t.c().mesh.V), 1e-14);
}

// precision=float32: within 1e-6 of the diagonal of float64 on every course
// dataset, and the float kernel against the written-out equation (float32_checks.h).
TEST(LinearBlendSkinning, Float32StaysWithin1e6OfTheDiagonalOnEveryCourseDataset) {
  expectFloat32NearFloat64OnCourseDatasets(plugins::LinearBlendSkinning::info());
}

TEST(LinearBlendSkinning, Float32FollowsTheReferenceAndRefusesAWrongSizedBuffer) {
  expectFloat32FollowsReference(plugins::LinearBlendSkinning::info(), denseLbs);
}
