#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>

#include "deformer_fixtures.h"
#include "optimized_centers.h"
#include "skinning/metrics.h"
#include "skinning/synthetic.h"
#include "test_data.h"

using namespace skinning;
using namespace skinning::test;

namespace {

// The paper's per-frame formula written out: R_i = normalized quaternion blend,
// t_i = LBS_i(p*_i) - R_i p*_i, v' = R_i v + t_i.
Eigen::MatrixXd referenceCor(const Eigen::MatrixXd& V, const Eigen::MatrixXd& W, const Eigen::MatrixXd& P,
                             const SkeletonPose& pose) {
  const Eigen::MatrixXd lbsOfCenters = denseRigidLbs(P, W, pose);
  Eigen::MatrixXd out(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Quaterniond qd = pose.bones[dominantBone(W, i)].rotation;
    Eigen::Vector4d q = Eigen::Vector4d::Zero();
    for (Eigen::Index k = 0; k < W.cols(); ++k) {
      const Eigen::Quaterniond& r = pose.bones[k].rotation;
      q += W(i, k) * (r.dot(qd) < 0 ? -1.0 : 1.0) * r.coeffs();
    }
    const Eigen::Matrix3d R = Eigen::Quaterniond(q.normalized()).toRotationMatrix();
    const Eigen::Vector3d t = lbsOfCenters.row(i).transpose() - R * P.row(i).transpose();
    out.row(i) = (R * V.row(i).transpose() + t).transpose();
  }
  return out;
}

// The centers written out: the O(#V x #T) sums of the paper over the original
// triangles (no subdivision), for the listed vertices.
Eigen::RowVector3d bruteForceCenter(const Mesh& mesh, const Eigen::MatrixXd& W, Eigen::Index i, double sigma,
                                    bool* has) {
  Eigen::RowVector3d num = Eigen::RowVector3d::Zero();
  double den = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::RowVector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const Eigen::RowVectorXd wt = (W.row(mesh.F(f, 0)) + W.row(mesh.F(f, 1)) + W.row(mesh.F(f, 2))) / 3.0;
    double s = 0;
    for (Eigen::Index j = 0; j < W.cols(); ++j)
      for (Eigen::Index k = j + 1; k < W.cols(); ++k) {
        if (W(i, j) == 0 || W(i, k) == 0) continue;  // a zero factor: the term is 0
        const double d = W(i, j) * wt(k) - W(i, k) * wt(j);
        s += W(i, j) * W(i, k) * wt(j) * wt(k) * std::exp(-d * d / (sigma * sigma));
      }
    num += s * area * (a + b + c) / 3.0;
    den += s * area;
  }
  *has = den > 0;
  return *has ? Eigen::RowVector3d(num / den) : Eigen::RowVector3d(mesh.V.row(i));
}

double statistic(const Deformer& d, const std::string& name) { return findStatistic(d.statistics(), name).value(); }

// Distance from x to the segment [a, b].
double segmentDistance(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double t = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (x - (a + t * (b - a))).norm();
}

plugins::OptimizedCentersOfRotation withOptions(double sigma, double epsilon) {
  plugins::CenterOfRotationOptions o;
  o.sigma = sigma;
  o.epsilon = epsilon;
  return plugins::OptimizedCentersOfRotation(o);
}

}  // namespace

// The tube is rotationally symmetric and its ramp weights depend on x only, so
// every center lies on the axis, near its vertex's cross-section.
TEST(OptimizedCenters, CentersOfTheTubeLieOnItsAxis) {
  RampTube t;
  plugins::OptimizedCentersOfRotation cor;
  cor.bind(t.input());
  const Eigen::MatrixXd& P = cor.centers();
  int centered = 0;
  double offAxis = 0, alongAxis = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    if (!cor.hasCenter()[i]) continue;
    ++centered;
    offAxis = std::max(offAxis, P.row(i).tail<2>().norm());
    alongAxis = std::max(alongAxis, std::abs(P(i, 0) - t.c().mesh.V(i, 0)));
  }
  // 3 joints, rings spaced 1/12 apart, ramp +-0.3: 7 blended rings of 24 per joint.
  EXPECT_EQ(centered, 3 * 7 * 24);
  EXPECT_EQ(statistic(cor, "vertices with a center"), centered);
  EXPECT_EQ(statistic(cor, "vertices without a center"), t.c().mesh.vertexCount() - centered);
  EXPECT_EQ(statistic(cor, "distinct weight rows"), 4 + 3 * 7);  // 4 single-bone rows, 7 per joint
  EXPECT_LT(offAxis, 1e-12);
  // Near the ends of a ramp the similar rows lie on one side: measured 0.0188,
  // under a quarter of the ring spacing.
  EXPECT_LT(alongAxis, 0.25 / 12);
}

// Bucketing by bone pairs and grouping equal rows must not change the sums:
// with subdivision off they equal the O(#V x #T) definition.
TEST(OptimizedCenters, CentersEqualTheWrittenOutSums) {
  SKINNING_REQUIRE_DATASET(c, "hand");
  const Eigen::MatrixXd W = solverWeights(*c, referenceHandles("hand"));
  for (const double sigma : {0.1, 0.03}) {
    plugins::CenterOfRotationOptions o;
    o.sigma = sigma;
    o.epsilon = 1.5;  // no subdivision
    o.tolerance = 0;  // every term
    plugins::OptimizedCentersOfRotation cor(o);
    cor.bind({c->mesh, c->skeleton, W, referenceHandles("hand"), c->examples});
    int blended = 0;  // triangles whose vertices have two or more bones between them
    for (Eigen::Index f = 0; f < c->mesh.F.rows(); ++f)
      blended += ((W.row(c->mesh.F(f, 0)) + W.row(c->mesh.F(f, 1)) + W.row(c->mesh.F(f, 2))).array() > 0).count() >= 2;
    EXPECT_EQ(statistic(cor, "integration triangles"), blended);
    std::mt19937 random(7);
    std::uniform_int_distribution<Eigen::Index> pick(0, c->mesh.vertexCount() - 1);
    double worst = 0;
    int checked = 0, centered = 0;
    while (checked < 60) {
      const Eigen::Index i = pick(random);
      bool has = false;
      const Eigen::RowVector3d p = bruteForceCenter(c->mesh, W, i, sigma, &has);
      if ((W.row(i).array() > 0).count() < 2) continue;  // single bone: nothing to compare
      ++checked;
      centered += has;
      EXPECT_EQ(static_cast<bool>(cor.hasCenter()[i]), has) << "vertex " << i;
      worst = std::max(worst, (p - cor.centers().row(i)).norm());
    }
    EXPECT_EQ(centered, checked);
    EXPECT_LT(worst, 1e-12 * boundingBoxDiagonal(c->mesh.V)) << "sigma " << sigma;
    // The default tolerance skips terms bounded by 1e-9 of each denominator.
    o.tolerance = 1e-9;
    plugins::OptimizedCentersOfRotation truncated(o);
    truncated.bind({c->mesh, c->skeleton, W, referenceHandles("hand"), c->examples});
    EXPECT_LT(statistic(truncated, "similarity terms"), 0.9 * statistic(cor, "similarity terms"));  // measured 0.85
    EXPECT_LT(maxRowDistance(truncated.centers(), cor.centers()), 2e-9 * boundingBoxDiagonal(c->mesh.V));
  }
}

TEST(OptimizedCenters, DeformIsThePapersFormula) {
  RampTube t;
  plugins::OptimizedCentersOfRotation cor;
  cor.bind(t.input());
  for (int frame = 0; frame < t.c().animation->frameCount(); ++frame) {
    PoseParameters p = t.c().animation->frame(frame);
    p.worldTranslation = Eigen::Vector3d(-0.3, 0.5, 0.25);
    p.local[0] = Eigen::Quaterniond(Eigen::AngleAxisd(0.4 * frame, Eigen::Vector3d(1, 1, 0).normalized()));
    p.local[2] = Eigen::Quaterniond(Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitX())) * p.local[2];
    const SkeletonPose pose = forwardKinematics(t.c().skeleton, p);
    Eigen::MatrixXd V;
    cor.deform(pose, V);
    EXPECT_LT(maxRowDistance(V, referenceCor(t.c().mesh.V, t.W, cor.centers(), pose)), 1e-12) << "frame " << frame;
  }
}

// 180 degree twist of bone 1 about its own axis: LBS collapses the joint (the
// candy wrapper); DQS and cor rotate each cross-section about the axis, which
// every bone keeps fixed, so the centers stay put and cor equals DQS.
TEST(OptimizedCenters, TwistedTubeKeepsItsVolumeLikeDqs) {
  TubeOptions o;
  o.bones = 2;
  RampTube t(o, 0.5);
  plugins::OptimizedCentersOfRotation cor;
  cor.bind(t.input());
  PoseParameters p = PoseParameters::rest(2);
  p.local[1] = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  const SkeletonPose pose = forwardKinematics(t.c().skeleton, p);
  Eigen::MatrixXd Vcor;
  cor.deform(pose, Vcor);
  const Eigen::MatrixXd Vlbs = denseRigidLbs(t.c().mesh.V, t.W, pose), Vdqs = denseDqs(t.c().mesh.V, t.W, pose);
  const Mesh& rest = t.c().mesh;
  ASSERT_TRUE(isClosedSurface(rest.F));
  const double lbs = volumeRatio(rest.V, Vlbs, rest.F), dqs = volumeRatio(rest.V, Vdqs, rest.F),
               ours = volumeRatio(rest.V, Vcor, rest.F);
  RecordProperty("volume_lbs", std::to_string(lbs));
  RecordProperty("volume_dqs", std::to_string(dqs));
  RecordProperty("volume_cor", std::to_string(ours));
  EXPECT_LT(lbs, 0.85);          // measured 0.833
  EXPECT_NEAR(dqs, 1.0, 0.02);   // measured 0.983
  EXPECT_NEAR(ours, dqs, 1e-9);  // the same motion
  EXPECT_LT(maxRowDistance(Vcor, Vdqs), 1e-12);
}

// The paper's point against DQS: at a 90 degree bend DQS rotates the blended
// vertices about the joint, so the outside of the elbow bulges beyond the
// tube's radius; cor rotates each cross-section about its own center, moved
// by LBS, and does not bulge. Measured: the largest distance of a vertex from
// the posed bones minus the radius, and the volume.
TEST(OptimizedCenters, BentJointDoesNotBulgeLikeDqs) {
  TubeOptions o;
  o.bones = 2;
  RampTube t(o, 0.6);
  plugins::OptimizedCentersOfRotation cor;
  cor.bind(t.input());
  PoseParameters p = PoseParameters::rest(2);
  p.local[1] = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const SkeletonPose pose = forwardKinematics(t.c().skeleton, p);
  Eigen::MatrixXd Vcor;
  cor.deform(pose, Vcor);
  const Eigen::MatrixXd Vlbs = denseRigidLbs(t.c().mesh.V, t.W, pose), Vdqs = denseDqs(t.c().mesh.V, t.W, pose);
  Eigen::MatrixXd heads, tails;
  posedBones(t.c().skeleton, pose, heads, tails);
  auto bulge = [&](const Eigen::MatrixXd& V) {
    double worst = -1e300;
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
      const Eigen::Vector3d x = V.row(i).transpose();
      double d = 1e300;
      for (int k = 0; k < 2; ++k)
        d = std::min(d, segmentDistance(x, heads.row(k).transpose(), tails.row(k).transpose()));
      worst = std::max(worst, d - o.radius);
    }
    return worst;
  };
  const Mesh& rest = t.c().mesh;
  const double bulgeLbs = bulge(Vlbs), bulgeDqs = bulge(Vdqs), bulgeCor = bulge(Vcor);
  const double volLbs = volumeRatio(rest.V, Vlbs, rest.F), volDqs = volumeRatio(rest.V, Vdqs, rest.F),
               volCor = volumeRatio(rest.V, Vcor, rest.F);
  RecordProperty("bulge_lbs", std::to_string(bulgeLbs));
  RecordProperty("bulge_dqs", std::to_string(bulgeDqs));
  RecordProperty("bulge_cor", std::to_string(bulgeCor));
  RecordProperty("volume_lbs", std::to_string(volLbs));
  RecordProperty("volume_dqs", std::to_string(volDqs));
  RecordProperty("volume_cor", std::to_string(volCor));
  // Measured (radius 0.35): bulge LBS 0.019, DQS 0.090, cor 0.057; volume
  // LBS 0.947, DQS 0.9966, cor 0.9937.
  EXPECT_GT(bulgeDqs, 0.08);
  EXPECT_LT(bulgeCor, 0.65 * bulgeDqs);
  EXPECT_GT(bulgeCor, bulgeLbs);  // LBS collapses the elbow instead
  EXPECT_LT(volLbs, 0.95);
  EXPECT_GT(volCor, volLbs + 0.04);
  EXPECT_LT(volCor, volDqs);
  EXPECT_NEAR(volCor, 1.0, 0.01);
}

// Rigid weights (each vertex one bone): no vertex has a center, and cor is LBS.
TEST(OptimizedCenters, SingleBoneVerticesFollowLbs) {
  RampTube t;
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(t.W.rows(), t.W.cols());
  for (Eigen::Index i = 0; i < W.rows(); ++i) W(i, dominantBone(t.W, i)) = 1.0;
  plugins::OptimizedCentersOfRotation cor;
  cor.bind({t.c().mesh, t.c().skeleton, W, t.tube.handles, t.c().examples});
  EXPECT_EQ(statistic(cor, "vertices with a center"), 0);
  EXPECT_EQ(statistic(cor, "vertices without a center"), t.c().mesh.vertexCount());
  EXPECT_EQ(statistic(cor, "single-bone vertices"), t.c().mesh.vertexCount());
  const SkeletonPose pose = forwardKinematics(t.c().skeleton, bentTube(t.c().skeleton.boneCount(), 50));
  Eigen::MatrixXd V;
  cor.deform(pose, V);
  EXPECT_LT(maxRowDistance(V, denseRigidLbs(t.c().mesh.V, W, pose)), 1e-14);
}

TEST(OptimizedCenters, BadInputIsAClearError) {
  RampTube t;
  plugins::OptimizedCentersOfRotation cor;
  Eigen::MatrixXd V;
  EXPECT_THROW(cor.deform(restPose(t.c().skeleton), V), Error);
  const Eigen::MatrixXd wrongShape = Eigen::MatrixXd::Ones(t.c().mesh.vertexCount(), 1);
  EXPECT_THROW(cor.bind({t.c().mesh, t.c().skeleton, wrongShape, t.tube.handles, t.c().examples}), Error);
  Eigen::MatrixXd nan = t.W;
  nan(3, 0) = std::nan("");
  EXPECT_THROW(cor.bind({t.c().mesh, t.c().skeleton, nan, t.tube.handles, t.c().examples}), Error);
  cor.bind(t.input());
  SkeletonPose pose = restPose(t.c().skeleton);
  pose.bones.pop_back();
  EXPECT_THROW(cor.deform(pose, V), Error);
  EXPECT_THROW(withOptions(0.0, 0.1), Error);
  EXPECT_THROW(withOptions(0.1, std::nan("")), Error);
  bool cancelled = false;
  try {
    cor.bind(t.input(), [](double, std::string_view) { return false; });
  } catch (const Cancelled&) {
    cancelled = true;
  }
  EXPECT_TRUE(cancelled);
}

// The speed requirement: bind on context-aware (18k vertices, harmonic weights)
// under 2 s single-threaded; and the result there is finite.
TEST(OptimizedCenters, BindsContextAwareFast) {
  SKINNING_REQUIRE_DATASET(c, "context-aware");
  const Eigen::MatrixXd W = solverWeights(*c, referenceHandles("context-aware"));
  plugins::OptimizedCentersOfRotation cor;
  cor.bind({c->mesh, c->skeleton, W, referenceHandles("context-aware"), c->examples});
  // CPU time: the wall clock of a shared machine also counts the other jobs.
  const double ms = statistic(cor, "bind cpu ms");
  RecordProperty("bind_cpu_ms", std::to_string(ms));
  RecordProperty("bind_ms", std::to_string(statistic(cor, "bind ms")));
  for (const auto& [k, v] : cor.statistics()) std::printf("  %s: %g\n", k.c_str(), v);
  EXPECT_LT(ms, 2000);
  EXPECT_EQ(statistic(cor, "vertices with a center") + statistic(cor, "single-bone vertices"), c->mesh.vertexCount());
  Eigen::MatrixXd V;
  cor.deform(forwardKinematics(c->skeleton, c->animation->frame(c->animation->frameCount() / 2)), V);
  EXPECT_TRUE(V.allFinite());
}
