// Core's per-face rotation average (geometry/face_rotations.h), moved from the
// perface suite: the certified power iteration against Eigen's eigen-solver and
// the blender against markleyAverage of the face weights.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Eigenvalues>

#include "deformer_fixtures.h"
#include "skinning/geometry/face_rotations.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/synthetic.h"

using namespace skinning;
using namespace skinning::test;

namespace {

using Tube = RampTube;

double quaternionDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

}  // namespace

TEST(FaceRotations, PowerIterationMatchesTheEigenSolver) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  int checked = 0;
  double worst = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    // A few rotations, from clustered (typical skinning) to spread out (slow
    // convergence: lambda_2 close to lambda_1).
    const int count = 1 + trial % 6;
    const double spread = trial % 3 == 0 ? 2.0 : 0.3;
    std::vector<Eigen::Quaterniond> q;
    std::vector<double> w;
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector3d axis(gauss(rng), gauss(rng), gauss(rng));
      q.emplace_back(Eigen::AngleAxisd(spread * gauss(rng), axis.normalized()));
      if (uniform(rng) < 0.5) q.back().coeffs() *= -1.0;  // either sign
      w.push_back(uniform(rng));
    }
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    for (int i = 0; i < count; ++i) M += w[i] * q[i].coeffs() * q[i].coeffs().transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(M);
    const double gap = (eig.eigenvalues()[3] - eig.eigenvalues()[2]) / eig.eigenvalues()[3];
    int iterations = 0;
    const Eigen::Vector4d x = dominantEigenvector(M, q[0].coeffs(), &iterations);
    // Always a maximizer of eq. 5 ...
    EXPECT_NEAR(x.dot(M * x), eig.eigenvalues()[3], 1e-13 * eig.eigenvalues()[3]);
    // ... and the same rotation as markleyAverage wherever that is unique.
    if (gap > 1e-4) {
      const double d = quaternionDistance(Eigen::Quaterniond(x), markleyAverage(q, w));
      worst = std::max(worst, d);
      ++checked;
    }
  }
  EXPECT_GT(checked, 2500);
  EXPECT_LT(worst, 1e-10);
}

// The start (the dominant bone) orthogonal to the answer: 40% of the weight on
// the identity, 60% on two bones with the same rotation of 180 degrees. Power
// iteration alone would stay at the identity, an eigenvector of eigenvalue 0.4
// < 0.6; the certificate sends it to the eigen-solver.
TEST(FaceRotations, StartOrthogonalToTheAnswerIsCaught) {
  const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond half(Eigen::AngleAxisd(M_PI, Eigen::Vector3d(1, 2, 2).normalized()));
  const std::vector<Eigen::Quaterniond> q = {identity, half, half};
  const std::vector<double> w = {0.4, 0.3, 0.3};
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 3; ++i) M += w[i] * q[i].coeffs() * q[i].coeffs().transpose();
  int iterations = 0;
  const Eigen::Vector4d x = dominantEigenvector(M, identity.coeffs(), &iterations);
  EXPECT_EQ(iterations, -1);
  EXPECT_LT(quaternionDistance(Eigen::Quaterniond(x), half), 1e-12);
  EXPECT_LT(quaternionDistance(markleyAverage(q, w), half), 1e-12);
}

TEST(FaceRotations, BlenderAgreesWithMarkleyAverageOfFaceWeights) {
  Tube t;
  const Character& c = t.c();
  FaceRotationBlender blender;
  blender.bind(c.mesh.F, SparseWeights::fromDense(t.W));
  const SkeletonPose pose = forwardKinematics(c.skeleton, bentAndTwisted(c.skeleton.boneCount()));
  std::vector<Eigen::Quaterniond> q;
  blender.blend(pose.bones, q);
  ASSERT_EQ(static_cast<Eigen::Index>(q.size()), c.mesh.faceCount());
  const Eigen::MatrixXd H = faceWeights(c.mesh.F, t.W);
  std::vector<Eigen::Quaterniond> bones;
  for (const auto& b : pose.bones) bones.push_back(b.rotation);
  double worstDistance = 0, worstNorm = 0;
  for (Eigen::Index f = 0; f < c.mesh.faceCount(); ++f) {
    std::vector<double> h;
    for (Eigen::Index k = 0; k < H.cols(); ++k) h.push_back(H(f, k));
    worstDistance = std::max(worstDistance, quaternionDistance(q[f], markleyAverage(bones, h)));
    worstNorm = std::max(worstNorm, std::abs(q[f].norm() - 1.0));
  }
  EXPECT_LT(worstDistance, 1e-10);
  EXPECT_LT(worstNorm, 1e-14);
  EXPECT_EQ(blender.fallbacks(), 0);
  EXPECT_LT(blender.meanIterations(), 10.0);
}
