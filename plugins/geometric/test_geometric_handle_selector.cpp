#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>
#include <set>

#include "geometric_handle_selector.h"
#include "skinning/handle_comparison.h"
#include "skinning/synthetic.h"
#include "test_data.h"

using namespace skinning;
using plugins::GeometricHandleSelector;
using plugins::GeometricOptions;

namespace {

double segmentDistance(const Eigen::RowVector3d& p, const Eigen::RowVector3d& a, const Eigen::RowVector3d& b) {
  const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (p - (a + t * (b - a))).norm();
}

// The definition, by brute force over all vertex-bone pairs.
Eigen::VectorXi bruteForceGeometric(const Character& c, double factor) {
  const Eigen::MatrixXd& V = c.mesh.V;
  const int K = c.skeleton.boneCount();
  Eigen::MatrixXd D(V.rows(), K);
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    for (int k = 0; k < K; ++k)
      D(v, k) = segmentDistance(V.row(v), c.skeleton.heads().row(k), c.skeleton.tails().row(k));
  const Eigen::RowVectorXd nearest = D.colwise().minCoeff();
  Eigen::VectorXi H = Eigen::VectorXi::Constant(V.rows(), -1);
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < K; ++k)
      if (D(v, k) <= factor * nearest(k) * (1 + 1e-9) && D(v, k) < best) best = D(v, k), H(v) = k;
  }
  return H;
}

// The tube with its end bones shortened so that the caps are farther from them than the wall.
Character insetTube(int bones) {
  TubeOptions options;
  options.bones = bones;
  Character c = makeTube(options).character;
  Eigen::MatrixXd heads = c.skeleton.heads(), tails = c.skeleton.tails();
  heads(0, 0) = 0.5;
  tails(bones - 1, 0) = options.length - 0.5;
  c.skeleton = Skeleton(heads, tails, c.skeleton.edges());
  return c;
}

}  // namespace

TEST(GeometricHandleSelector, MatchesTheDefinitionOnTheTube) {
  const Character tube = insetTube(4);
  GeometricHandleSelector selector;
  const Eigen::VectorXi H = selector.select(tube);
  EXPECT_EQ(H, bruteForceGeometric(tube, 1.5));
  // Every bone gets a handle: the rings around it (radius 0.35, nearest vertex
  // 0.35 away, so the capsule of radius 0.525 holds the tube's wall along the bone).
  const std::vector<int> counts = handleCounts(H, 4);
  for (int k = 0; k < 4; ++k) EXPECT_GT(counts[k], 24) << "bone " << k;
  EXPECT_TRUE(selector.report().emptyBones.empty());
  EXPECT_EQ(selector.report().boneVertices, counts);
  EXPECT_EQ(selector.report().handleVertices, (H.array() >= 0).count());
  EXPECT_GT(selector.report().contested, 0);  // rings at the joints
  // The same numbers, named, for hosts.
  const Statistics statistics = selector.statistics();
  const auto named = std::find_if(statistics.begin(), statistics.end(),
                                  [](const auto& entry) { return entry.first == "bone 2 vertices"; });
  ASSERT_NE(named, statistics.end());
  EXPECT_EQ(named->second, counts[2]);
}

TEST(GeometricHandleSelector, MatchesTheDefinitionOnTheHand) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  for (double factor : {1.0, 1.5, 3.0}) {
    const Eigen::VectorXi H = GeometricHandleSelector(GeometricOptions{factor}).select(*hand);
    EXPECT_EQ(H, bruteForceGeometric(*hand, factor)) << "factor " << factor;
  }
}

TEST(GeometricHandleSelector, LargerFactorSelectsMore) {
  const Character tube = insetTube(3);
  const auto count = [&](double factor) {
    return (GeometricHandleSelector(GeometricOptions{factor}).select(tube).array() >= 0).count();
  };
  EXPECT_LT(count(1.0), count(1.5));
  EXPECT_LT(count(1.5), count(3.0));
}

TEST(GeometricHandleSelector, BoneThatGetsNoVertexIsReported) {
  // Two bones on the same segment: every vertex ties and goes to bone 0.
  const Character tube = insetTube(1);
  Character twin = tube;
  Eigen::MatrixXd heads(2, 3), tails(2, 3);
  heads << tube.skeleton.heads(), tube.skeleton.heads();
  tails << tube.skeleton.tails(), tube.skeleton.tails();
  twin.skeleton = Skeleton(heads, tails, Eigen::MatrixXi(0, 2));
  {
    WarningCollector warnings;
    GeometricHandleSelector selector(GeometricOptions{1.5, /*fillEmpty=*/false});
    const Eigen::VectorXi H = selector.select(twin);
    EXPECT_GT((H.array() == 0).count(), 0);
    EXPECT_EQ((H.array() == 1).count(), 0);
    EXPECT_TRUE(warnings.contains("geometric handles: 1 of 2 bones got no vertex: 1"));
    EXPECT_EQ(selector.report().emptyBones, std::vector<int>{1});
    EXPECT_TRUE(selector.report().filledBones.empty());
  }
  // By default the crowded-out bone takes the nearest vertices nobody claimed
  // (the twin's capsule ends at the wall, so: the next ring of the wall).
  WarningCollector warnings;
  GeometricHandleSelector selector;
  const Eigen::VectorXi H = selector.select(twin);
  const Eigen::VectorXi capsuleOnly = GeometricHandleSelector(GeometricOptions{1.5, false}).select(twin);
  EXPECT_GT((H.array() == 1).count(), 0);
  for (Eigen::Index v = 0; v < H.size(); ++v) {
    if (capsuleOnly(v) >= 0) {
      EXPECT_EQ(H(v), capsuleOnly(v)) << "filling took a handle vertex " << v;
    }
  }
  EXPECT_TRUE(warnings.contains("1 of 2 bones got no vertex by their own rule and took the nearest free vertices"));
  EXPECT_TRUE(selector.report().emptyBones.empty());
  EXPECT_EQ(selector.report().filledBones, std::vector<int>{1});
}

TEST(GeometricHandleSelector, ParametersAndErrors) {
  Registry registry;
  registry.add(GeometricHandleSelector::info());
  const auto& info = registry.handleSelectors.get("geometric", "handle selector");
  ASSERT_EQ(info.parameters.size(), 2u);
  EXPECT_EQ(info.parameters[0].name, "factor");
  EXPECT_EQ(info.parameters[1].name, "fill-empty");
  EXPECT_EQ(std::get<double>(info.parameters[0].defaultValue), 1.5);
  EXPECT_THROW(registry.handleSelectors.create("geometric", {"factor=0.5"}, "handle selector"), Error);
  const Character tube = insetTube(2);
  const Eigen::VectorXi wide =
      registry.handleSelectors.create("geometric", {"factor=3"}, "handle selector")->select(tube);
  EXPECT_EQ(wide, bruteForceGeometric(tube, 3.0));
  Character empty = tube;
  empty.mesh = Mesh{};
  EXPECT_THROW(GeometricHandleSelector().select(empty), Error);
}

// Prints the comparison with the reference handles for every dataset present
// (docs/handle_selection.md quotes these tables) and checks the hand, where the
// method does reasonably: the handles are thin capsules along the bones, so
// they cover part of the (much thicker) reference handles.
TEST(GeometricHandleSelector, ComparisonWithReferenceHandles) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  for (const std::string& name : test::availableDatasets()) {
    const Character* c = test::dataset(name);
    const auto comparison =
        compareHandles(GeometricHandleSelector().select(*c), test::referenceHandles(name), c->skeleton.boneCount());
    std::cout << "== geometric vs file: " << name << "\n" << formatHandleComparison(comparison);
    if (name == "hand") {
      const HandleComparisonSummary summary = summarizeHandleComparison(comparison);
      EXPECT_GT(summary.meanCoverage, 0.4);
      EXPECT_GT(summary.meanIou, 0.3);
      EXPECT_TRUE(summary.emptyBones.empty());
    }
  }
}
