#include <gtest/gtest.h>

#include "crease_fixture.h"
#include "deformer_fixtures.h"
#include "direct_delta_mush.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/mesh.h"
#include "skinning/plugin/plugin_manager.h"
#include "test_data.h"

using namespace skinning;
using namespace skinning::test;
using skinning::plugins::DirectDeltaMush;
using skinning::plugins::DirectDeltaMushOptions;

namespace {

DirectDeltaMushOptions options(int p, double alpha = 0.0, SmoothingWeights weighting = SmoothingWeights::Cotangent) {
  DirectDeltaMushOptions o;
  o.iterations = p;
  o.alpha = alpha;
  o.weighting = weighting;
  return o;
}

}  // namespace

TEST(DirectDeltaMush, RestPoseAndRigidMotionAreExactOnTheHand) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  const Eigen::MatrixXd W = solverWeights(*hand, referenceHandles("hand"));
  const double diagonal = boundingBoxDiagonal(hand->mesh.V);
  DirectDeltaMush ddm(options(10));
  ddm.bind({hand->mesh, hand->skeleton, W, referenceHandles("hand"), hand->examples});
  EXPECT_LT(restPoseError(ddm, hand->mesh, hand->skeleton), 1e-9 * diagonal);
  EXPECT_LT(rigidMotionError(ddm, hand->mesh, hand->skeleton), 1e-9 * diagonal);
  const double perVertex = *findStatistic(ddm.statistics(), "omegas per vertex");
  RecordProperty("hand_omegas_per_vertex", std::to_string(perVertex));
  EXPECT_GE(perVertex, 1.0);
  EXPECT_LT(perVertex, hand->skeleton.boneCount());  // sparse: far fewer than K
}

// p = 0: no smoothing, Omega_ij = w_ij u_i u_i^T, and the fit gives LBS with the
// bones' rigid transforms.
TEST(DirectDeltaMush, NoSmoothingIsLinearBlendSkinning) {
  RampTube t;
  DirectDeltaMush ddm(options(0));
  ddm.bind(t.input());
  const SkeletonPose pose = forwardKinematics(t.c().skeleton, bentTube(t.c().skeleton.boneCount(), 40));
  Eigen::MatrixXd V;
  ddm.deform(pose, V);
  EXPECT_LT(maxRowDistance(V, denseAffineLbs(t.c().mesh.V, t.W, pose)), 1e-12);
}

// The purpose, as for Delta Mush: one-hot weights fold the tube at a 90-degree
// bend (LBS: max edge distortion 5.7, face normals folded back by 179 degrees,
// 44 vertices creased above 30 degrees). With the defaults (p = 20, lambda = 3,
// cotangent, alpha = 0) the crease is gone: at most 17.5 degrees (rest: 15)
// and an edge distortion of 0.89.
TEST(DirectDeltaMush, RemovesTheCreaseOfOneHotWeightsAt90Degrees) {
  OneHotBentTube t(90.0);
  const Eigen::MatrixXd lbs = t.lbs();
  DirectDeltaMush ddm;
  ddm.bind(t.input());
  Eigen::MatrixXd V;
  ddm.deform(t.bent, V);
  RecordProperty("ddm_max_crease_degrees", std::to_string(t.maxCreaseDegrees(V)));
  RecordProperty("ddm_max_edge_distortion", std::to_string(t.maxEdgeDistortion(V)));
  EXPECT_GT(t.maxCreaseDegrees(lbs), 170.0);
  EXPECT_GT(t.creasedVertices(lbs, 30.0), 40);
  EXPECT_GT(t.maxEdgeDistortion(lbs), 5.0);
  EXPECT_LT(t.maxCreaseDegrees(V), 20.0);
  EXPECT_EQ(t.creasedVertices(V, 30.0), 0);
  EXPECT_LT(t.maxEdgeDistortion(V), 0.2 * t.maxEdgeDistortion(lbs));
  // libigl's example parameters (alpha = 0.8: translations closer to LBS) still
  // reduce the crease, less: 11 creased vertices.
  DirectDeltaMush libigl(options(20, 0.8));
  libigl.bind(t.input());
  libigl.deform(t.bent, V);
  EXPECT_LT(t.creasedVertices(V, 30.0), t.creasedVertices(lbs, 30.0) / 2);
  EXPECT_LT(t.maxEdgeDistortion(V), 0.2 * t.maxEdgeDistortion(lbs));
}

// Against deltamush (loaded from its plugin at run time: this plugin depends on
// core only). Both smooth the crease; they are different methods (explicit
// smoothing of the posed mesh + frames vs implicit smoothing folded into a
// per-vertex rigid fit), so the shapes differ: with both at their defaults
// ddm's implicit smoothing (p = 20, lambda = 3) reaches further than 20
// explicit steps of 0.5, and rounds the bend more widely: the two differ by up
// to 8.0% of the diagonal (RMS 1.6%), while deltamush is 6.2% from LBS.
TEST(DirectDeltaMush, AgreesWithDeltaMushInSpirit) {
  PluginManager manager;
  manager.loadDefaultPaths();
  const DeformerInfo* deltamush = manager.registry().deformers.find("deltamush");
  if (!deltamush) GTEST_SKIP() << "the deltamush plugin is not on the plugin search path (SKINNING_PLUGIN_PATH)";
  OneHotBentTube t(90.0);
  const double diagonal = boundingBoxDiagonal(t.c().mesh.V);
  Eigen::MatrixXd Vdm, Vddm;
  {
    auto dm = deltamush->create(deltamush->defaults());
    dm->bind(t.input());
    dm->deform(t.bent, Vdm);
  }
  DirectDeltaMush ddm;
  ddm.bind(t.input());
  ddm.deform(t.bent, Vddm);
  const Eigen::MatrixXd lbs = t.lbs();
  const double maxDifference = maxRowDistance(Vdm, Vddm) / diagonal;
  const double rmsDifference = rmsRowDistance(Vdm, Vddm) / diagonal;
  const double lbsToDm = maxRowDistance(lbs, Vdm) / diagonal;
  RecordProperty("ddm_vs_deltamush_max_over_diagonal", std::to_string(maxDifference));
  RecordProperty("ddm_vs_deltamush_rms_over_diagonal", std::to_string(rmsDifference));
  std::printf("ddm vs deltamush: max %.4f, rms %.5f of the diagonal; lbs vs deltamush max %.4f\n", maxDifference,
              rmsDifference, lbsToDm);
  EXPECT_GT(maxDifference, 1e-4);  // different methods
  EXPECT_LT(maxDifference, 0.1);
  EXPECT_LT(rmsDifference, 0.02);
  EXPECT_LT(maxRowDistance(lbs, Vddm) / diagonal, 0.15);
  EXPECT_LT(t.maxEdgeDistortion(Vdm), 0.2 * t.maxEdgeDistortion(lbs));
  EXPECT_LT(t.maxEdgeDistortion(Vddm), 0.2 * t.maxEdgeDistortion(lbs));
}

TEST(DirectDeltaMush, TheThresholdKeepsFewOmegasAndChangesLittle) {
  RampTube t;
  const double diagonal = boundingBoxDiagonal(t.c().mesh.V);
  DirectDeltaMushOptions all = options(20), sparse = options(20);
  all.omegaThreshold = 0.0;
  sparse.omegaThreshold = 1e-3;
  DirectDeltaMush full(all), thin(sparse);
  full.bind(t.input());
  thin.bind(t.input());
  const double fullCount = *findStatistic(full.statistics(), "omegas per vertex");
  const double thinCount = *findStatistic(thin.statistics(), "omegas per vertex");
  EXPECT_NEAR(fullCount, t.c().skeleton.boneCount(), 1e-9);  // implicit smoothing reaches every bone
  EXPECT_LT(thinCount, fullCount - 0.5);
  EXPECT_LT(*findStatistic(thin.statistics(), "dropped weight"), 5e-3);
  const SkeletonPose pose = forwardKinematics(t.c().skeleton, bentTube(t.c().skeleton.boneCount(), 60));
  Eigen::MatrixXd A, B;
  full.deform(pose, A);
  thin.deform(pose, B);
  EXPECT_LT(maxRowDistance(A, B), 5e-3 * diagonal);
  EXPECT_LT(restPoseError(thin, t.c().mesh, t.c().skeleton), 1e-9 * diagonal);
}

TEST(DirectDeltaMush, LoosePartsAndIsolatedVerticesStayFinite) {
  TubeWithLooseParts t(3);
  DirectDeltaMush ddm(options(20, 0.5));
  ddm.bind(t.input());
  EXPECT_EQ(*findStatistic(ddm.statistics(), "isolated vertices"), 3.0);
  const SkeletonPose pose = forwardKinematics(t.ramp.c().skeleton, bentTube(t.ramp.c().skeleton.boneCount(), 50));
  Eigen::MatrixXd V;
  ddm.deform(pose, V);
  ASSERT_TRUE(V.allFinite());
  const Eigen::MatrixXd lbs = denseAffineLbs(t.mesh.V, t.W, pose);
  for (int k = 0; k < t.isolatedCount; ++k)
    EXPECT_LT((V.row(t.firstIsolated + k) - lbs.row(t.firstIsolated + k)).norm(), 1e-12);
  EXPECT_LT((V.bottomRows(3) - lbs.bottomRows(3)).rowwise().norm().maxCoeff(), 1e-12);  // one bone: rigid
  EXPECT_LT(restPoseError(ddm, t.mesh, t.ramp.c().skeleton), 1e-9 * boundingBoxDiagonal(t.mesh.V));
}

TEST(DirectDeltaMush, DoozyWithItsLoosePartsStaysFinite) {
  SKINNING_REQUIRE_DATASET(doozy, "doozy");
  const Eigen::VectorXi& handles = referenceHandles("doozy");
  const Eigen::MatrixXd W = solverWeights(*doozy, handles);
  DirectDeltaMush ddm(options(5));
  ddm.bind({doozy->mesh, doozy->skeleton, W, handles, doozy->examples});
  EXPECT_LT(restPoseError(ddm, doozy->mesh, doozy->skeleton), 1e-9 * boundingBoxDiagonal(doozy->mesh.V));
  ASSERT_TRUE(doozy->animation);
  Eigen::MatrixXd V;
  ddm.deform(forwardKinematics(doozy->skeleton, doozy->animation->frame(doozy->animation->frameCount() / 2)), V);
  EXPECT_TRUE(V.allFinite());
}

TEST(DirectDeltaMush, BadInputIsAClearError) {
  RampTube t;
  DirectDeltaMush ddm;
  Eigen::MatrixXd V;
  EXPECT_THROW(ddm.deform(restPose(t.c().skeleton), V), Error);
  const Eigen::MatrixXd wrongShape = Eigen::MatrixXd::Ones(5, 2);
  EXPECT_THROW(ddm.bind({t.c().mesh, t.c().skeleton, wrongShape, t.tube.handles, t.c().examples}), Error);
  Eigen::MatrixXd withNaN = t.W;
  withNaN(7, 1) = std::nan("");
  EXPECT_THROW(ddm.bind({t.c().mesh, t.c().skeleton, withNaN, t.tube.handles, t.c().examples}), Error);
  Mesh badMesh = t.c().mesh;
  badMesh.V(3, 2) = std::nan("");
  try {
    ddm.bind({badMesh, t.c().skeleton, t.W, t.tube.handles, t.c().examples});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ddm"), std::string::npos) << e.what();
  }
  ddm.bind(t.input());
  SkeletonPose tooShort = restPose(t.c().skeleton);
  tooShort.bones.pop_back();
  EXPECT_THROW(ddm.deform(tooShort, V), Error);
  EXPECT_THROW(DirectDeltaMush(options(-1)), Error);
  EXPECT_THROW(DirectDeltaMush(options(5, 1.0)), Error);  // alpha must be < 1
  DirectDeltaMushOptions o;
  o.lambda = 0.0;
  EXPECT_THROW(DirectDeltaMush{o}, Error);
}

TEST(DirectDeltaMush, CancellationIsHonoured) {
  RampTube t;
  DirectDeltaMush ddm;
  int calls = 0;
  EXPECT_THROW(ddm.bind(t.input(),
                        [&](double, std::string_view) {
                          ++calls;
                          return calls < 3;
                        }),
               Cancelled);
  Eigen::MatrixXd V;
  EXPECT_THROW(ddm.deform(restPose(t.c().skeleton), V), Error);
}

TEST(DirectDeltaMush, DeclaresItsParameters) {
  const DeformerInfo info = DirectDeltaMush::info();
  EXPECT_EQ(info.name, "ddm");
  ParameterSet p = info.defaults();
  EXPECT_THROW(p.assign("alpha=1"), Error);
  EXPECT_THROW(p.assign("lambda=0"), Error);
  p.assign("weighting=uniform");
  p.assign("p=3");
  p.assign("alpha=0.5");
  auto deformer = info.create(p);
  RampTube t;
  deformer->bind(t.input());
  Eigen::MatrixXd V;
  deformer->deform(restPose(t.c().skeleton), V);
  EXPECT_LT(maxRowDistance(V, t.c().mesh.V), 1e-12);
}
