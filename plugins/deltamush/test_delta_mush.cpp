#include <gtest/gtest.h>

#include "crease_fixture.h"
#include "deformer_fixtures.h"
#include "delta_mush.h"
#include "skinning/mesh.h"
#include "test_data.h"

using namespace skinning;
using namespace skinning::test;
using skinning::plugins::DeltaMush;
using skinning::plugins::DeltaMushOptions;

namespace {

DeltaMushOptions options(int iterations, SmoothingWeights weighting = SmoothingWeights::Uniform) {
  DeltaMushOptions o;
  o.iterations = iterations;
  o.weighting = weighting;
  return o;
}

}  // namespace

TEST(DeltaMush, RestPoseAndRigidMotionAreExactOnTheHand) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  const Eigen::MatrixXd W = solverWeights(*hand, referenceHandles("hand"));
  const double diagonal = boundingBoxDiagonal(hand->mesh.V);
  DeltaMush dm(options(20, SmoothingWeights::Cotangent));
  dm.bind({hand->mesh, hand->skeleton, W, referenceHandles("hand"), hand->examples});
  const double rest = restPoseError(dm, hand->mesh, hand->skeleton) / diagonal;
  const double rigid = rigidMotionError(dm, hand->mesh, hand->skeleton) / diagonal;
  RecordProperty("rest_error_over_diagonal", std::to_string(rest));
  EXPECT_LT(rest, 1e-9);
  EXPECT_LT(rigid, 1e-9);
}

// The purpose: rigid (one-hot) weights fold the tube at a 90-degree bend. LBS
// stretches edges there by a factor 6.7 (|l/l0 - 1| = 5.7); Delta Mush
// smooths the fold out: 0.99, a 5.7 times smaller distortion.
TEST(DeltaMush, SmoothsTheFoldOfOneHotWeightsAtA90DegreeBend) {
  OneHotBentTube t(90.0);
  const Eigen::MatrixXd lbs = t.lbs();
  DeltaMush dm;  // defaults: 20 uniform steps of 0.5
  dm.bind(t.input());
  Eigen::MatrixXd V;
  dm.deform(t.bent, V);
  const double lbsDistortion = t.maxEdgeDistortion(lbs), dmDistortion = t.maxEdgeDistortion(V);
  RecordProperty("lbs_max_edge_distortion", std::to_string(lbsDistortion));
  RecordProperty("deltamush_max_edge_distortion", std::to_string(dmDistortion));
  EXPECT_GT(lbsDistortion, 5.0);
  EXPECT_LT(dmDistortion, 1.0);
  EXPECT_LT(dmDistortion, 0.2 * lbsDistortion);
  // iterations=0 is plain LBS.
  DeltaMush none(options(0));
  none.bind(t.input());
  none.deform(t.bent, V);
  EXPECT_LT(maxRowDistance(V, lbs), 1e-12);
}

// At 60 degrees the crease itself: LBS folds faces back (angles between
// adjacent face normals of 177 degrees, 31 vertices above 30 degrees where the
// rest tube has 15 everywhere); 40 steps of Delta Mush leave at most 17.3
// degrees and no creased vertex.
TEST(DeltaMush, RemovesTheCreaseOfOneHotWeightsAt60Degrees) {
  OneHotBentTube t(60.0);
  EXPECT_NEAR(t.maxCreaseDegrees(t.c().mesh.V), 15.0, 1e-6);  // 24 sides
  const Eigen::MatrixXd lbs = t.lbs();
  DeltaMush dm(options(40));
  dm.bind(t.input());
  Eigen::MatrixXd V;
  dm.deform(t.bent, V);
  EXPECT_GT(t.maxCreaseDegrees(lbs), 170.0);
  EXPECT_GT(t.creasedVertices(lbs, 30.0), 20);
  EXPECT_LT(t.maxCreaseDegrees(V), 18.0);
  EXPECT_EQ(t.creasedVertices(V, 30.0), 0);
}

TEST(DeltaMush, LoosePartsAndIsolatedVerticesStayFinite) {
  TubeWithLooseParts t(3);
  for (const auto weighting : {SmoothingWeights::Uniform, SmoothingWeights::Cotangent}) {
    DeltaMush dm(options(30, weighting));
    dm.bind(t.input());
    const auto stats = dm.statistics();
    EXPECT_EQ(*findStatistic(stats, "isolated vertices"), 3.0);
    // The loose triangle smooths down to its centroid: its vertices carry their
    // deltas with their bone instead of a frame.
    EXPECT_EQ(*findStatistic(stats, "frameless vertices"), 3.0);
    const SkeletonPose pose = forwardKinematics(t.ramp.c().skeleton, bentTube(t.ramp.c().skeleton.boneCount(), 50));
    Eigen::MatrixXd V;
    dm.deform(pose, V);
    ASSERT_TRUE(V.allFinite());
    // Isolated vertices are not smoothed and have no delta: their LBS position.
    const Eigen::MatrixXd lbs = denseAffineLbs(t.mesh.V, t.W, pose);
    for (int k = 0; k < t.isolatedCount; ++k)
      EXPECT_LT((V.row(t.firstIsolated + k) - lbs.row(t.firstIsolated + k)).norm(), 1e-12);
    // The loose triangle is on one bone: it moves rigidly with it.
    EXPECT_LT((V.bottomRows(3) - lbs.bottomRows(3)).rowwise().norm().maxCoeff(), 1e-12);
    EXPECT_LT(restPoseError(dm, t.mesh, t.ramp.c().skeleton), 1e-9 * boundingBoxDiagonal(t.mesh.V));
  }
}

TEST(DeltaMush, DoozyWithItsLoosePartsStaysFiniteAndExactAtRest) {
  SKINNING_REQUIRE_DATASET(doozy, "doozy");
  const Eigen::VectorXi& handles = referenceHandles("doozy");
  const Eigen::MatrixXd W = solverWeights(*doozy, handles);
  EXPECT_GT(connectedComponents(doozy->mesh).count, 1);
  DeltaMush dm(options(20, SmoothingWeights::Cotangent));
  dm.bind({doozy->mesh, doozy->skeleton, W, handles, doozy->examples});
  EXPECT_LT(restPoseError(dm, doozy->mesh, doozy->skeleton), 1e-9 * boundingBoxDiagonal(doozy->mesh.V));
  ASSERT_TRUE(doozy->animation);
  Eigen::MatrixXd V;
  for (int f = 0; f < doozy->animation->frameCount(); f += std::max(1, doozy->animation->frameCount() / 5)) {
    dm.deform(forwardKinematics(doozy->skeleton, doozy->animation->frame(f)), V);
    ASSERT_TRUE(V.allFinite()) << "frame " << f;
  }
  RecordProperty("doozy_degenerate_frames", std::to_string(*findStatistic(dm.statistics(), "degenerate frames")));
}

TEST(DeltaMush, TheOutputBufferIsReusedBetweenFrames) {
  RampTube t;
  DeltaMush dm;
  dm.bind(t.input());
  Eigen::MatrixXd V;
  dm.deform(forwardKinematics(t.c().skeleton, t.c().animation->frame(1)), V);
  const double* data = V.data();
  dm.deform(forwardKinematics(t.c().skeleton, t.c().animation->frame(2)), V);
  EXPECT_EQ(V.data(), data);
}

TEST(DeltaMush, BadInputIsAClearError) {
  RampTube t;
  DeltaMush dm;
  Eigen::MatrixXd V;
  EXPECT_THROW(dm.deform(restPose(t.c().skeleton), V), Error);
  const Eigen::MatrixXd wrongShape = Eigen::MatrixXd::Ones(5, 2);
  EXPECT_THROW(dm.bind({t.c().mesh, t.c().skeleton, wrongShape, t.tube.handles, t.c().examples}), Error);
  Eigen::MatrixXd withNaN = t.W;
  withNaN(7, 1) = std::nan("");
  EXPECT_THROW(dm.bind({t.c().mesh, t.c().skeleton, withNaN, t.tube.handles, t.c().examples}), Error);
  Mesh badMesh = t.c().mesh;
  badMesh.V(3, 2) = std::numeric_limits<double>::infinity();
  try {
    dm.bind({badMesh, t.c().skeleton, t.W, t.tube.handles, t.c().examples});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("deltamush"), std::string::npos) << e.what();
  }
  dm.bind(t.input());
  SkeletonPose tooShort = restPose(t.c().skeleton);
  tooShort.bones.pop_back();
  EXPECT_THROW(dm.deform(tooShort, V), Error);
  EXPECT_THROW(DeltaMush(options(-1)), Error);
  DeltaMushOptions o;
  o.step = 0.0;
  EXPECT_THROW(DeltaMush{o}, Error);
}

TEST(DeltaMush, CancellationIsHonoured) {
  RampTube t;
  DeltaMush dm;
  int calls = 0;
  EXPECT_THROW(dm.bind(t.input(),
                       [&](double, std::string_view) {
                         ++calls;
                         return calls < 3;
                       }),
               Cancelled);
  Eigen::MatrixXd V;
  EXPECT_THROW(dm.deform(restPose(t.c().skeleton), V), Error);  // not bound after a cancel
}

TEST(DeltaMush, DeclaresItsParameters) {
  const DeformerInfo info = DeltaMush::info();
  EXPECT_EQ(info.name, "deltamush");
  ASSERT_EQ(info.parameters.size(), 4u);
  ParameterSet p = info.defaults();
  EXPECT_THROW(p.assign("step=0"), Error);
  EXPECT_THROW(p.assign("weighting=mean"), Error);
  p.assign("weighting=cotangent");
  p.assign("iterations=5");
  auto deformer = info.create(p);
  RampTube t;
  deformer->bind(t.input());
  Eigen::MatrixXd V;
  deformer->deform(restPose(t.c().skeleton), V);
  EXPECT_LT(maxRowDistance(V, t.c().mesh.V), 1e-12);
}
