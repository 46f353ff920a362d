// biharmonic: the k-harmonic weights against their analytic 1D answers on a
// strip, order 1 against the harmonic plugin, the overshoot it is known for
// (and that BBW removes) measured, the contract on the datasets.
#include <gtest/gtest.h>

#include <cstdio>

#include "biharmonic_weight_solver.h"
#include "skinning/geometry/polyharmonic.h"
#include "skinning/synthetic.h"
#include "test_data.h"
#include "weight_fixtures.h"

using namespace skinning;
using plugins::BiharmonicOptions;
using plugins::BiharmonicWeightSolver;

namespace {

void expectContract(const Eigen::MatrixXd& W, const Eigen::VectorXi& handles, int K) {
  ASSERT_EQ(W.rows(), handles.size());
  ASSERT_EQ(W.cols(), K);
  ASSERT_TRUE(W.allFinite());
  EXPECT_GE(W.minCoeff(), 0.0);
  EXPECT_LE(W.maxCoeff(), 1.0);
  EXPECT_LT((W.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
  for (Eigen::Index v = 0; v < handles.size(); ++v)
    if (handles(v) >= 0) {
      ASSERT_EQ(W(v, handles(v)), 1.0) << "vertex " << v;
    }
}

Eigen::MatrixXd solve(const Character& c, const Eigen::VectorXi& H, int order, BiharmonicWeightSolver* out = nullptr) {
  BiharmonicOptions o;
  o.order = order;
  BiharmonicWeightSolver solver(o);
  Eigen::MatrixXd W = solver.solve(c, H);
  if (out) *out = solver;
  return W;
}

}  // namespace

// On the strip the weights depend on x only and follow 1 - t, the cubic and the
// quintic smoothstep for k = 1, 2, 3 (weight_fixtures.h), to the grid's accuracy.
TEST(BiharmonicWeightSolver, StripWeightsFollowTheAnalyticPolynomials) {
  const test::Strip strip = test::makeStrip(50);
  const auto& V = strip.character.mesh.V;
  for (int order = 1; order <= 3; ++order) {
    SCOPED_TRACE("order " + std::to_string(order));
    const Eigen::MatrixXd W = solve(strip.character, strip.handles, order);
    expectContract(W, strip.handles, 2);
    double worst = 0, acrossRows = 0;
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      const double x = V(v, 0);
      if (x <= 0 || x >= 1) continue;
      worst = std::max(worst, std::abs(W(v, 0) - test::stripWeight(order, x)));
      acrossRows = std::max(acrossRows, std::abs(W(v, 0) - W(v % 71, 0)));  // 71 vertices per row
    }
    std::printf("order %d: max deviation from the analytic weight %.3g\n", order, worst);
    EXPECT_LT(worst, order == 1 ? 1e-9 : 0.02) << "max deviation from the analytic weight";
    EXPECT_LT(acrossRows, 1e-7) << "the weight depends on x only";
  }
}

// Order 1 is the harmonic solver's problem: the same weights as the harmonic
// plugin (loaded at run time) on the hand.
TEST(BiharmonicWeightSolver, OrderOneEqualsHarmonicWeights) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  const auto& H = test::referenceHandles("hand");
  const Eigen::MatrixXd W = solve(*hand, H, 1);
  const Eigen::MatrixXd harmonic = test::solverWeights(*hand, H, "harmonic");
  EXPECT_LT((W - harmonic).cwiseAbs().maxCoeff(), 1e-9);
}

// Biharmonic weights overshoot: on the hand they leave [0, 1] before clamping
// (negative lobes away from the handles), which the report states; the
// returned weights keep the contract.
TEST(BiharmonicWeightSolver, OvershootIsMeasuredAndClamped) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  const auto& H = test::referenceHandles("hand");
  BiharmonicWeightSolver solver;
  const Eigen::MatrixXd W = solver.solve(*hand, H);
  expectContract(W, H, hand->skeleton.boneCount());
  EXPECT_GT(solver.report().largestViolation, 1e-3) << "unbounded biharmonic weights leave [0, 1] on the hand";
  EXPECT_GT(solver.report().negativeShare, 0.01);
  EXPECT_LT(solver.report().unityErrorBeforeClamping, 1e-8) << "Q 1 = 0: the solution sums to 1 before clamping";
  EXPECT_EQ(*findStatistic(solver.statistics(), "order"), 2.0);
}

// Q is symmetric positive semi-definite with constants in its kernel.
TEST(BiharmonicWeightSolver, PolyharmonicMatrixIsSymmetricWithConstantsInTheKernel) {
  const SyntheticCharacter tube = makeTube();
  for (int order = 1; order <= 3; ++order) {
    const Eigen::SparseMatrix<double> Q = polyharmonicMatrix(tube.character.mesh.V, tube.character.mesh.F, order);
    const Eigen::SparseMatrix<double> Qt = Q.transpose();
    EXPECT_LT((Q - Qt).norm(), 1e-12 * Q.norm());
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(Q.rows());
    EXPECT_LT((Q * ones).cwiseAbs().maxCoeff(), 1e-9 * Q.norm());
    const Eigen::VectorXd x = tube.character.mesh.V.col(0);
    EXPECT_GT(x.dot(Q * x), 0.0) << "positive on a non-constant function";
  }
  EXPECT_THROW(polyharmonicMatrix(tube.character.mesh.V, tube.character.mesh.F, 4), Error);
}

TEST(BiharmonicWeightSolver, DatasetsKeepTheContract) {
  for (const std::string name : {"cylinder", "doozy"}) {
    SCOPED_TRACE(name);
    const Character* c = test::dataset(name);
    if (!c) GTEST_SKIP() << "dataset " << name << " not found";
    const auto& H = test::referenceHandles(name);
    expectContract(solve(*c, H, 2), H, c->skeleton.boneCount());
  }
}

TEST(BiharmonicWeightSolver, BadInputIsAClearError) {
  const SyntheticCharacter tube = makeTube();
  EXPECT_THROW(solve(tube.character, Eigen::VectorXi::Constant(3, 0), 2), Error);
  EXPECT_THROW(solve(tube.character, Eigen::VectorXi::Constant(tube.handles.size(), -1), 2), Error);
  EXPECT_THROW(BiharmonicWeightSolver(BiharmonicOptions{4, 0, {}}), Error);
  bool cancelled = false;
  try {
    BiharmonicWeightSolver().solve(tube.character, tube.handles, [](double, std::string_view) { return false; });
  } catch (const Cancelled&) {
    cancelled = true;
  }
  EXPECT_TRUE(cancelled);
}

// ---- domain=volume ------------------------------------------------------------------------

namespace {

Eigen::MatrixXd solveInVolume(const test::CappedCylinder& cylinder, int order, BiharmonicWeightSolver* out = nullptr) {
  BiharmonicOptions o;
  o.order = order;
  o.domain.volume = true;
  o.domain.tetSize = 0.05;
  BiharmonicWeightSolver solver(o);
  Eigen::MatrixXd W = solver.solve(cylinder.character, cylinder.handles);
  if (out) *out = solver;
  return W;
}

}  // namespace

// k = 1 in the volume is the harmonic plugin's volume solve (the same
// tetrahedral mesh: TetGen is deterministic).
TEST(BiharmonicWeightSolver, VolumeOrderOneEqualsVolumeHarmonicWeights) {
  const test::CappedCylinder cylinder = test::makeCappedCylinder(8, 12);
  const Eigen::MatrixXd W1 = solveInVolume(cylinder, 1);
  const Eigen::MatrixXd H =
      test::solverWeights(cylinder.character, cylinder.handles, "harmonic", {"domain=volume", "tet-size=0.05"});
  ASSERT_EQ(W1.rows(), H.rows());
  EXPECT_LT((W1 - H).cwiseAbs().maxCoeff(), 1e-9);
}

// k = 1, 2, 3 in the volume: rows sum to 1 before clamping (Q 1 = 0), the
// contract after it, and the symmetric answer 1/2 on the middle ring.
TEST(BiharmonicWeightSolver, VolumeOrdersKeepThePartitionOfUnity) {
  const test::CappedCylinder cylinder = test::makeCappedCylinder(8, 12);
  const auto& V = cylinder.character.mesh.V;
  for (int order = 1; order <= 3; ++order) {
    SCOPED_TRACE("order " + std::to_string(order));
    BiharmonicWeightSolver solver;
    const Eigen::MatrixXd W = solveInVolume(cylinder, order, &solver);
    test::expectValidWeights(W, cylinder.handles, 2);
    EXPECT_LT(test::statistic(solver.statistics(), "partition of unity error before clamping"), 1e-9);
    EXPECT_GT(test::statistic(solver.statistics(), "tetrahedra"), 100);
    for (Eigen::Index v = 0; v < V.rows(); ++v)
      if (std::abs(V(v, 0) - 2.0) < 1e-9) {
        EXPECT_NEAR(W(v, 0), 0.5, 0.02) << v;
      }
  }
}
