// Laplacian smoothing (geometry/smoothing.h): the weighted edge graph, the
// explicit and the implicit step, against values worked out here by hand on
// meshes of a few triangles and against dense linear algebra written here.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "skinning/error.h"
#include "skinning/geometry/smoothing.h"

using namespace skinning;

namespace {

// A flat square fan: centre 0 at the origin, corners 1..4 at (1,0), (0,1),
// (-1,0), (0,-1), four triangles around the centre. Edges: the four spokes
// 0-k and the rim 1-2, 2-3, 3-4, 4-1.
struct Fan {
  Eigen::MatrixXd V{5, 3};
  Eigen::MatrixXi F{4, 3};
  Fan() {
    V << 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0;
    F << 0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1;
  }
};
// Neighbours of each fan vertex, written out.
const std::vector<std::vector<int>> kFanNeighbours = {{1, 2, 3, 4}, {0, 2, 4}, {0, 1, 3}, {0, 2, 4}, {0, 1, 3}};

Eigen::MatrixXd randomField(Eigen::Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Eigen::MatrixXd X(n, 3);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) X(i, c) = u(rng);
  return X;
}

// One uniform explicit step written from the formula: X_i + step (mean of the
// neighbours - X_i); vertices without neighbours stay.
Eigen::MatrixXd uniformStep(const Eigen::MatrixXd& X, const std::vector<std::vector<int>>& neighbours, double step) {
  Eigen::MatrixXd out = X;
  for (std::size_t i = 0; i < neighbours.size(); ++i) {
    if (neighbours[i].empty()) continue;
    Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
    for (int j : neighbours[i]) mean += X.row(j);
    mean /= static_cast<double>(neighbours[i].size());
    out.row(static_cast<Eigen::Index>(i)) =
        X.row(static_cast<Eigen::Index>(i)) + step * (mean - X.row(static_cast<Eigen::Index>(i)));
  }
  return out;
}

// The weight of edge i-j in the graph (0 when absent).
double edgeWeight(const SmoothingGraph& g, int i, int j) {
  for (int e = g.start[i]; e < g.start[i + 1]; ++e)
    if (g.neighbour[e] == j) return g.weight[e];
  return 0.0;
}

}  // namespace

TEST(SmoothingGraph, UniformWeightsAreTheEdgesOfTheMesh) {
  const Fan fan;
  const SmoothingGraph g = smoothingGraph(fan.V, fan.F, SmoothingWeights::Uniform, "test");
  ASSERT_EQ(g.vertexCount(), 5);
  EXPECT_EQ(g.edgeEntries(), 2 * 8);  // 4 spokes and 4 rim edges, each stored twice
  for (int i = 0; i < 5; ++i) {
    const std::vector<int> row(g.neighbour.begin() + g.start[i], g.neighbour.begin() + g.start[i + 1]);
    EXPECT_EQ(row, kFanNeighbours[i]) << "vertex " << i;  // sorted
    EXPECT_EQ(g.degree(i), static_cast<double>(kFanNeighbours[i].size()));
  }
  for (double w : g.weight) EXPECT_EQ(w, 1.0);
  EXPECT_EQ(g.isolatedVertices, 0);
  EXPECT_EQ(g.clampedEdges, 0);
  // K = D - C: 4 on the centre's diagonal, -1 for each edge, rows summing to 0.
  const Eigen::MatrixXd K = Eigen::MatrixXd(g.laplacian());
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(5, 5);
  for (int i = 0; i < 5; ++i) {
    expected(i, i) = static_cast<double>(kFanNeighbours[i].size());
    for (int j : kFanNeighbours[i]) expected(i, j) = -1.0;
  }
  EXPECT_EQ((K - expected).cwiseAbs().maxCoeff(), 0.0);
}

// Two triangles on the edge A-B with 120 degrees opposite it on both sides:
// A (0,0), B (2,0), C (1, 1/sqrt 3), D (1, -1/sqrt 3). The edge's cotangent
// weight (cot 120 + cot 120) / 2 = -1/sqrt 3 is clamped to 0; each rim edge
// has one triangle with 30 degrees opposite: cot 30 / 2 = sqrt 3 / 2.
TEST(SmoothingGraph, CotangentWeightsAreHalfCotangentsClampedAtZero) {
  const double h = 1.0 / std::sqrt(3.0);
  Eigen::MatrixXd V(5, 3);
  V << 0, 0, 0, 2, 0, 0, 1, h, 0, 1, -h, 0, 7, 7, 7;  // vertex 4 is in no triangle
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 1, 0, 3;
  const SmoothingGraph g = smoothingGraph(V, F, SmoothingWeights::Cotangent, "test");
  const double rim = std::sqrt(3.0) / 2.0;
  EXPECT_EQ(g.clampedEdges, 1);
  EXPECT_EQ(g.isolatedVertices, 1);
  EXPECT_EQ(g.degenerateFaces, 0);
  EXPECT_EQ(edgeWeight(g, 0, 1), 0.0);
  EXPECT_EQ(edgeWeight(g, 1, 0), 0.0);
  for (const auto& [i, j] : {std::pair{0, 2}, std::pair{2, 1}, std::pair{1, 3}, std::pair{3, 0}}) {
    EXPECT_NEAR(edgeWeight(g, i, j), rim, 1e-15) << i << "-" << j;
    EXPECT_EQ(edgeWeight(g, i, j), edgeWeight(g, j, i)) << "symmetric";
  }
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(g.degree(i), 2.0 * rim, 1e-15) << i;
  EXPECT_EQ(g.degree(4), 0.0);
  // Uniform weights of the same mesh keep the edge A-B.
  const SmoothingGraph u = smoothingGraph(V, F, SmoothingWeights::Uniform, "test");
  EXPECT_EQ(edgeWeight(u, 0, 1), 1.0);
  EXPECT_EQ(u.degree(0), 3.0);
}

TEST(ExplicitSmoother, OneStepIsTheWeightedMeanWrittenOut) {
  const Fan fan;
  const SmoothingGraph g = smoothingGraph(fan.V, fan.F, SmoothingWeights::Uniform, "test");
  const Eigen::MatrixXd X = randomField(5, 3);
  for (double step : {0.5, 1.0, 0.25}) {
    const ExplicitSmoother smoother(g, step, "test");
    Eigen::MatrixXd out;
    smoother.step(X, out);
    EXPECT_LT((out - uniformStep(X, kFanNeighbours, step)).cwiseAbs().maxCoeff(), 1e-15) << step;
  }
  // By hand, at step 1/2 on the fan's own positions: the centre's neighbours
  // average to the origin, where it stays; corner 1 = (1,0) moves halfway to
  // the mean of (0,0), (0,1), (0,-1), the origin: to (0.5, 0); corner 2 likewise.
  const ExplicitSmoother half(g, 0.5, "test");
  Eigen::MatrixXd out;
  half.step(fan.V, out);
  EXPECT_LT(out.row(0).norm(), 1e-15);
  EXPECT_LT((out.row(1) - Eigen::RowVector3d(0.5, 0, 0)).norm(), 1e-15);
  EXPECT_LT((out.row(2) - Eigen::RowVector3d(0, 0.5, 0)).norm(), 1e-15);
}

TEST(ExplicitSmoother, IterationsRepeatTheStepAndZeroIterationsCopy) {
  const Fan fan;
  const SmoothingGraph g = smoothingGraph(fan.V, fan.F, SmoothingWeights::Uniform, "test");
  const ExplicitSmoother smoother(g, 0.3, "test");
  const Eigen::MatrixXd X = randomField(5, 11);
  Eigen::MatrixXd out, scratch;
  for (int iterations : {0, 1, 2, 5}) {
    smoother.smooth(X, iterations, out, scratch);
    Eigen::MatrixXd expected = X;
    for (int k = 0; k < iterations; ++k) expected = uniformStep(expected, kFanNeighbours, 0.3);
    EXPECT_LT((out - expected).cwiseAbs().maxCoeff(), 1e-14) << iterations << " iterations";
  }
}

// The file comment's promise: smoothing commutes with affine maps of the
// positions, because constant fields stay constant (rows are convex combinations).
TEST(ExplicitSmoother, CommutesWithAffineMapsAndLeavesIsolatedVertices) {
  const double h = 1.0 / std::sqrt(3.0);
  Eigen::MatrixXd V(5, 3);
  V << 0, 0, 0, 2, 0, 0, 1, h, 0.3, 1, -h, -0.2, 7, 7, 7;
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 1, 0, 3;
  for (const auto weights : {SmoothingWeights::Uniform, SmoothingWeights::Cotangent}) {
    const SmoothingGraph g = smoothingGraph(V, F, weights, "test");
    const ExplicitSmoother smoother(g, 0.7, "test");
    Eigen::Matrix3d A;
    A << 0.9, -0.3, 0.2, 0.4, 1.1, -0.5, 0.1, 0.2, 0.8;
    const Eigen::RowVector3d b(3.0, -1.0, 0.5);
    const Eigen::MatrixXd X = randomField(5, 5);
    const Eigen::MatrixXd Y = (X * A.transpose()).rowwise() + b;
    Eigen::MatrixXd SX, SY, scratch;
    smoother.smooth(X, 4, SX, scratch);
    smoother.smooth(Y, 4, SY, scratch);
    const Eigen::MatrixXd mapped = (SX * A.transpose()).rowwise() + b;
    EXPECT_LT((SY - mapped).cwiseAbs().maxCoeff(), 1e-13) << toString(weights);
    EXPECT_EQ(SX.row(4), X.row(4)) << "an isolated vertex is not moved";
    Eigen::MatrixXd constant = Eigen::MatrixXd::Zero(5, 3);
    constant.rowwise() = b;
    smoother.smooth(constant, 3, SX, scratch);
    EXPECT_LT((SX.rowwise() - b).cwiseAbs().maxCoeff(), 1e-15) << toString(weights);
  }
}

// (D + step K)^-p D X against a dense solve written here.
TEST(ImplicitSmoother, IsTheDenseSolveOfDPlusStepK) {
  const Fan fan;
  const SmoothingGraph g = smoothingGraph(fan.V, fan.F, SmoothingWeights::Uniform, "test");
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(5, 5), K = Eigen::MatrixXd::Zero(5, 5);
  for (int i = 0; i < 5; ++i) {
    D(i, i) = static_cast<double>(kFanNeighbours[i].size());
    K(i, i) = D(i, i);
    for (int j : kFanNeighbours[i]) K(i, j) = -1.0;
  }
  const double step = 2.5;
  const ImplicitSmoother smoother(g, step, "test");
  EXPECT_EQ(smoother.vertexCount(), 5);
  const Eigen::MatrixXd X = randomField(5, 17);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(D + step * K);
  Eigen::MatrixXd expected = X;
  for (int p = 1; p <= 3; ++p) {
    expected = lu.solve(D * expected);
    Eigen::MatrixXd Y = X;
    smoother.smooth(Y, p);
    EXPECT_LT((Y - expected).cwiseAbs().maxCoeff(), 1e-12) << p << " iterations";
  }
  // Constants are kept; an isolated vertex (cotangent graph below) is too.
  Eigen::MatrixXd ones = Eigen::MatrixXd::Ones(5, 3);
  smoother.smooth(ones, 4);
  EXPECT_LT((ones.array() - 1.0).abs().maxCoeff(), 1e-13);
  const double h = 1.0 / std::sqrt(3.0);
  Eigen::MatrixXd V(5, 3);
  V << 0, 0, 0, 2, 0, 0, 1, h, 0, 1, -h, 0, 7, 7, 7;
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 1, 0, 3;
  const ImplicitSmoother cotangent(smoothingGraph(V, F, SmoothingWeights::Cotangent, "test"), 3.0, "test");
  Eigen::MatrixXd Z = V;
  cotangent.smooth(Z, 2);
  EXPECT_LT((Z.row(4) - V.row(4)).norm(), 1e-14) << "an isolated vertex is not moved";
}

TEST(Smoothing, BadInputIsAnErrorNamingTheCaller) {
  const Fan fan;
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(smoothingWeightsFromName("cotangent", "x"), SmoothingWeights::Cotangent);
  EXPECT_EQ(smoothingWeightsFromName("uniform", "x"), SmoothingWeights::Uniform);
  EXPECT_EQ(std::string(toString(SmoothingWeights::Cotangent)), "cotangent");
  EXPECT_NE(
      message([] { smoothingWeightsFromName("mean", "mymethod"); }).find("mymethod: unknown smoothing weights 'mean'"),
      std::string::npos);
  Eigen::MatrixXi badF = fan.F;
  badF(2, 1) = 5;
  EXPECT_NE(message([&] {
              smoothingGraph(fan.V, badF, SmoothingWeights::Uniform, "mymethod");
            }).find("mymethod: a face index is outside [0, 5)"),
            std::string::npos);
  Eigen::MatrixXd nanV = fan.V;
  nanV(1, 1) = std::nan("");
  EXPECT_NE(message([&] { smoothingGraph(nanV, fan.F, SmoothingWeights::Cotangent, "mymethod"); }).find("non-finite"),
            std::string::npos);
  EXPECT_THROW(smoothingGraph(fan.V.leftCols(2), fan.F, SmoothingWeights::Uniform, "x"), Error);
  const SmoothingGraph g = smoothingGraph(fan.V, fan.F, SmoothingWeights::Uniform, "x");
  EXPECT_THROW(ExplicitSmoother(g, 0.0, "x"), Error);
  EXPECT_THROW(ExplicitSmoother(g, 1.5, "x"), Error);
  EXPECT_THROW(ImplicitSmoother(g, -1.0, "x"), Error);
  EXPECT_THROW(ImplicitSmoother(g, std::numeric_limits<double>::infinity(), "x"), Error);
}
