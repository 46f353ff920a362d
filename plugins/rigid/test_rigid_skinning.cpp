#include <gtest/gtest.h>

#include "rigid_skinning.h"
#include "skinning/synthetic.h"

using namespace skinning;

namespace {
// One-hot weights from the tube's bone segments: vertex i belongs to the bone its x falls in.
Eigen::MatrixXd segmentWeights(const SyntheticCharacter& tube) {
  const auto& V = tube.character.mesh.V;
  const int K = tube.character.skeleton.boneCount();
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(V.rows(), K);
  const double boneLength = (tube.character.skeleton.tails() - tube.character.skeleton.heads()).row(0).norm();
  for (Eigen::Index i = 0; i < V.rows(); ++i) W(i, std::min(K - 1, static_cast<int>(V(i, 0) / boneLength))) = 1.0;
  return W;
}
}  // namespace

TEST(RigidSkinning, FollowsTheDominantBoneRigidly) {
  const SyntheticCharacter tube = makeTube();
  const Character& c = tube.character;
  const Eigen::MatrixXd W = segmentWeights(tube);
  plugins::RigidSkinning deformer;
  deformer.bind({c.mesh, c.skeleton, W, tube.handles, c.examples});

  const SkeletonPose pose = forwardKinematics(c.skeleton, c.animation->frame(1));
  Eigen::MatrixXd V;
  deformer.deform(pose, V);
  ASSERT_EQ(V.rows(), c.mesh.vertexCount());
  for (Eigen::Index i = 0; i < V.rows(); i += 7) {
    Eigen::Index k;
    W.row(i).maxCoeff(&k);
    const Eigen::Vector3d expected = pose.bones[k].apply(c.mesh.V.row(i).transpose());
    EXPECT_LT((V.row(i).transpose() - expected).norm(), 1e-12) << "vertex " << i;
  }
}

TEST(RigidSkinning, RestPoseGivesRestMeshAndZeroWeightsFollowRoot) {
  const SyntheticCharacter tube = makeTube();
  const Character& c = tube.character;
  Eigen::MatrixXd W = segmentWeights(tube);
  W.row(0).setZero();
  plugins::RigidSkinning deformer;
  WarningCollector warnings;
  deformer.bind({c.mesh, c.skeleton, W, tube.handles, c.examples});
  EXPECT_TRUE(warnings.contains("1 vertices have no weight"));
  Eigen::MatrixXd V;
  deformer.deform(forwardKinematics(c.skeleton, PoseParameters::rest(c.skeleton.boneCount())), V);
  EXPECT_LT((V - c.mesh.V).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(RigidSkinning, RejectsWeightsOfTheWrongShape) {
  const SyntheticCharacter tube = makeTube();
  const Character& c = tube.character;
  const Eigen::MatrixXd W = Eigen::MatrixXd::Ones(3, 2);
  plugins::RigidSkinning deformer;
  EXPECT_THROW(deformer.bind({c.mesh, c.skeleton, W, tube.handles, c.examples}), Error);
}
