// bbw: the weights are the quadratic program's minimizer — checked here by the
// KKT conditions computed independently from the energy matrix — with bounds,
// partition of unity and handles exact on the hand; the analytic strip; the
// energy against the clamped unconstrained weights; robustness.
#include <gtest/gtest.h>

#include <cstdio>

#include "bounded_biharmonic_weights.h"
#include "skinning/geometry/polyharmonic.h"
#include "skinning/synthetic.h"
#include "test_data.h"
#include "weight_fixtures.h"

using namespace skinning;
using plugins::BoundedBiharmonicOptions;
using plugins::BoundedBiharmonicWeights;

namespace {

struct Kkt {
  double stationarity = 0;  // max over free vertices of the spread of the gradient over their non-zero bones
  double dualFeasibility =
      0;  // max over zero pairs of (gradient of a non-zero bone - gradient of the zero bone), > 0 is bad
};

// The KKT conditions of min sum_j 1/2 w_j^T Q w_j s.t. handles, w >= 0, sum_j w_j = 1,
// at W (#V x K), from Q computed here, relative to the gradient's scale.
Kkt kktOf(const Character& c, const Eigen::VectorXi& H, const Eigen::MatrixXd& W, int order = 2) {
  const Eigen::SparseMatrix<double> Q = polyharmonicMatrix(c.mesh.V, c.mesh.F, order);
  const Eigen::MatrixXd G = Q * W;  // the gradient, handle rows included in W
  const std::vector<int> counts = handleCounts(H, c.skeleton.boneCount());
  Kkt k;
  const double scale = G.cwiseAbs().maxCoeff();  // the handle rows carry the gradient's scale
  for (Eigen::Index i = 0; i < W.rows(); ++i) {
    if (H(i) >= 0) continue;
    double lo = INFINITY, hi = -INFINITY, zeroMin = INFINITY;
    for (Eigen::Index j = 0; j < W.cols(); ++j) {
      if (counts[j] == 0) continue;
      if (W(i, j) > 1e-9) {
        lo = std::min(lo, G(i, j));
        hi = std::max(hi, G(i, j));
      } else {
        zeroMin = std::min(zeroMin, G(i, j));
      }
    }
    k.stationarity = std::max(k.stationarity, (hi - lo) / scale);
    if (zeroMin < INFINITY) k.dualFeasibility = std::max(k.dualFeasibility, (lo - zeroMin) / scale);
  }
  return k;
}

void expectContract(const Eigen::MatrixXd& W, const Eigen::VectorXi& H, int K, double tolerance) {
  ASSERT_EQ(W.rows(), H.size());
  ASSERT_EQ(W.cols(), K);
  ASSERT_TRUE(W.allFinite());
  EXPECT_GE(W.minCoeff(), -tolerance);
  EXPECT_LE(W.maxCoeff(), 1.0 + tolerance);
  EXPECT_LT((W.rowwise().sum().array() - 1.0).abs().maxCoeff(), tolerance);
  for (Eigen::Index v = 0; v < H.size(); ++v)
    if (H(v) >= 0) {
      ASSERT_EQ(W(v, H(v)), 1.0) << "vertex " << v;
      ASSERT_EQ(W.row(v).sum(), 1.0) << "vertex " << v;
    }
}

double energy(const Character& c, const Eigen::MatrixXd& W) {
  const Eigen::SparseMatrix<double> Q = polyharmonicMatrix(c.mesh.V, c.mesh.F, 2);
  return 0.5 * (W.transpose() * (Q * W)).trace();
}

}  // namespace

// The requirement on the hand: weights in [0, 1] and partition of unity
// to 1e-8, handles exact; and they are optimal: the KKT conditions hold.
TEST(BoundedBiharmonicWeights, HandWeightsAreTheBoundedOptimum) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  const auto& H = test::referenceHandles("hand");
  BoundedBiharmonicWeights solver;
  const Eigen::MatrixXd W = solver.solve(*hand, H);
  const auto& r = solver.report();
  std::printf("hand: %d iterations, converged %d, %d unknowns, violation %.3g, unity %.3g, %.0f ms\n", r.iterations,
              int(r.converged), r.unknowns, r.largestViolation, r.unityError, r.totalMs);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.largestViolation, 1e-8) << "the solution itself is within the bounds, before any clean-up";
  EXPECT_LT(r.unityError, 1e-8) << "and sums to 1";
  expectContract(W, H, hand->skeleton.boneCount(), 1e-12);
  const Kkt k = kktOf(*hand, H, W);
  std::printf("hand: KKT stationarity %.3g, dual feasibility %.3g\n", k.stationarity, k.dualFeasibility);
  EXPECT_LT(k.stationarity, 1e-6);
  EXPECT_LT(k.dualFeasibility, 1e-6);
  // Feasible points cannot do better: the clamped unconstrained (biharmonic) weights are one.
  Eigen::MatrixXd clamped = test::solverWeights(*hand, H, "biharmonic");
  EXPECT_LT(energy(*hand, W), energy(*hand, clamped));
  EXPECT_GE(r.energy, r.unconstrainedEnergy) << "constraints cannot lower the energy";
  // libigl's way (each bone bounded alone, rows rescaled) is feasible too, so not better either.
  BoundedBiharmonicOptions o;
  o.coupled = false;
  BoundedBiharmonicWeights perBone(o);
  const Eigen::MatrixXd Wn = perBone.solve(*hand, H);
  expectContract(Wn, H, hand->skeleton.boneCount(), 1e-12);
  std::printf("hand: energy coupled %.6g, per bone and rescaled %.6g, max |W - Wn| %.3g\n", energy(*hand, W),
              energy(*hand, Wn), (W - Wn).cwiseAbs().maxCoeff());
  EXPECT_LE(energy(*hand, W), energy(*hand, Wn) * (1 + 1e-9));
}

// On the strip the unconstrained weight is the smoothstep, already within the
// bounds: BBW gives it too.
TEST(BoundedBiharmonicWeights, StripGivesTheSmoothstep) {
  const test::Strip strip = test::makeStrip(50);
  BoundedBiharmonicWeights solver;
  const Eigen::MatrixXd W = solver.solve(strip.character, strip.handles);
  expectContract(W, strip.handles, 2, 1e-12);
  double worst = 0;
  for (Eigen::Index v = 0; v < W.rows(); ++v) {
    const double x = strip.character.mesh.V(v, 0);
    if (x > 0 && x < 1) worst = std::max(worst, std::abs(W(v, 0) - test::stripWeight(2, x)));
  }
  EXPECT_LT(worst, 0.02);
  EXPECT_TRUE(solver.report().converged);
}

// Where the unconstrained weights overshoot (the tube's four bones), BBW's are
// bounded and optimal, and differ from the clamped ones.
TEST(BoundedBiharmonicWeights, TubeBoundsBindAndKktHold) {
  const SyntheticCharacter tube = makeTube();
  BoundedBiharmonicWeights solver;
  const Eigen::MatrixXd W = solver.solve(tube.character, tube.handles);
  expectContract(W, tube.handles, tube.character.skeleton.boneCount(), 1e-12);
  const Kkt k = kktOf(tube.character, tube.handles, W);
  EXPECT_LT(k.stationarity, 1e-6);
  EXPECT_LT(k.dualFeasibility, 1e-6);
  EXPECT_TRUE(solver.report().converged);
  EXPECT_GT((W.array() < 1e-9).count(), W.size() / 2) << "locality: most weights vanish";
}

// A bone without handles keeps zero weight; a start from a high threshold
// still ends at the optimum (the active set releases what it must).
TEST(BoundedBiharmonicWeights, BoneWithoutHandlesAndAnyStart) {
  const SyntheticCharacter tube = makeTube();
  Eigen::VectorXi H = tube.handles;
  for (Eigen::Index i = 0; i < H.size(); ++i)
    if (H(i) == 2) H(i) = -1;
  const Eigen::MatrixXd W = BoundedBiharmonicWeights().solve(tube.character, H);
  expectContract(W, H, 4, 1e-12);
  EXPECT_EQ(W.col(2).cwiseAbs().maxCoeff(), 0.0);
  BoundedBiharmonicOptions o;
  o.startThreshold = 0.4;
  const Eigen::MatrixXd W2 = BoundedBiharmonicWeights(o).solve(tube.character, tube.handles);
  const Eigen::MatrixXd W1 = BoundedBiharmonicWeights().solve(tube.character, tube.handles);
  EXPECT_LT((W2 - W1).cwiseAbs().maxCoeff(), 1e-8) << "the optimum does not depend on the start";
}

TEST(BoundedBiharmonicWeights, DoozyWithLoosePartsKeepsTheContract) {
  SKINNING_REQUIRE_DATASET(doozy, "doozy");
  const auto& H = test::referenceHandles("doozy");
  BoundedBiharmonicWeights solver;
  const Eigen::MatrixXd W = solver.solve(*doozy, H);
  expectContract(W, H, doozy->skeleton.boneCount(), 1e-12);
  std::printf("doozy: %d iterations, converged %d, %.0f ms\n", solver.report().iterations,
              int(solver.report().converged), solver.report().totalMs);
  EXPECT_TRUE(solver.report().converged);
}

TEST(BoundedBiharmonicWeights, BadInputIsAClearError) {
  const SyntheticCharacter tube = makeTube();
  EXPECT_THROW(BoundedBiharmonicWeights().solve(tube.character, Eigen::VectorXi::Constant(2, 0)), Error);
  BoundedBiharmonicOptions noIterations;
  noIterations.maxIterations = 0;
  EXPECT_THROW(BoundedBiharmonicWeights{noIterations}, Error);
  bool cancelled = false;
  try {
    BoundedBiharmonicWeights().solve(tube.character, tube.handles, [](double, std::string_view) { return false; });
  } catch (const Cancelled&) {
    cancelled = true;
  }
  EXPECT_TRUE(cancelled);
}

// ---- domain=volume ------------------------------------------------------------------------

// The paper's setting: the capped cylinder filled with tetrahedra, the bones
// alone as constraints. The QP's solution keeps the bounds to 1e-8 and sums
// to 1 to 1e-9 before any clean-up, the active set settles with non-negative
// multipliers (the KKT conditions), and the middle ring gets 1/2 by symmetry.
TEST(BoundedBiharmonicWeights, VolumeKeepsTheBoundsAndThePartitionOfUnity) {
  const test::CappedCylinder cylinder = test::makeCappedCylinder(8, 12);
  for (const char* coupling : {"constraint", "normalize"}) {
    SCOPED_TRACE(coupling);
    BoundedBiharmonicOptions o;
    o.domain.volume = true;
    o.domain.tetSize = 0.05;
    o.coupled = std::string(coupling) == "constraint";
    BoundedBiharmonicWeights solver(o);
    const Eigen::MatrixXd W = solver.solve(cylinder.character, cylinder.handles);
    test::expectValidWeights(W, cylinder.handles, 2);
    const Statistics s = solver.statistics();
    EXPECT_EQ(test::statistic(s, "converged"), 1.0);
    EXPECT_LE(test::statistic(s, "largest bound violation"), 1e-8);
    if (o.coupled) {
      EXPECT_LE(test::statistic(s, "partition of unity error"), 1e-9);
      EXPECT_GE(test::statistic(s, "smallest relative multiplier"), -1e-9);
    }
    EXPECT_GT(test::statistic(s, "tetrahedra"), 100);
    const auto& V = cylinder.character.mesh.V;
    for (Eigen::Index v = 0; v < V.rows(); ++v)
      if (std::abs(V(v, 0) - 2.0) < 1e-9) {
        EXPECT_NEAR(W(v, 0), 0.5, 0.02) << v;
      }
  }
}

// With the tube's handle vertices as well: they stay one-hot.
TEST(BoundedBiharmonicWeights, VolumeKeepsTheHandlesExact) {
  TubeOptions coarse;
  coarse.ringsPerBone = 6;
  coarse.sides = 12;
  const SyntheticCharacter tube = makeTube(coarse);
  BoundedBiharmonicOptions o;
  o.domain.volume = true;
  BoundedBiharmonicWeights solver(o);
  const Eigen::MatrixXd W = solver.solve(tube.character, tube.handles);
  test::expectValidWeights(W, tube.handles, tube.character.skeleton.boneCount());
  EXPECT_LE(test::statistic(solver.statistics(), "largest bound violation"), 1e-8);
}
