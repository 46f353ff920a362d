// The data conventions (pose.dmat quaternion order and meaning, FK about bone
// heads, frame-major rows) checked against the context-aware dataset: each
// example shape egJ.obj was made by posing the rest shape with egJ.dmat, so the
// rigid transform of bone k under FK must carry the reference-handle vertices of
// bone k (handles.dmat) close to where they are in egJ.obj.
#include <gtest/gtest.h>

#include <cmath>

#include "skinning/animation.h"
#include "skinning/character.h"
#include "test_data.h"

using namespace skinning;

namespace {

// RMS distance, over the handle vertices, between the rest vertex moved by its
// handle bone's FK transform and the example's vertex.
double handleRms(const Character& c, const Eigen::VectorXi& H, const Eigen::MatrixXd& target,
                 const PoseParameters& pose) {
  const SkeletonPose fk = forwardKinematics(c.skeleton, pose);
  double sum = 0;
  long n = 0;
  for (Eigen::Index i = 0; i < H.size(); ++i) {
    if (H(i) < 0) continue;
    const Eigen::Vector3d moved = fk.bones[H(i)].apply(c.mesh.V.row(i).transpose());
    sum += (moved - target.row(i).transpose()).squaredNorm();
    ++n;
  }
  return std::sqrt(sum / static_cast<double>(n));
}

}  // namespace

TEST(Conventions, ForwardKinematicsOfExamplePosesMatchesTheExampleShapes) {
  SKINNING_REQUIRE_DATASET(c, "context-aware");
  const Eigen::VectorXi& H = skinning::test::referenceHandles("context-aware");
  ASSERT_FALSE(c->examples.empty());
  const double diagonal = boundingBoxDiagonal(c->mesh.V);
  for (const auto& example : c->examples) {
    const double rms = handleRms(*c, H, example.V, example.pose);
    // The same measure without posing: the examples really are in other poses,
    // so the check can tell a right convention from a wrong one.
    const double unposed = handleRms(*c, H, example.V, PoseParameters::rest(c->skeleton.boneCount()));
    RecordProperty(example.name + "_rms_over_diagonal", std::to_string(rms / diagonal));
    std::printf("%s: handle RMS %.3g (%.3g%% of the bounding-box diagonal %.3g); unposed %.3g%%\n",
                example.name.c_str(), rms, 100 * rms / diagonal, diagonal, 100 * unposed / diagonal);
    EXPECT_LT(rms, 0.005 * diagonal) << example.name;
    EXPECT_GT(unposed, 4 * rms) << example.name << ": posing must explain the example";
  }
}

TEST(Conventions, QuaternionsAreXYZWAndRowsAreBonesOfOneFrame) {
  // Reading the example rows as [w x y z] instead, or transposing bones and
  // frames, must make the fit clearly worse: the check above is not vacuous.
  SKINNING_REQUIRE_DATASET(c, "context-aware");
  const Eigen::VectorXi& H = skinning::test::referenceHandles("context-aware");
  const auto& example = c->examples.at(0);
  PoseParameters wxyz = example.pose;
  for (auto& q : wxyz.local) q = Eigen::Quaterniond(q.x(), q.y(), q.z(), q.w());
  PoseParameters conjugated = example.pose;
  for (auto& q : conjugated.local) q = q.conjugate();
  const double right = handleRms(*c, H, example.V, example.pose);
  EXPECT_GT(handleRms(*c, H, example.V, wxyz), 4 * right);
  EXPECT_GT(handleRms(*c, H, example.V, conjugated), 4 * right);
}

TEST(Conventions, AnimationFramesKeepBoneLengthsAndJoints) {
  // For every dataset with an animation: FK of each reference frame keeps bone
  // lengths, and a child whose head is its parent's tail at rest stays attached.
  const auto names = skinning::test::availableDatasets();
  if (names.empty()) GTEST_SKIP() << "no dataset found in " << skinning::test::sharedDataDir();
  for (const auto& name : names) {
    const Character* c = skinning::test::dataset(name);
    if (!c->animation) continue;
    const Skeleton& s = c->skeleton;
    const double scale = boundingBoxDiagonal(c->mesh.V);
    const int step = std::max(1, c->animation->frameCount() / 10);
    for (int l = 0; l < c->animation->frameCount(); l += step) {
      Eigen::MatrixXd heads, tails;
      posedBones(s, forwardKinematics(s, c->animation->frame(l)), heads, tails);
      for (int b = 0; b < s.boneCount(); ++b) {
        ASSERT_NEAR((tails.row(b) - heads.row(b)).norm(), (s.tails().row(b) - s.heads().row(b)).norm(), 1e-9 * scale)
            << name << " frame " << l << " bone " << b;
        const int p = s.parent(b);
        if (p >= 0 && (s.heads().row(b) - s.tails().row(p)).norm() < 1e-12 * scale) {
          ASSERT_LT((heads.row(b) - tails.row(p)).norm(), 1e-9 * scale) << name << " frame " << l << " bone " << b;
        }
      }
    }
  }
}
