#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "deformer_fixtures.h"
#include "scratch_folder.h"
#include "skinning/io/dmat.h"
#include "skinning/metrics.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/synthetic.h"
#include "weight_blended_skinning.h"

using namespace skinning;
using namespace skinning::test;

namespace {

// The installed plugins (SDK), loaded at run time as the tools load them.
PluginManager& installed() {
  static PluginManager* manager = [] {
    auto* m = new PluginManager;  // never destroyed: plugin objects may outlive main's statics
    m->loadDefaultPaths();
    if (!m->registry().deformers.find("lbs"))
      m->loadDirectory(PluginManager::coreLibraryDirectory() / "skinning/plugins");
    return m;
  }();
  return *manager;
}

Eigen::MatrixXd runInstalled(const std::string& name, const RampTube& t, const SkeletonPose& pose) {
  auto d = installed().registry().deformers.create(name, {}, "deformer");
  d->bind(t.input());
  Eigen::MatrixXd V;
  d->deform(pose, V);
  return V;
}

SkeletonPose twistedAndBent(const RampTube& t) {
  PoseParameters p = bentTube(t.c().skeleton.boneCount(), 40);
  p.local[1] = Eigen::Quaterniond(Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitX())) * p.local[1];
  p.local[0] = Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d(0, 1, 1).normalized()));
  p.worldTranslation << 0.4, -0.2, 1.0;
  return forwardKinematics(t.c().skeleton, p);
}

plugins::WeightBlendedSkinning withBlend(double b) {
  plugins::WeightBlendedOptions o;
  o.blend = b;
  return plugins::WeightBlendedSkinning(o);
}

}  // namespace

TEST(WeightBlendedSkinning, ZeroIsLbsAndOneIsDqs) {
  RampTube t;
  const SkeletonPose pose = twistedAndBent(t);
  const Eigen::MatrixXd lbs = denseAffineLbs(t.c().mesh.V, t.W, pose), dqs = denseDqs(t.c().mesh.V, t.W, pose);
  ASSERT_GT(maxRowDistance(lbs, dqs), 0.1);  // the pose separates them
  Eigen::MatrixXd V0, V1, Vhalf;
  auto b0 = withBlend(0.0), b1 = withBlend(1.0), bh = withBlend(0.5);
  b0.bind(t.input());
  b1.bind(t.input());
  bh.bind(t.input());
  b0.deform(pose, V0);
  b1.deform(pose, V1);
  bh.deform(pose, Vhalf);
  EXPECT_LT(maxRowDistance(V0, lbs), 1e-13);
  EXPECT_LT(maxRowDistance(V1, dqs), 1e-13);
  EXPECT_LT(maxRowDistance(Vhalf, 0.5 * (lbs + dqs)), 1e-13);
  // Against the installed plugins: b = 0 is lbs bit for bit (the same core kernel);
  // b = 1 is dqs up to the order of its sums.
  ASSERT_TRUE(installed().registry().deformers.find("lbs") && installed().registry().deformers.find("dqs"))
      << "the SDK's lbs and dqs plugins were not found";
  EXPECT_EQ(maxRowDistance(V0, runInstalled("lbs", t, pose)), 0.0);
  EXPECT_LT(maxRowDistance(V1, runInstalled("dqs", t, pose)), 1e-14);
}

TEST(WeightBlendedSkinning, AMapBlendsPerVertex) {
  RampTube t;
  const Eigen::Index n = t.c().mesh.vertexCount();
  Eigen::MatrixXd map(n, 1);
  for (Eigen::Index i = 0; i < n; ++i) map(i, 0) = std::clamp(t.c().mesh.V(i, 0) / 4.0, 0.0, 1.0);  // 0 .. 1 along x
  map(0, 0) = 0.0;
  map(1, 0) = 1.0;
  const ScratchFolder dir("blend");
  const auto file = dir / "ramp.dmat";
  io::writeDmat(file, map);
  plugins::WeightBlendedOptions o;
  o.blendMap = file.string();
  o.blend = 0.9;  // ignored: the map wins
  plugins::WeightBlendedSkinning blend(o);
  blend.bind(t.input());
  std::filesystem::remove(file);
  const SkeletonPose pose = twistedAndBent(t);
  Eigen::MatrixXd V;
  blend.deform(pose, V);
  const Eigen::MatrixXd lbs = denseAffineLbs(t.c().mesh.V, t.W, pose), dqs = denseDqs(t.c().mesh.V, t.W, pose);
  Eigen::MatrixXd expected(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) expected.row(i) = (1 - map(i, 0)) * lbs.row(i) + map(i, 0) * dqs.row(i);
  EXPECT_LT(maxRowDistance(V, expected), 1e-13);
  EXPECT_LT((V.row(0) - lbs.row(0)).norm(), 1e-13);
  EXPECT_LT((V.row(1) - dqs.row(1)).norm(), 1e-13);
  EXPECT_EQ(blend.blendWeights(), map.col(0));
  EXPECT_NEAR(findStatistic(blend.statistics(), "mean blend").value(), map.mean(), 1e-15);
}

// The reason to blend: on a twisted tube the volume moves from LBS's to DQS's
// with b (measured at 180 degrees: b = 0 (LBS) 0.8333, b = 0.5 0.8806, b = 1 (DQS)
// 0.9830: blending positions is not blending volumes).
TEST(WeightBlendedSkinning, VolumeOfATwistedTubeFollowsTheBlend) {
  TubeOptions o;
  o.bones = 2;
  RampTube t(o, 0.5);
  PoseParameters p = PoseParameters::rest(2);
  p.local[1] = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  const SkeletonPose pose = forwardKinematics(t.c().skeleton, p);
  double previous = 0;
  for (const double b : {0.0, 0.5, 1.0}) {
    auto blend = withBlend(b);
    blend.bind(t.input());
    Eigen::MatrixXd V;
    blend.deform(pose, V);
    const double ratio = volumeRatio(t.c().mesh.V, V, t.c().mesh.F);
    EXPECT_GT(ratio, previous + 0.04) << b;
    previous = ratio;
    if (b == 0.0) {
      EXPECT_NEAR(ratio, 0.8333, 1e-3);
    }
    if (b == 1.0) {
      EXPECT_NEAR(ratio, 0.9830, 1e-3);
    }
  }
}

TEST(WeightBlendedSkinning, BadMapsAreErrorsNamingTheFile) {
  RampTube t;
  const ScratchFolder dir("blend");
  const Eigen::Index n = t.c().mesh.vertexCount();
  auto expectError = [&](const std::filesystem::path& file, const std::string& fragment) {
    plugins::WeightBlendedOptions o;
    o.blendMap = file.string();
    plugins::WeightBlendedSkinning blend(o);
    try {
      blend.bind(t.input());
      ADD_FAILURE() << file << ": no error";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file.string()), std::string::npos) << what;
      EXPECT_NE(what.find("blend"), std::string::npos) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  };
  expectError(dir / "missing.dmat", "");
  const auto wrongSize = dir / "wrong_size.dmat";
  io::writeDmat(wrongSize, Eigen::MatrixXd(Eigen::MatrixXd::Constant(n - 1, 1, 0.5)));
  expectError(wrongSize, "expected #V x 1");
  io::writeDmat(wrongSize, Eigen::MatrixXd(Eigen::MatrixXd::Constant(n, 2, 0.5)));
  expectError(wrongSize, "expected #V x 1");
  const auto outside = dir / "outside.dmat";
  Eigen::MatrixXd m = Eigen::MatrixXd::Constant(n, 1, 0.5);
  m(7, 0) = 1.5;
  io::writeDmat(outside, m);
  expectError(outside, "vertex 7");
  m(7, 0) = -0.01;
  io::writeDmat(outside, m);
  expectError(outside, "outside [0, 1]");
  const auto nan = dir / "nan.dmat";
  m(7, 0) = std::nan("");
  io::writeDmatBinary(nan, m);  // written as is; the reader refuses it
  expectError(nan, "");
  {
    std::ofstream text(nan);
    text << "1 " << n << "\n";
    for (Eigen::Index i = 0; i < n; ++i) text << (i == 3 ? "nan" : "0.5") << "\n";
  }
  expectError(nan, "");
}

TEST(WeightBlendedSkinning, BadInputIsAClearError) {
  RampTube t;
  plugins::WeightBlendedSkinning blend;
  Eigen::MatrixXd V;
  EXPECT_THROW(blend.deform(restPose(t.c().skeleton), V), Error);
  const Eigen::MatrixXd wrongShape = Eigen::MatrixXd::Ones(t.c().mesh.vertexCount(), 1);
  EXPECT_THROW(blend.bind({t.c().mesh, t.c().skeleton, wrongShape, t.tube.handles, t.c().examples}), Error);
  blend.bind(t.input());
  SkeletonPose pose = restPose(t.c().skeleton);
  pose.bones.pop_back();
  EXPECT_THROW(blend.deform(pose, V), Error);
  EXPECT_THROW(withBlend(1.5), Error);
  EXPECT_THROW(withBlend(std::nan("")), Error);
}

TEST(WeightBlendedSkinning, DeclaresItsParameters) {
  const DeformerInfo info = plugins::WeightBlendedSkinning::info();
  EXPECT_EQ(info.name, "blend");
  ParameterSet p = info.defaults();
  EXPECT_EQ(p.number("blend"), 0.5);
  EXPECT_EQ(p.text("blend-map"), "");
  EXPECT_THROW(p.assign("blend=2"), Error);
}
