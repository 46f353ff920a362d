#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "fitted_weight_solver.h"
#include "skinning/parallel.h"
#include "skinning/synthetic.h"
#include "test_data.h"

using namespace skinning;
using plugins::FitOptions;
using plugins::FittedWeightSolver;

namespace {
using skinning::test::errorOf;

// Weights with `influences` non-zeros per vertex: the bones nearest to the
// vertex along the tube's axis, with smooth positive values (rows sum to 1).
Eigen::MatrixXd knownWeights(const Character& c, int influences) {
  const Eigen::Index n = c.mesh.vertexCount();
  const int K = c.skeleton.boneCount();
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(n, K);
  const Eigen::MatrixXd heads = c.skeleton.heads(), tails = c.skeleton.tails();
  for (Eigen::Index i = 0; i < n; ++i) {
    std::vector<std::pair<double, int>> distance;
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d middle = 0.5 * (heads.row(k) + tails.row(k)).transpose();
      distance.push_back({(c.mesh.V.row(i).transpose() - middle).norm(), k});
    }
    std::sort(distance.begin(), distance.end());
    for (int q = 0; q < std::min(influences, K); ++q)
      W(i, distance[static_cast<std::size_t>(q)].second) = 1.0 / (0.05 + distance[static_cast<std::size_t>(q)].first);
    W.row(i) /= W.row(i).sum();
  }
  return W;
}

// Linear blend skinning, written out: sum_k w_ik (A_k [x_i; 1]).
Eigen::MatrixXd blend(const Character& c, const Eigen::MatrixXd& W, const PoseParameters& parameters) {
  const SkeletonPose pose = forwardKinematics(c.skeleton, parameters);
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(c.mesh.vertexCount(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (Eigen::Index k = 0; k < W.cols(); ++k)
      V.row(i) +=
          W(i, k) * (pose.affine[static_cast<std::size_t>(k)] * c.mesh.V.row(i).transpose().homogeneous()).transpose();
  return V;
}

PoseParameters randomPose(int K, std::mt19937& random) {
  std::normal_distribution<double> normal;
  PoseParameters p = PoseParameters::rest(K);
  for (int k = 0; k < K; ++k) {
    const Eigen::Vector3d axis(normal(random), normal(random), normal(random));
    p.local[static_cast<std::size_t>(k)] =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.8 * normal(random), axis.normalized()));
  }
  return p;
}

// The examples: LBS of W at the poses.
void addExamples(Character& c, const Eigen::MatrixXd& W, const std::vector<PoseParameters>& poses) {
  for (std::size_t j = 0; j < poses.size(); ++j)
    c.examples.push_back({"eg" + std::to_string(j), blend(c, W, poses[j]), poses[j]});
}

// The default tube with `count` examples: LBS of knownWeights(4) at random poses.
Character tubeWithExamples(unsigned seed, int count) {
  Character c = makeTube().character;
  std::mt19937 random(seed);
  std::vector<PoseParameters> poses;
  for (int j = 0; j < count; ++j) poses.push_back(randomPose(c.skeleton.boneCount(), random));
  addExamples(c, knownWeights(c, 4), poses);
  return c;
}

// The smallest singular value of vertex i's problem on the plane sum w = 0:
// the fit is unique (well posed) at i when it is > 0.
double wellPosedness(const Character& c, Eigen::Index i) {
  const int K = c.skeleton.boneCount();
  const Eigen::Index J = static_cast<Eigen::Index>(c.examples.size());
  Eigen::MatrixXd B(3 * J, K);
  for (Eigen::Index j = 0; j < J; ++j) {
    const SkeletonPose pose = forwardKinematics(c.skeleton, c.examples[static_cast<std::size_t>(j)].pose);
    for (int k = 0; k < K; ++k)
      B.block<3, 1>(3 * j, k) = pose.affine[static_cast<std::size_t>(k)] * c.mesh.V.row(i).transpose().homogeneous();
  }
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(K, K - 1);  // basis of sum w = 0: e_k - e_0
  for (int k = 1; k < K; ++k) N(0, k - 1) = -1, N(k, k - 1) = 1;
  return Eigen::JacobiSVD<Eigen::MatrixXd>(B * N).singularValues().minCoeff();
}

// Brute force over supports: the equality-constrained minimizer of
// ||B z - b||^2 + lambda ||z - prior||^2 on each support S of at most maxSize
// columns (KKT system by LU, independent of the solver's elimination and QR),
// the smallest objective among those with z >= 0.
double bruteForceOptimum(const Eigen::MatrixXd& B, const Eigen::VectorXd& b, double lambda,
                         const Eigen::VectorXd& prior, int maxSize) {
  const int K = static_cast<int>(B.cols());
  double best = INFINITY;
  for (int mask = 1; mask < (1 << K); ++mask) {
    std::vector<int> S;
    for (int k = 0; k < K; ++k)
      if (mask & (1 << k)) S.push_back(k);
    if (static_cast<int>(S.size()) > maxSize) continue;
    const int p = static_cast<int>(S.size());
    Eigen::MatrixXd KKT = Eigen::MatrixXd::Zero(p + 1, p + 1);
    Eigen::VectorXd rhs(p + 1);
    for (int a = 0; a < p; ++a) {
      for (int c = 0; c < p; ++c) KKT(a, c) = B.col(S[a]).dot(B.col(S[c])) + (a == c ? lambda : 0.0);
      KKT(a, p) = KKT(p, a) = 1;
      rhs(a) = B.col(S[a]).dot(b) + (lambda > 0 ? lambda * prior(S[a]) : 0.0);
    }
    rhs(p) = 1;
    const Eigen::VectorXd solution = KKT.fullPivLu().solve(rhs);
    Eigen::VectorXd w = Eigen::VectorXd::Zero(K);
    bool feasible = true;
    for (int a = 0; a < p; ++a) {
      w(S[a]) = solution(a);
      feasible = feasible && solution(a) >= -1e-12;
    }
    if (feasible) best = std::min(best, plugins::simplexObjective(B, b, lambda, prior, w.cwiseMax(0.0)));
  }
  return best;
}

FitOptions exact(int maxInfluences = 4) {
  FitOptions o;
  o.maxInfluences = maxInfluences;
  o.smoothness = 0;
  return o;
}

}  // namespace

TEST(FitOnSimplex, IsTheExactOptimumByBruteForceOverSupports) {
  std::mt19937 random(7);
  std::normal_distribution<double> normal;
  int withSmoothness = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int K = 3 + trial % 4, R = 2 + trial % 7;  // under- and over-determined
    Eigen::MatrixXd B(R, K);
    Eigen::VectorXd b(R), prior(K);
    for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = normal(random);
    for (int i = 0; i < R; ++i) b(i) = normal(random);
    for (int k = 0; k < K; ++k) prior(k) = std::abs(normal(random));
    prior /= prior.sum();
    const double lambda = trial % 2 ? 0.3 : 0.0;
    withSmoothness += lambda > 0;
    const Eigen::VectorXd w = plugins::fitOnSimplex(B, b, lambda, prior);
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_GE(w.minCoeff(), 0.0);
    EXPECT_LE(std::abs(w.sum() - 1), 1e-12);
    const double optimum = bruteForceOptimum(B, b, lambda, prior, K);
    EXPECT_NEAR(plugins::simplexObjective(B, b, lambda, prior, w), optimum, 1e-10 * (1 + optimum));
  }
  EXPECT_EQ(withSmoothness, 30);
}

TEST(FitOnSimplex, InfluenceLimitRuleAgainstTheBestSupport) {
  // The rule (fit, keep the largest m, refit) against the best support of m
  // bones by brute force, and against the unrestricted optimum. The rule is
  // never better than brute force (that would be a bug in one of them) nor than
  // the unrestricted fit; its gap is measured and printed.
  std::mt19937 random(11);
  std::normal_distribution<double> normal;
  int limited = 0, optimal = 0;
  double worstRatio = 1;
  for (int trial = 0; trial < 200; ++trial) {
    const int K = 6, R = 9, m = 2;
    Eigen::MatrixXd B(R, K);
    Eigen::VectorXd b(R);
    for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = normal(random);
    for (int i = 0; i < R; ++i) b(i) = normal(random);
    const Eigen::VectorXd none;
    Eigen::VectorXd unrestricted;
    const Eigen::VectorXd w = plugins::fitWithInfluenceLimit(B, b, 0.0, none, m, &unrestricted);
    EXPECT_LE((w.array() > 0).count(), m);
    EXPECT_GE(w.minCoeff(), 0.0);
    EXPECT_LE(std::abs(w.sum() - 1), 1e-12);
    const double rule = plugins::simplexObjective(B, b, 0.0, none, w);
    const double full = plugins::simplexObjective(B, b, 0.0, none, unrestricted);
    const double best = bruteForceOptimum(B, b, 0.0, none, m);
    EXPECT_GE(rule, best - 1e-10 * (1 + best));
    EXPECT_GE(rule, full - 1e-10 * (1 + full));
    if ((unrestricted.array() > 0).count() <= m) {
      EXPECT_TRUE(w == unrestricted);  // the limit does not bind: nothing changes
      continue;
    }
    ++limited;
    if (rule <= best + 1e-10 * (1 + best)) ++optimal;
    worstRatio = std::max(worstRatio, rule / best);
  }
  ASSERT_GT(limited, 50);
  std::printf(
      "influence limit m = 2 of 6 bones: binding in %d of 200 problems; the rule found the best support in %d "
      "of them; worst objective / best objective %.3f\n",
      limited, optimal, worstRatio);
  EXPECT_GT(optimal, limited / 2);
}

TEST(FittedWeightSolver, RecoversKnownWeightsFromLbsExamples) {
  // Well posed: at every vertex the 3J x K matrix of the bone-transformed rest
  // positions has rank K - 1 on the plane sum w = 0 (checked below), so the
  // weights that reproduce the examples are unique: they are the known ones.
  TubeOptions options;
  options.bones = 5;
  SyntheticCharacter tube = makeTube(options);
  Character& c = tube.character;
  const Eigen::MatrixXd truth = knownWeights(c, 3);
  std::mt19937 random(3);
  std::vector<PoseParameters> poses;
  for (int j = 0; j < 3; ++j) poses.push_back(randomPose(c.skeleton.boneCount(), random));
  addExamples(c, truth, poses);
  double smallest = INFINITY;
  for (Eigen::Index i = 0; i < c.mesh.vertexCount(); ++i) smallest = std::min(smallest, wellPosedness(c, i));
  ASSERT_GT(smallest, 1e-4) << "the test's problem is well posed at every vertex";
  FittedWeightSolver solver(exact(4));
  const Eigen::MatrixXd W = solver.solve(c, Eigen::VectorXi::Constant(c.mesh.vertexCount(), -1));
  EXPECT_LT((W - truth).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT(*findStatistic(solver.statistics(), "training rms percent"), 1e-8);
  EXPECT_EQ(*findStatistic(solver.statistics(), "fitted shapes"), 3.0);
  EXPECT_EQ(*findStatistic(solver.statistics(), "from examples"), 1.0);
}

TEST(FittedWeightSolver, OneExamplePerBonePoseIsReproduced) {
  // One example per bone: bone k bent alone by 50 degrees. The examples are LBS
  // of weights with 4 influences, so the fit reproduces each of them.
  TubeOptions options;
  options.bones = 6;
  SyntheticCharacter tube = makeTube(options);
  Character& c = tube.character;
  const int K = c.skeleton.boneCount();
  const Eigen::MatrixXd truth = knownWeights(c, 4);
  std::vector<PoseParameters> poses;
  for (int k = 0; k < K; ++k) {
    PoseParameters p = PoseParameters::rest(K);
    p.local[static_cast<std::size_t>(k)] =
        Eigen::Quaterniond(Eigen::AngleAxisd(50.0 * M_PI / 180, Eigen::Vector3d(0.3, 0.4, 1).normalized()));
    poses.push_back(p);
  }
  addExamples(c, truth, poses);
  FittedWeightSolver solver(exact(4));
  const Eigen::MatrixXd W = solver.solve(c, Eigen::VectorXi::Constant(c.mesh.vertexCount(), -1));
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  for (const ExamplePose& e : c.examples)
    EXPECT_LT((blend(c, W, e.pose) - e.V).rowwise().norm().maxCoeff(), 1e-9 * diagonal) << e.name;
}

TEST(FittedWeightSolver, ConstraintsHoldExactlyOnDataLbsCannotReproduce) {
  // Examples that are LBS plus a smooth bulge: no weights reproduce them, the
  // fit is a compromise, and the constraints still hold exactly.
  Character c = tubeWithExamples(5, 4);
  for (ExamplePose& e : c.examples)
    for (Eigen::Index i = 0; i < e.V.rows(); ++i) e.V.row(i) *= 1.0 + 0.05 * std::sin(3.0 * c.mesh.V(i, 0));
  for (int m : {1, 2, 3}) {
    for (double smoothness : {0.0, 1e-6, 1e-3}) {
      FitOptions options;
      options.maxInfluences = m;
      options.smoothness = smoothness;
      FittedWeightSolver solver(options);
      const Eigen::MatrixXd W = solver.solve(c, Eigen::VectorXi::Constant(c.mesh.vertexCount(), -1));
      SCOPED_TRACE("max-influences " + std::to_string(m) + ", smoothness " + std::to_string(smoothness));
      EXPECT_GE(W.minCoeff(), 0.0);
      EXPECT_LE((W.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
      EXPECT_LE((W.array() > 0).cast<int>().rowwise().sum().maxCoeff(), m);
      EXPECT_GE(*findStatistic(solver.statistics(), "training rms percent"),
                *findStatistic(solver.statistics(), "unrestricted rms percent") - 1e-12);
      if (m == 1) {
        EXPECT_GT(*findStatistic(solver.statistics(), "influence-limited vertices"), 0.0);
      }
    }
  }
}

TEST(FittedWeightSolver, BitIdenticalForOneAndTwoThreads) {
  Character c = tubeWithExamples(9, 3);
  for (ExamplePose& e : c.examples) e.V.col(1) *= 1.02;  // not exactly LBS
  const int before = threadCount();
  const Eigen::VectorXi none = Eigen::VectorXi::Constant(c.mesh.vertexCount(), -1);
  setThreadCount(1);
  const Eigen::MatrixXd one = FittedWeightSolver().solve(c, none);
  setThreadCount(2);
  const Eigen::MatrixXd two = FittedWeightSolver().solve(c, none);
  setThreadCount(before);
  ASSERT_GT(c.mesh.vertexCount(), 4 * 64) << "several chunks of 64 vertices";
  EXPECT_TRUE(one == two);
}

TEST(FittedWeightSolver, FitsTheCharactersOwnSkinAtItsReferenceFrames) {
  // No examples, but weights of its own and an animation: the fit's data are
  // its own LBS at the reference frames (each of the tube's 5 frames).
  SyntheticCharacter tube = makeTube();
  Character& c = tube.character;
  c.weights = knownWeights(c, 2);
  FittedWeightSolver solver(exact(4));
  const Eigen::MatrixXd W = solver.solve(c, Eigen::VectorXi::Constant(c.mesh.vertexCount(), -1));
  EXPECT_EQ(*findStatistic(solver.statistics(), "from examples"), 0.0);
  EXPECT_EQ(*findStatistic(solver.statistics(), "fitted shapes"), static_cast<double>(c.animation->frameCount()));
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  for (int l = 0; l < c.animation->frameCount(); ++l)
    EXPECT_LT(
        (blend(c, W, c.animation->frame(l)) - blend(c, *c.weights, c.animation->frame(l))).rowwise().norm().maxCoeff(),
        1e-9 * diagonal);
}

TEST(FittedWeightSolver, RefusesCharactersWithoutTrainingDataNamingWhatIsMissing) {
  SyntheticCharacter tube = makeTube();
  Character c = tube.character;
  const Eigen::VectorXi none = Eigen::VectorXi::Constant(c.mesh.vertexCount(), -1);
  FittedWeightSolver solver;
  EXPECT_NE(errorOf([&] { solver.solve(c, none); }).find("no skin weights of its own"), std::string::npos);
  c.weights = knownWeights(c, 2);
  c.animation.reset();
  EXPECT_NE(errorOf([&] { solver.solve(c, none); }).find("it has no animation"), std::string::npos);
  c.weights.reset();
  const std::string neither = errorOf([&] { solver.solve(c, none); });
  EXPECT_NE(neither.find("no example shapes"), std::string::npos) << neither;
  EXPECT_NE(neither.find("neither skin weights of its own nor an animation"), std::string::npos) << neither;
}

TEST(FittedWeightSolver, DeclaresThatItLearnsFromExamplesAndIgnoresHandles) {
  const WeightSolverInfo info = FittedWeightSolver::info();
  EXPECT_EQ(info.name, "fit");
  EXPECT_TRUE(info.capabilities.needsExamples);
  EXPECT_FALSE(info.capabilities.usesCharacterWeights);
  EXPECT_EQ(info.defaults().integer("max-influences"), 4);
}
