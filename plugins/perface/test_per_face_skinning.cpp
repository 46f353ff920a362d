#include <gtest/gtest.h>

#include "deformer_fixtures.h"
#include "per_face_skinning.h"
#include "skinning/geometry/poisson_stitching.h"
#include "skinning/synthetic.h"
#include "test_data.h"

using namespace skinning;
using namespace skinning::test;

namespace {

using Tube = RampTube;

// Two tubes side by side (the second shifted by +2 in y), as one mesh.
// secondHasRoot: the second tube gets a skeleton chain (and handles) of its own;
// otherwise it shares the first tube's bones and has no handle: a loose part.
struct TwoTubes {
  explicit TwoTubes(bool secondHasRoot) {
    const SyntheticCharacter t = makeTube();
    const Mesh& m = t.character.mesh;
    const Eigen::Index n = m.vertexCount();
    const int K = t.character.skeleton.boneCount();
    mesh.V.resize(2 * n, 3);
    mesh.V << m.V, m.V.rowwise() + Eigen::RowVector3d(0, 2, 0);
    mesh.F.resize(2 * m.faceCount(), 3);
    mesh.F << m.F, m.F.array() + static_cast<int>(n);
    const Eigen::MatrixXd W1 = tubeRampWeights(t, 0.3);
    const Skeleton& s = t.character.skeleton;
    if (secondHasRoot) {
      Eigen::MatrixXd heads(2 * K, 3), tails(2 * K, 3);
      heads << s.heads(), s.heads().rowwise() + Eigen::RowVector3d(0, 2, 0);
      tails << s.tails(), s.tails().rowwise() + Eigen::RowVector3d(0, 2, 0);
      Eigen::MatrixXi edges(2 * (K - 1), 2);
      edges << s.edges(), s.edges().array() + K;
      skeleton = Skeleton(heads, tails, edges);
      W = Eigen::MatrixXd::Zero(2 * n, 2 * K);
      W.topLeftCorner(n, K) = W1;
      W.bottomRightCorner(n, K) = W1;
      handles.resize(2 * n);
      handles << t.handles, (t.handles.array() >= 0).select(t.handles.array() + K, -1);
    } else {
      skeleton = s;
      W.resize(2 * n, K);
      W << W1, W1;
      handles = Eigen::VectorXi::Constant(2 * n, -1);
      handles.head(n) = t.handles;
    }
  }
  BindInput input() const { return {mesh, skeleton, W, handles, examples}; }
  Mesh mesh;
  Skeleton skeleton;
  Eigen::MatrixXd W;
  Eigen::VectorXi handles;
  std::vector<ExamplePose> examples;
};

}  // namespace

// ---- the perface deformer ----------------------------------------------------

TEST(PerFaceSkinning, FaceRotationsAreUnitAndTheRootHandleFollowsTheRoot) {
  Tube t;
  const Character& c = t.c();
  plugins::PerFaceSkinning deformer;
  deformer.bind(t.input());
  const SkeletonPose pose = forwardKinematics(c.skeleton, bentAndTwisted(c.skeleton.boneCount()));
  Eigen::MatrixXd V;
  deformer.deform(pose, V);
  ASSERT_TRUE(V.allFinite());
  for (const auto& q : deformer.faceRotations()) ASSERT_NEAR(q.norm(), 1.0, 1e-14);
  int checked = 0;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (t.tube.handles(i) == c.skeleton.primaryRoot()) {
      EXPECT_LT((V.row(i).transpose() - pose.bones[0].apply(c.mesh.V.row(i).transpose())).norm(), 1e-12);
      ++checked;
    }
  EXPECT_GT(checked, 0);
}

// Connected by construction (one vertex array over the rest triangles); check
// that no triangle tears or collapses: every edge stays within a factor 2 of its
// rest length, and the result is close to LBS on this smooth bend.
TEST(PerFaceSkinning, StaysConnectedAndCloseToLbsOnASmoothBend) {
  Tube t;
  const Character& c = t.c();
  plugins::PerFaceSkinning deformer;
  deformer.bind(t.input());
  const SkeletonPose pose = forwardKinematics(c.skeleton, bentTube(c.skeleton.boneCount(), 30));
  Eigen::MatrixXd V, Vlbs;
  deformer.deform(pose, V);
  double minRatio = 1e9, maxRatio = 0;
  for (Eigen::Index f = 0; f < c.mesh.faceCount(); ++f)
    for (int e = 0; e < 3; ++e) {
      const int a = c.mesh.F(f, e), b = c.mesh.F(f, (e + 1) % 3);
      const double ratio = (V.row(a) - V.row(b)).norm() / (c.mesh.V.row(a) - c.mesh.V.row(b)).norm();
      minRatio = std::min(minRatio, ratio);
      maxRatio = std::max(maxRatio, ratio);
    }
  EXPECT_GT(minRatio, 0.5);
  EXPECT_LT(maxRatio, 2.0);
  BoneMatrices bones;
  packBoneMatrices(pose.bones, bones);
  linearBlend(SparseWeights::fromDense(t.W), bones, c.mesh.V, Vlbs);
  EXPECT_LT(rmsRowDistance(V, Vlbs), 0.03 * boundingBoxDiagonal(c.mesh.V));
  const auto stats = deformer.statistics();
  const auto residual =
      std::find_if(stats.begin(), stats.end(), [](auto& s) { return s.first == "stitching residual"; });
  ASSERT_NE(residual, stats.end());
  EXPECT_GT(residual->second, 0.0);
  EXPECT_LT(residual->second, 0.2);
}

TEST(PerFaceSkinning, LooseComponentIsPinnedAtItsLbsCentroid) {
  TwoTubes two(false);
  plugins::PerFaceSkinning deformer;
  WarningCollector warnings;
  deformer.bind(two.input());
  EXPECT_TRUE(warnings.contains("1 mesh components contain no root-handle vertex"));
  ASSERT_EQ(deformer.stitching().looseComponents().size(), 1u);
  const auto& loose = deformer.stitching().looseComponents()[0];
  EXPECT_EQ(static_cast<Eigen::Index>(loose.vertices.size()), two.mesh.vertexCount() / 2);

  const SkeletonPose pose = forwardKinematics(two.skeleton, bentAndTwisted(two.skeleton.boneCount()));
  Eigen::MatrixXd V, Vlbs;
  deformer.deform(pose, V);
  ASSERT_TRUE(V.allFinite());
  BoneMatrices bones;
  packBoneMatrices(pose.bones, bones);
  linearBlend(SparseWeights::fromDense(two.W), bones, two.mesh.V, Vlbs);
  EXPECT_LT((deformer.stitching().centroid(0, V) - deformer.stitching().centroid(0, Vlbs)).norm(), 1e-12);
  // The loose tube bends like the attached one: same shape up to the offset.
  const Eigen::Index n = two.mesh.vertexCount() / 2;
  const Eigen::MatrixXd first = V.topRows(n), second = V.bottomRows(n);
  const Eigen::RowVector3d offset = second.colwise().mean() - first.colwise().mean();
  EXPECT_LT(maxRowDistance(second.rowwise() - offset, first), 0.05);

  // A rigid motion of every bone moves both rigidly.
  const RigidTransform T = someRigidMotion();
  deformer.deform(uniformPose(two.skeleton.boneCount(), T), V);
  EXPECT_LT(maxRowDistance(V, applyRigid(T, two.mesh.V)), 1e-10);
}

TEST(PerFaceSkinning, EveryRootsHandleIsFixed) {
  TwoTubes two(true);
  ASSERT_EQ(two.skeleton.roots().size(), 2u);
  plugins::PerFaceSkinning deformer;
  deformer.bind(two.input());
  EXPECT_TRUE(deformer.stitching().looseComponents().empty());
  // Each chain moved rigidly by its own transform.
  const int K = two.skeleton.boneCount() / 2;
  RigidTransform A = someRigidMotion(), B;
  B.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(-0.8, Eigen::Vector3d::UnitY()));
  B.translation << -3, 0.5, 1;
  SkeletonPose pose = uniformPose(2 * K, A);
  for (int k = K; k < 2 * K; ++k) pose.bones[k] = B;
  Eigen::MatrixXd V;
  deformer.deform(pose, V);
  const Eigen::Index n = two.mesh.vertexCount() / 2;
  EXPECT_LT(maxRowDistance(V.topRows(n), applyRigid(A, two.mesh.V.topRows(n))), 1e-10);
  EXPECT_LT(maxRowDistance(V.bottomRows(n), applyRigid(B, two.mesh.V.bottomRows(n))), 1e-10);
}

TEST(PerFaceSkinning, BadInputIsAClearError) {
  Tube t;
  plugins::PerFaceSkinning deformer;
  Eigen::MatrixXd V;
  EXPECT_THROW(deformer.deform(restPose(t.c().skeleton), V), Error);
  const Eigen::VectorXi shortHandles = Eigen::VectorXi::Constant(4, -1);
  EXPECT_THROW(deformer.bind({t.c().mesh, t.c().skeleton, t.W, shortHandles, t.c().examples}), Error);
  Eigen::VectorXi badHandles = t.tube.handles;
  badHandles(0) = 99;
  EXPECT_THROW(deformer.bind({t.c().mesh, t.c().skeleton, t.W, badHandles, t.c().examples}), Error);
}

// ---- real datasets ------------------------------------------------------------

#ifdef SKINNING_HAVE_HARMONIC
namespace {

void checkOnDataset(const std::string& name, bool expectLoose) {
  const Character* c = dataset(name);
  const Eigen::MatrixXd& W = harmonicWeights(name);
  const Eigen::VectorXi& H = referenceHandles(name);
  plugins::PerFaceSkinning deformer;
  std::vector<ExamplePose> none;
  WarningCollector warnings;
  deformer.bind({c->mesh, c->skeleton, W, H, none});
  const auto& loose = deformer.stitching().looseComponents();
  if (expectLoose) {
    EXPECT_GT(loose.size(), 0u) << name;
  }
  Eigen::MatrixXd V;
  deformer.deform(restPose(c->skeleton), V);
  EXPECT_LT(maxRowDistance(V, c->mesh.V), 1e-8 * boundingBoxDiagonal(c->mesh.V)) << name;

  ASSERT_TRUE(c->animation.has_value());
  const PoseParameters p = c->animation->frame(c->animation->frameCount() / 2);
  const SkeletonPose pose = forwardKinematics(c->skeleton, p);
  deformer.deform(pose, V);
  ASSERT_TRUE(V.allFinite()) << name;
  for (const auto& q : deformer.faceRotations()) ASSERT_NEAR(q.norm(), 1.0, 1e-13);
  // Fixed: every root's handle under its root's transform.
  for (int v : deformer.stitching().fixedVertices())
    ASSERT_LT((V.row(v).transpose() - pose.bones[H(v)].apply(c->mesh.V.row(v).transpose())).norm(), 1e-12);
  // Loose parts sit where LBS puts their centroid, and do not drift away from it.
  Eigen::MatrixXd Vlbs;
  BoneMatrices bones;
  packBoneMatrices(pose.bones, bones);
  linearBlend(SparseWeights::fromDense(W), bones, c->mesh.V, Vlbs);
  for (std::size_t k = 0; k < loose.size(); ++k)
    EXPECT_LT((deformer.stitching().centroid(static_cast<int>(k), V) -
               deformer.stitching().centroid(static_cast<int>(k), Vlbs))
                  .norm(),
              1e-9 * boundingBoxDiagonal(c->mesh.V))
        << name << " component " << k;
  EXPECT_LT(rmsRowDistance(V, Vlbs), 0.05 * boundingBoxDiagonal(c->mesh.V)) << name;
}

}  // namespace

TEST(PerFaceSkinningData, DoozyLoosePartsArePinned) {
  SKINNING_REQUIRE_DATASET(c, "doozy");
  checkOnDataset("doozy", true);
}

TEST(PerFaceSkinningData, BigVegasLoosePartsArePinned) {
  SKINNING_REQUIRE_DATASET(c, "big_vegas");
  checkOnDataset("big_vegas", true);
}

TEST(PerFaceSkinningData, HandIsHeldByItsRootBone10) {
  SKINNING_REQUIRE_DATASET(c, "hand");
  ASSERT_EQ(c->skeleton.roots().size(), 1u);
  EXPECT_EQ(c->skeleton.roots()[0], 10);
  checkOnDataset("hand", false);
  plugins::PerFaceSkinning deformer;
  std::vector<ExamplePose> none;
  deformer.bind({c->mesh, c->skeleton, harmonicWeights("hand"), referenceHandles("hand"), none});
  for (int v : deformer.stitching().fixedVertices()) ASSERT_EQ(referenceHandles("hand")(v), 10);
  EXPECT_GT(deformer.stitching().fixedVertices().size(), 0u);
}
#endif
