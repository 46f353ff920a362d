// The example plugin's own suite: exact numbers against formulas computed here.
#include <gtest/gtest.h>

#include "deformer_fixtures.h"  // skinning::test::denseAffineLbs, restPose, uniformPose, ...
#include "skinning/synthetic.h"
#include "smoothed_lbs.h"
#include "test_data.h"  // SKINNING_REQUIRE_DATASET, skinning::test::solverWeights

using namespace skinning;
using example::SmoothedLbs;

namespace {

struct Bound {
  SyntheticCharacter tube = makeTube();
  Eigen::MatrixXd W = test::tubeRampWeights(tube, 0.3);
  SmoothedLbs deformer;
  explicit Bound(int iterations, double strength = 0.5) : deformer(iterations, strength) {
    const Character& c = tube.character;
    deformer.bind({c.mesh, c.skeleton, W, tube.handles, c.examples}, {});
  }
};

}  // namespace

TEST(SmoothedLbs, WithoutSmoothingItIsLinearBlendSkinning) {
  Bound b(0);
  const Character& c = b.tube.character;
  const SkeletonPose pose = forwardKinematics(c.skeleton, test::bentTube(c.skeleton.boneCount(), 50));
  Eigen::MatrixXd V;
  b.deformer.deform(pose, V);
  EXPECT_LT(test::maxRowDistance(V, test::denseAffineLbs(c.mesh.V, b.W, pose)), 1e-12);
}

TEST(SmoothedLbs, SmoothedWeightsStayAPartitionOfUnityAndKeepTheHandles) {
  Bound b(20, 0.8);
  const Eigen::MatrixXd& W = b.deformer.weights();
  EXPECT_LT((W.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
  EXPECT_GE(W.minCoeff(), 0.0);
  EXPECT_LE(W.maxCoeff(), 1.0 + 1e-12);
  for (Eigen::Index i = 0; i < W.rows(); ++i)
    if (b.tube.handles(i) >= 0) {
      EXPECT_EQ(W.row(i), b.W.row(i)) << "handle vertex " << i;
    }
  EXPECT_GT((W - b.W).cwiseAbs().maxCoeff(), 1e-3) << "the free vertices were smoothed";
  EXPECT_LT(*findStatistic(b.deformer.statistics(), "partition of unity error"), 1e-12);
}

TEST(SmoothedLbs, RestPoseAndRigidMotionsAreReproduced) {
  Bound b(10);
  const Character& c = b.tube.character;
  EXPECT_LT(test::restPoseError(b.deformer, c.mesh, c.skeleton), 1e-12);
  EXPECT_LT(test::rigidMotionError(b.deformer, c.mesh, c.skeleton), 1e-12);
}

// Real weights without linking the harmonic plugin: it is loaded at run time.
TEST(SmoothedLbs, OnTheHandWithHarmonicWeights) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  const Eigen::MatrixXd W = test::solverWeights(*hand, test::referenceHandles("hand"));
  SmoothedLbs deformer(3, 0.5);
  deformer.bind({hand->mesh, hand->skeleton, W, test::referenceHandles("hand"), hand->examples}, {});
  EXPECT_LT(test::restPoseError(deformer, hand->mesh, hand->skeleton), 1e-12);
  const SkeletonPose pose = forwardKinematics(hand->skeleton, hand->animation->frame(1));
  Eigen::MatrixXd V;
  deformer.deform(pose, V);
  // Smoothing moves the result a little away from LBS with the same weights, no more.
  const double diagonal = boundingBoxDiagonal(hand->mesh.V);
  const double fromLbs = test::maxRowDistance(V, test::denseAffineLbs(hand->mesh.V, W, pose));
  EXPECT_GT(fromLbs, 0.0);
  EXPECT_LT(fromLbs, 0.05 * diagonal);
}
