// Animation files (pose.dmat, rootpos.dmat, example poses) and time sampling.
#include <gtest/gtest.h>

#include <cmath>

#include "core_test_util.h"
#include "skinning/animation.h"
#include "skinning/error.h"
#include "skinning/io/dmat.h"
#include "test_data.h"

using namespace skinning;
using skinning::test::ScratchFolder;
using skinning::test::throwsError;
using skinning::test::throwsFileError;

namespace {

constexpr double kPi = 3.14159265358979323846;

double angleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return 2.0 * std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized()))));
}

Eigen::Quaterniond aboutZ(double degrees) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * kPi / 180.0, Eigen::Vector3d::UnitZ()));
}

// Two roots and a child: bone 0 (root, head (1, 2, 3)), bone 1 (child of 0), bone 2 (root).
Skeleton threeBones() {
  Eigen::MatrixXd heads(3, 3), tails(3, 3);
  heads << 1, 2, 3, 1, 3, 3, 5, 5, 5;
  tails << 1, 3, 3, 1, 4, 3, 6, 5, 5;
  Eigen::MatrixXi edges(1, 2);
  edges << 0, 1;
  return Skeleton(heads, tails, edges);
}

// K*L x 4 rows [x y z w], frame-major.
Eigen::MatrixXd poseRows(const std::vector<Eigen::Quaterniond>& q) {
  Eigen::MatrixXd Q(static_cast<Eigen::Index>(q.size()), 4);
  for (std::size_t i = 0; i < q.size(); ++i) Q.row(static_cast<Eigen::Index>(i)) = quaternionToXYZW(q[i]).transpose();
  return Q;
}

// An animation of 3 bones over 3 frames: bone b in frame l is rotated by
// 10 * (l + 1) * (b + 1) degrees about z.
std::vector<Eigen::Quaterniond> threeFrames() {
  std::vector<Eigen::Quaterniond> q;
  for (int l = 0; l < 3; ++l)
    for (int b = 0; b < 3; ++b) q.push_back(aboutZ(10.0 * (l + 1) * (b + 1)));
  return q;
}

}  // namespace

TEST(AnimationFile, PoseRowsAreFrameMajor) {
  ScratchFolder dir;
  const auto q = threeFrames();
  io::writeDmat(dir.path() / "pose.dmat", poseRows(q));
  const Animation a = Animation::load(threeBones(), dir.path() / "pose.dmat", {});
  ASSERT_EQ(a.frameCount(), 3);
  ASSERT_EQ(a.boneCount(), 3);
  for (int l = 0; l < 3; ++l)
    for (int b = 0; b < 3; ++b) {
      EXPECT_LT(angleBetween(a.rotation(l, b), aboutZ(10.0 * (l + 1) * (b + 1))), 1e-7) << l << " " << b;
      EXPECT_EQ(a.frame(l).local[b].coeffs(), a.rotation(l, b).coeffs());
    }
  // Without rootpos: no translation.
  for (int l = 0; l < 3; ++l) EXPECT_EQ(a.frame(l).worldTranslation, Eigen::Vector3d::Zero());
}

TEST(AnimationFile, QuaternionColumnsAreXYZW) {
  ScratchFolder dir;
  // One bone, one frame: [x y z w] = [0 0 sin(45) cos(45)] is 90 degrees about z.
  const double s = std::sqrt(0.5);
  io::writeDmat(dir.path() / "pose.dmat", Eigen::MatrixXd((Eigen::MatrixXd(1, 4) << 0, 0, s, s).finished()));
  Eigen::MatrixXd heads = Eigen::MatrixXd::Zero(1, 3), tails(1, 3);
  tails << 1, 0, 0;
  const Animation a = Animation::load(Skeleton(heads, tails, Eigen::MatrixXi()), dir.path() / "pose.dmat", {});
  EXPECT_TRUE((a.rotation(0, 0) * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-15));
}

TEST(AnimationFile, RootposIsRelativeToThePrimaryRootsRestHead) {
  ScratchFolder dir;
  io::writeDmat(dir.path() / "pose.dmat", poseRows(threeFrames()));
  Eigen::MatrixXd rootpos(3, 3);
  rootpos << 1, 2, 3,  // the rest head of bone 0: no translation
      1.5, 2, 3, 0, 0, 0;
  io::writeDmat(dir.path() / "rootpos.dmat", rootpos);
  const Animation a = Animation::load(threeBones(), dir.path() / "pose.dmat", dir.path() / "rootpos.dmat");
  EXPECT_TRUE(a.frame(0).worldTranslation.isZero(0.0));
  EXPECT_EQ(a.frame(1).worldTranslation, Eigen::Vector3d(0.5, 0, 0));
  EXPECT_EQ(a.frame(2).worldTranslation, Eigen::Vector3d(-1, -2, -3));
}

TEST(AnimationFile, AllZeroRootposMeansNoTranslation) {
  ScratchFolder dir;
  io::writeDmat(dir.path() / "pose.dmat", poseRows(threeFrames()));
  io::writeDmat(dir.path() / "rootpos.dmat", Eigen::MatrixXd(Eigen::MatrixXd::Zero(3, 3)));
  const Animation a = Animation::load(threeBones(), dir.path() / "pose.dmat", dir.path() / "rootpos.dmat");
  for (int l = 0; l < 3; ++l) EXPECT_TRUE(a.frame(l).worldTranslation.isZero(0.0)) << l;
}

TEST(AnimationFile, NonUnitQuaternionsAreNormalizedWithOneWarning) {
  ScratchFolder dir;
  auto q = threeFrames();
  Eigen::MatrixXd Q = poseRows(q);
  Q.row(1) *= 0.85;
  Q.row(4) *= 1.2;
  io::writeDmat(dir.path() / "pose.dmat", Q);
  WarningCollector warnings;
  const Animation a = Animation::load(threeBones(), dir.path() / "pose.dmat", {});
  ASSERT_EQ(warnings.warnings().size(), 1u);
  EXPECT_TRUE(warnings.contains("pose.dmat: 2 of 9 quaternions were not unit (norms 0.850000 to 1.200000)"))
      << warnings.warnings()[0];
  for (int l = 0; l < 3; ++l)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(a.rotation(l, b).norm(), 1.0, 1e-15);
  EXPECT_LT(angleBetween(a.rotation(0, 1), q[1]), 1e-7);
}

TEST(AnimationFile, UnitQuaternionsGiveNoWarning) {
  ScratchFolder dir;
  io::writeDmat(dir.path() / "pose.dmat", poseRows(threeFrames()));
  WarningCollector warnings;
  Animation::load(threeBones(), dir.path() / "pose.dmat", {});
  EXPECT_TRUE(warnings.warnings().empty());
}

TEST(AnimationFile, ZeroQuaternionIsAnErrorNamingTheRow) {
  ScratchFolder dir;
  Eigen::MatrixXd Q = poseRows(threeFrames());
  Q.row(7).setZero();
  io::writeDmat(dir.path() / "pose.dmat", Q);
  EXPECT_TRUE(throwsError([&] { Animation::load(threeBones(), dir.path() / "pose.dmat", {}); },
                          "pose.dmat: row 7: zero quaternion is not a rotation"));
}

TEST(AnimationFile, WrongShapesAreErrors) {
  ScratchFolder dir;
  const Skeleton s = threeBones();
  Eigen::MatrixXd Q = poseRows(threeFrames());
  io::writeDmat(dir.path() / "eight.dmat", Eigen::MatrixXd(Q.topRows(8)));
  EXPECT_TRUE(throwsFileError([&] { Animation::load(s, dir.path() / "eight.dmat", {}); }, "eight.dmat", 0,
                              "8 rotations is not a positive multiple of the skeleton's 3 bones"));
  io::writeDmat(dir.path() / "cols.dmat", Eigen::MatrixXd(Q.leftCols(3)));
  EXPECT_TRUE(throwsFileError([&] { Animation::load(s, dir.path() / "cols.dmat", {}); }, "cols.dmat", 0,
                              "expected 4 columns [x y z w], found 3"));
  io::writeDmat(dir.path() / "none.dmat", Eigen::MatrixXd(0, 4));
  EXPECT_TRUE(
      throwsFileError([&] { Animation::load(s, dir.path() / "none.dmat", {}); }, "none.dmat", 0, "0 rotations"));

  io::writeDmat(dir.path() / "pose.dmat", Q);
  io::writeDmat(dir.path() / "rootpos.dmat", Eigen::MatrixXd(Eigen::MatrixXd::Ones(2, 3)));
  EXPECT_TRUE(throwsFileError([&] { Animation::load(s, dir.path() / "pose.dmat", dir.path() / "rootpos.dmat"); },
                              "rootpos.dmat", 0, "expected a 3 x 3 matrix (rows x columns), found 2 x 3"));
  EXPECT_TRUE(throwsFileError([&] { Animation::load(s, dir.path() / "pose.dmat", dir.path() / "absent.dmat"); },
                              "absent.dmat", 0, "cannot open"));
}

TEST(AnimationFile, NonFiniteValuesAreRejectedByTheReaderWithTheirLine) {
  ScratchFolder dir;
  const auto p = dir.write("pose.dmat", "4 1\n0\n0\ninf\n1\n");
  Eigen::MatrixXd heads = Eigen::MatrixXd::Zero(1, 3), tails = Eigen::MatrixXd::Ones(1, 3);
  EXPECT_TRUE(throwsFileError([&] { Animation::load(Skeleton(heads, tails, Eigen::MatrixXi()), p, {}); }, "pose.dmat",
                              4, "NaN or infinite"));
}

TEST(AnimationFile, SingleExamplePose) {
  ScratchFolder dir;
  const auto q = threeFrames();
  io::writeDmat(dir.path() / "eg0.dmat", poseRows({q[0], q[1], q[2]}));
  const PoseParameters p = loadPose(threeBones(), dir.path() / "eg0.dmat");
  ASSERT_EQ(p.local.size(), 3u);
  for (int b = 0; b < 3; ++b) EXPECT_LT(angleBetween(p.local[b], q[b]), 1e-7);
  EXPECT_TRUE(p.worldTranslation.isZero(0.0));
  // A pose must have exactly K rows.
  io::writeDmat(dir.path() / "eg1.dmat", poseRows(q));
  EXPECT_TRUE(throwsFileError([&] { loadPose(threeBones(), dir.path() / "eg1.dmat"); }, "eg1.dmat", 0,
                              "expected a 3 x 4 matrix (rows x columns), found 9 x 4"));
}

TEST(AnimationFile, SphereDatasetQuaternionsAreNormalizedWithAWarning) {
  SKINNING_REQUIRE_DATASET(sphere, "sphere");
  const auto dir = skinning::test::sharedDataDir() / "sphere";
  const Eigen::MatrixXd Q = io::readDmat(dir / "pose.dmat");
  double shortest = 1.0;
  for (Eigen::Index r = 0; r < Q.rows(); ++r) shortest = std::min(shortest, Q.row(r).norm());
  EXPECT_LT(shortest, 0.9);  // the dataset's quaternions are as short as ~0.85
  WarningCollector warnings;
  const Animation a = Animation::load(sphere->skeleton, dir / "pose.dmat", dir / "rootpos.dmat");
  EXPECT_TRUE(warnings.contains("quaternions were not unit")) << ::testing::PrintToString(warnings.warnings());
  for (int l = 0; l < a.frameCount(); ++l) EXPECT_NEAR(a.rotation(l, 0).norm(), 1.0, 1e-14);
}

// ---- sampling ------------------------------------------------------------------

class AnimationSampling : public ::testing::Test {
 protected:
  AnimationSampling() : animation(3, threeFrames(), translations()) {}
  static Eigen::MatrixXd translations() {
    Eigen::MatrixXd T(3, 3);
    T << 0, 0, 0, 1, 2, 3, 3, 2, 1;
    return T;
  }
  static void expectSamePose(const PoseParameters& a, const PoseParameters& b, double tol = 1e-9) {
    ASSERT_EQ(a.local.size(), b.local.size());
    for (std::size_t k = 0; k < a.local.size(); ++k) EXPECT_LT(angleBetween(a.local[k], b.local[k]), tol) << k;
    EXPECT_TRUE(a.worldTranslation.isApprox(b.worldTranslation, tol) ||
                (a.worldTranslation - b.worldTranslation).norm() < tol);
  }
  Animation animation;
};

TEST_F(AnimationSampling, EndpointsAreTheFirstAndLastFrames) {
  const double D = 4.0;
  expectSamePose(animation.sample(0.0, D), animation.frame(0));
  expectSamePose(animation.sample(D, D), animation.frame(2));
  // Reference frame l sits at l * D / (L - 1).
  expectSamePose(animation.sample(D / 2, D), animation.frame(1));
}

TEST_F(AnimationSampling, MidpointsAreSlerpMidpoints) {
  const double D = 4.0;
  const PoseParameters mid = animation.sample(D / 4, D);  // halfway between frames 0 and 1
  for (int b = 0; b < 3; ++b) {
    // Frame 0: 10(b+1) degrees, frame 1: 20(b+1): midpoint 15(b+1) degrees about z.
    EXPECT_LT(angleBetween(mid.local[b], aboutZ(15.0 * (b + 1))), 1e-9) << b;
    EXPECT_LT(angleBetween(mid.local[b], slerpShortest(animation.rotation(0, b), animation.rotation(1, b), 0.5)),
              1e-12);
  }
  EXPECT_TRUE(mid.worldTranslation.isApprox(Eigen::Vector3d(0.5, 1, 1.5), 1e-15));
  // Three quarters of the way from frame 1 to frame 2.
  const PoseParameters q = animation.sample(D / 2 + 0.75 * D / 2, D);
  for (int b = 0; b < 3; ++b) EXPECT_LT(angleBetween(q.local[b], aboutZ((20.0 + 0.75 * 10.0) * (b + 1))), 1e-9);
  EXPECT_TRUE(q.worldTranslation.isApprox(Eigen::Vector3d(2.5, 2, 1.5), 1e-15));
}

TEST_F(AnimationSampling, SlerpFollowsTheShortArcWhenFramesAreOnOppositeHemispheres) {
  // Frame 1 stored as -q: the same rotation, so the sample must not swing through 360 - angle.
  std::vector<Eigen::Quaterniond> q = {aboutZ(0), Eigen::Quaterniond(-aboutZ(100).coeffs())};
  const Animation a(1, q, Eigen::MatrixXd());
  EXPECT_LT(angleBetween(a.sample(0.5, 1.0).local[0], aboutZ(50)), 1e-12);
}

TEST_F(AnimationSampling, TimesOutsideTheDurationAreClampedOrWrapped) {
  const double D = 4.0;
  expectSamePose(animation.sample(-3.0, D), animation.frame(0));
  expectSamePose(animation.sample(100.0, D), animation.frame(2));
  // Looping: t and t + k * D are the same instant; negative times wrap from the end.
  expectSamePose(animation.sample(1.0 + 2 * D, D, true), animation.sample(1.0, D));
  expectSamePose(animation.sample(-1.0, D, true), animation.sample(D - 1.0, D));
  expectSamePose(animation.sample(D, D, true), animation.frame(0));
  EXPECT_TRUE(throwsError([&] { animation.sample(std::nan(""), D); }, "not finite"));
}

TEST_F(AnimationSampling, DurationForFrameRate) {
  EXPECT_DOUBLE_EQ(animation.durationForFrameRate(2.0), 1.0);  // (3 - 1) / 2
  EXPECT_DOUBLE_EQ(animation.durationForFrameRate(0.5), 4.0);
  // At rate r, reference frame l is shown at l / r.
  const double D = animation.durationForFrameRate(0.5);
  expectSamePose(animation.sample(1.0 / 0.5, D), animation.frame(1));
  EXPECT_TRUE(throwsError([&] { animation.durationForFrameRate(0.0); }, "must be positive"));
  EXPECT_TRUE(throwsError([&] { animation.durationForFrameRate(-1.0); }, "must be positive"));
}

TEST(AnimationSamplingSingleFrame, IsConstantInTime) {
  const Animation a(2, {aboutZ(30), aboutZ(60)}, Eigen::MatrixXd());
  EXPECT_EQ(a.frameCount(), 1);
  for (double t : {0.0, 0.7, 5.0}) {
    const PoseParameters p = a.sample(t, 1.0);
    EXPECT_LT(angleBetween(p.local[0], aboutZ(30)), 1e-12);
    EXPECT_LT(angleBetween(p.local[1], aboutZ(60)), 1e-12);
  }
  EXPECT_DOUBLE_EQ(a.durationForFrameRate(24.0), 0.0);
}

TEST(AnimationConstruction, InvalidInputsAreErrors) {
  EXPECT_TRUE(throwsError([] { Animation(0, {}, Eigen::MatrixXd()); }, "no bones"));
  EXPECT_TRUE(throwsError(
      [] {
        Animation(2, {aboutZ(1), aboutZ(2), aboutZ(3)}, Eigen::MatrixXd());
      },
      "3 rotations is not a positive multiple of 2 bones"));
  EXPECT_TRUE(throwsError(
      [] {
        Animation(1, {aboutZ(1), aboutZ(2)}, Eigen::MatrixXd::Zero(3, 3));
      },
      "expected 2 x 3 world translations"));
}

TEST(PoseParameters, RestIsIdentityWithoutTranslation) {
  const PoseParameters p = PoseParameters::rest(4);
  ASSERT_EQ(p.local.size(), 4u);
  for (const auto& q : p.local) EXPECT_EQ(q.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_TRUE(p.worldTranslation.isZero(0.0));
}
