#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "cylinder_handle_selector.h"
#include "skinning/geometry/laplacian.h"
#include "skinning/handle_comparison.h"
#include "skinning/synthetic.h"
#include "test_data.h"

using namespace skinning;
using plugins::CylinderHandleSelector;
using plugins::CylinderOptions;

namespace {

// The definition by brute force: inside bone k's cylinder (radius relative to
// the distance from its midpoint to the nearest vertex, trimmed at joint ends),
// nearest claiming bone wins.
Eigen::VectorXi bruteForceCylinder(const Character& c, double radiusFactor, double trim) {
  const Eigen::MatrixXd& V = c.mesh.V;
  const Skeleton& s = c.skeleton;
  Eigen::VectorXi H = Eigen::VectorXi::Constant(V.rows(), -1);
  Eigen::VectorXd best = Eigen::VectorXd::Constant(V.rows(), std::numeric_limits<double>::infinity());
  auto isJoint = [&](int k, const Eigen::RowVector3d& p) {
    for (int j = 0; j < s.boneCount(); ++j)
      if (j != k && ((s.heads().row(j) - p).norm() < 1e-9 || (s.tails().row(j) - p).norm() < 1e-9)) return true;
    return false;
  };
  for (int k = 0; k < s.boneCount(); ++k) {
    const Eigen::RowVector3d a = s.heads().row(k), b = s.tails().row(k), middle = 0.5 * (a + b);
    const double radius = radiusFactor * (V.rowwise() - middle).rowwise().norm().minCoeff();
    const double from = isJoint(k, a) ? trim : 0.0, to = isJoint(k, b) ? 1.0 - trim : 1.0;
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      const double t = (V.row(v) - a).dot(b - a) / (b - a).squaredNorm();
      const double d = (V.row(v) - (a + t * (b - a))).norm();
      if (t >= from && t <= to && d <= radius && d < best(v)) best(v) = d, H(v) = k;
    }
  }
  return H;
}

}  // namespace

TEST(CylinderHandleSelector, TrimsTheTubeAtTheJointsButNotAtTheFreeEnds) {
  const SyntheticCharacter tube = makeTube();  // 4 bones of length 1 along x, radius 0.35
  CylinderHandleSelector selector(CylinderOptions{2.0, 0.2});
  const Eigen::VectorXi H = selector.select(tube.character);
  const Eigen::MatrixXd& V = tube.character.mesh.V;
  int nearJoint = 0, wrongBone = 0;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (H(v) < 0) continue;
    const double x = V(v, 0);
    for (double joint : {1.0, 2.0, 3.0})
      if (std::abs(x - joint) < 0.2 - 1e-9) ++nearJoint;
    if (x < H(v) - 1e-9 || x > H(v) + 1 + 1e-9) ++wrongBone;
  }
  EXPECT_EQ(nearJoint, 0);
  EXPECT_EQ(wrongBone, 0);
  // The free ends keep their vertices: the first ring and the cap centre (x = 0)
  // belong to bone 0, the last ones (x = 4) to bone 3.
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (V(v, 0) == 0.0) {
      EXPECT_EQ(H(v), 0) << "vertex " << v;
    }
    if (V(v, 0) == 4.0) {
      EXPECT_EQ(H(v), 3) << "vertex " << v;
    }
  }
  EXPECT_EQ(selector.trimmedJointEnds(), 6);
  EXPECT_TRUE(selector.report().emptyBones.empty());
  EXPECT_EQ(H, bruteForceCylinder(tube.character, 2.0, 0.2));
}

TEST(CylinderHandleSelector, WithoutTrimmingJointRingsGoToTheLowerBoneOnATie) {
  const SyntheticCharacter tube = makeTube();
  CylinderHandleSelector selector(CylinderOptions{2.0, 0.0, true, 0});
  const Eigen::VectorXi H = selector.select(tube.character);
  for (Eigen::Index v = 0; v < H.size(); ++v)
    if (std::abs(tube.character.mesh.V(v, 0) - 2.0) < 1e-12) {
      EXPECT_EQ(H(v), 1);
    }
  EXPECT_EQ(selector.report().contested, 3 * 24);  // three joint rings
  EXPECT_EQ((H.array() >= 0).count(), H.size());   // the whole tube
}

TEST(CylinderHandleSelector, MatchesTheDefinitionOnTheHand) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  EXPECT_EQ(CylinderHandleSelector(CylinderOptions{2.0, 0.1, true, 0}).select(*hand),
            bruteForceCylinder(*hand, 2.0, 0.1));
  EXPECT_EQ(CylinderHandleSelector(CylinderOptions{3.0, 0.25, true, 0}).select(*hand),
            bruteForceCylinder(*hand, 3.0, 0.25));
}

// In the palm the cylinders of the metacarpal bones touch; with `separation`
// (default 2 rings) no handle vertex of one bone shares an edge with another
// bone's, so harmonic weights blend over a band there instead of jumping.
TEST(CylinderHandleSelector, SeparationLeavesFreeVerticesBetweenBones) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  const auto neighbours = vertexAdjacency(hand->mesh.F, hand->mesh.vertexCount());
  auto contacts = [&](const Eigen::VectorXi& H) {
    int n = 0;
    for (Eigen::Index v = 0; v < H.size(); ++v)
      for (int u : neighbours[v])
        if (H(v) >= 0 && H(u) >= 0 && H(u) != H(v)) ++n;
    return n / 2;
  };
  const Eigen::VectorXi touching = CylinderHandleSelector(CylinderOptions{2.0, 0.1, true, 0}).select(*hand);
  CylinderHandleSelector selector;
  const Eigen::VectorXi apart = selector.select(*hand);
  std::cout << "hand: " << contacts(touching) << " edges between different bones' handles without separation, "
            << contacts(apart) << " with; " << selector.report().separated << " vertices freed\n";
  EXPECT_GT(contacts(touching), 10) << "the palm's cylinders touch";
  EXPECT_EQ(contacts(apart), 0);
  EXPECT_GT(selector.report().separated, 0);
  for (int k = 0; k < hand->skeleton.boneCount(); ++k) EXPECT_GT(selector.report().boneVertices[k], 0) << k;
}

TEST(CylinderHandleSelector, ParametersAndErrors) {
  Registry registry;
  registry.add(CylinderHandleSelector::info());
  const auto& info = registry.handleSelectors.get("cylinder", "handle selector");
  ASSERT_EQ(info.parameters.size(), 4u);
  EXPECT_EQ(info.parameters[0].name, "radius");
  EXPECT_EQ(info.parameters[1].name, "trim");
  EXPECT_EQ(info.parameters[2].name, "fill-empty");
  EXPECT_EQ(info.parameters[3].name, "separation");
  EXPECT_THROW(registry.handleSelectors.create("cylinder", {"trim=0.5"}, "handle selector"), Error);
  EXPECT_THROW(registry.handleSelectors.create("cylinder", {"radius=0.9"}, "handle selector"), Error);
  EXPECT_THROW(CylinderHandleSelector(CylinderOptions{2.0, -0.1}), Error);
  const SyntheticCharacter tube = makeTube();
  const Eigen::VectorXi H =
      registry.handleSelectors.create("cylinder", {"radius=1.5", "trim=0.3", "separation=0"}, "handle selector")
          ->select(tube.character);
  EXPECT_EQ(H, bruteForceCylinder(tube.character, 1.5, 0.3));
}

// Prints the comparison with the reference handles for every dataset present
// (docs/handle_selection.md quotes these tables) and checks the two datasets
// whose reference handles are cylinder-like.
TEST(CylinderHandleSelector, ComparisonWithReferenceHandles) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  for (const std::string& name : test::availableDatasets()) {
    const Character* c = test::dataset(name);
    const auto comparison =
        compareHandles(CylinderHandleSelector().select(*c), test::referenceHandles(name), c->skeleton.boneCount());
    std::cout << "== cylinder vs file: " << name << "\n" << formatHandleComparison(comparison);
    const HandleComparisonSummary summary = summarizeHandleComparison(comparison);
    if (name == "hand") {
      // The default frees 2 rings where bones touch (the reference handles touch there), hence less overlap.
      EXPECT_GT(summary.meanIou, 0.6);
      EXPECT_GT(summary.meanCoverage, 0.7);
      EXPECT_TRUE(summary.emptyBones.empty());
      const HandleComparisonSummary touching = summarizeHandleComparison(
          compareHandles(CylinderHandleSelector(CylinderOptions{2.0, 0.1, true, 0}).select(*c),
                         test::referenceHandles(name), c->skeleton.boneCount()));
      EXPECT_GT(touching.meanIou, 0.7);
      EXPECT_GT(touching.meanCoverage, 0.85);
    }
    if (name == "cylinder") {
      EXPECT_GT(summary.meanIou, 0.8);
    }
  }
}
