// Tests of core's cotangent Laplacian (geometry/laplacian.h), whose main user is the harmonic plugin.
#include <gtest/gtest.h>

#include <random>

#include "core_test_util.h"
#include "skinning/error.h"
#include "skinning/geometry/laplacian.h"
#include "skinning/geometry/subdivision.h"
#include "skinning/parallel.h"
#include "skinning/synthetic.h"

using namespace skinning;

namespace {

// A flat n x n grid in the z = 0 plane, interior vertices jittered within the plane.
Mesh jitteredGrid(int n, double jitter) {
  Mesh mesh;
  mesh.V.resize(n * n, 3);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> offset(-jitter, jitter);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const bool interior = i > 0 && j > 0 && i + 1 < n && j + 1 < n;
      mesh.V.row(i * n + j) << i + (interior ? offset(random) : 0.0), j + (interior ? offset(random) : 0.0), 0.0;
    }
  mesh.F.resize(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j, b = a + n, c = a + n + 1, d = a + 1;
      mesh.F.row(f++) << a, b, c;
      mesh.F.row(f++) << a, c, d;
    }
  return mesh;
}

}  // namespace

TEST(CotangentLaplacian, RightTriangleHasTheTextbookEntries) {
  Eigen::MatrixXd V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  Eigen::MatrixXi F(1, 3);
  F << 0, 1, 2;
  const Eigen::MatrixXd L = Eigen::MatrixXd(cotangentLaplacian(V, F));
  // Right angle at vertex 0 (cot 90 = 0), 45 degrees at vertices 1 and 2 (cot = 1).
  Eigen::MatrixXd expected(3, 3);
  expected << -1.0, 0.5, 0.5, 0.5, -0.5, 0.0, 0.5, 0.0, -0.5;
  EXPECT_LT((L - expected).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(CotangentLaplacian, IsSymmetricWithZeroRowSumsOnTheTube) {
  const Mesh mesh = makeTube().character.mesh;
  int degenerate = -1;
  const Eigen::SparseMatrix<double> L = cotangentLaplacian(mesh.V, mesh.F, &degenerate);
  EXPECT_EQ(degenerate, 0);
  ASSERT_EQ(L.rows(), mesh.vertexCount());
  const Eigen::SparseMatrix<double> asymmetry = L - Eigen::SparseMatrix<double>(L.transpose());
  EXPECT_LT(asymmetry.coeffs().cwiseAbs().maxCoeff(), 1e-15);
  const Eigen::VectorXd rowSums = L * Eigen::VectorXd::Ones(L.cols());
  EXPECT_LT(rowSums.cwiseAbs().maxCoeff(), 1e-12);
  // Negative semi-definite: x^T L x <= 0 (the Dirichlet energy, negated).
  const Eigen::VectorXd x = mesh.V.col(1).array().sin() + mesh.V.col(0).array();
  EXPECT_LT(x.dot(L * x), 0.0);
}

TEST(CotangentLaplacian, ReproducesLinearFunctionsOnAPlanarMesh) {
  const int n = 12;
  const Mesh grid = jitteredGrid(n, 0.3);
  const Eigen::SparseMatrix<double> L = cotangentLaplacian(grid.V, grid.F);
  const Eigen::VectorXd linear = 2.0 * grid.V.col(0) - 3.0 * grid.V.col(1);
  const Eigen::VectorXd Lx = L * linear;
  double interiorMax = 0, boundaryMax = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const bool interior = i > 0 && j > 0 && i + 1 < n && j + 1 < n;
      (interior ? interiorMax : boundaryMax) = std::max(interior ? interiorMax : boundaryMax, std::abs(Lx(i * n + j)));
    }
  EXPECT_LT(interiorMax, 1e-12);  // discrete harmonic inside
  EXPECT_GT(boundaryMax, 0.1);    // but not on the boundary, where the stencil is one-sided
}

TEST(CotangentLaplacian, DegenerateTrianglesAreSkippedAndCounted) {
  Eigen::MatrixXd V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 3, 0, 0;  // vertices 1, 3, 4 are collinear
  Eigen::MatrixXi F(3, 3);
  F << 0, 1, 2, 1, 3, 4, 2, 2, 0;  // a proper triangle, a zero-area one, a repeated index
  int degenerate = -1;
  const Eigen::SparseMatrix<double> L = cotangentLaplacian(V, F, &degenerate);
  EXPECT_EQ(degenerate, 2);
  EXPECT_TRUE(Eigen::MatrixXd(L).allFinite());
  EXPECT_EQ(Eigen::MatrixXd(L).row(4).cwiseAbs().sum(), 0.0);
  const std::vector<bool> flags = degenerateTriangles(V, F);
  EXPECT_EQ(flags, (std::vector<bool>{false, true, true}));
}

TEST(CotangentLaplacianBlocks, EqualTheSlicesOfTheNegatedLaplacian) {
  const Mesh mesh = makeTube().character.mesh;
  const Eigen::Index n = mesh.vertexCount();
  const Eigen::MatrixXd L = Eigen::MatrixXd(cotangentLaplacian(mesh.V, mesh.F));
  // Every third vertex fixed, every seventh left out, the rest free.
  const skinning::test::VertexSplit split = skinning::test::splitVertices(n, 3, 7);
  const Eigen::VectorXi &freeIndex = split.freeIndex, &fixedIndex = split.fixedIndex;
  const std::vector<int> &freeVertices = split.freeVertices, &fixedVertices = split.fixedVertices;
  const LaplacianBlocks blocks = cotangentLaplacianBlocks(mesh.V, mesh.F, freeIndex, fixedIndex);
  ASSERT_EQ(blocks.Aff.rows(), Eigen::Index(freeVertices.size()));
  ASSERT_EQ(blocks.Afc.cols(), Eigen::Index(fixedVertices.size()));
  const Eigen::MatrixXd Aff = blocks.Aff, Afc = blocks.Afc;
  double offDiagonalError = 0, fixedError = 0;
  for (std::size_t a = 0; a < freeVertices.size(); ++a) {
    for (std::size_t b = 0; b < freeVertices.size(); ++b)
      if (a != b)
        offDiagonalError = std::max(offDiagonalError, std::abs(Aff(a, b) + L(freeVertices[a], freeVertices[b])));
    for (std::size_t c = 0; c < fixedVertices.size(); ++c)
      fixedError = std::max(fixedError, std::abs(Afc(a, c) + L(freeVertices[a], fixedVertices[c])));
  }
  EXPECT_LT(offDiagonalError, 1e-14);
  EXPECT_LT(fixedError, 1e-14);
  // The diagonal counts only edges to free and fixed vertices (left-out ones are ignored).
  const int v = freeVertices[5];
  double expectedDiagonal = 0;
  for (int u = 0; u < n; ++u)
    if (u != v && (freeIndex(u) >= 0 || fixedIndex(u) >= 0)) expectedDiagonal += L(v, u);
  EXPECT_NEAR(Aff(5, 5), expectedDiagonal, 1e-13);
  EXPECT_GT(Aff(5, 5), 0.0);
}

// The rows are gathered in parallel chunks: A_ff must come out exactly
// symmetric, equal an assembly from per-face triplets written here, and have
// the same bits for any thread count.
TEST(CotangentLaplacianBlocks, AreExactlySymmetricAndIndependentOfTheThreadCount) {
  Mesh mesh = makeTube().character.mesh;
  mesh = subdivideMidpoint(subdivideMidpoint(mesh).mesh).mesh;  // ~19k vertices: several chunks
  const Eigen::Index n = mesh.vertexCount();
  Eigen::VectorXi freeIndex = Eigen::VectorXi::Constant(n, -1), fixedIndex = Eigen::VectorXi::Constant(n, -1);
  int free = 0, fixed = 0;
  for (Eigen::Index v = 0; v < n; ++v) (v % 5 == 0 ? fixedIndex(v) = fixed++ : freeIndex(v) = free++);
  auto run = [&](int threads) {
    setThreadCount(threads);
    LaplacianBlocks b = cotangentLaplacianBlocks(mesh.V, mesh.F, freeIndex, fixedIndex);
    setThreadCount(0);
    return b;
  };
  const LaplacianBlocks one = run(1), two = run(2);
  const Eigen::SparseMatrix<double> transposed = one.Aff.transpose();
  EXPECT_EQ((one.Aff - transposed).norm(), 0.0);
  EXPECT_EQ((one.Aff - two.Aff).norm(), 0.0);
  EXPECT_EQ((one.Afc - two.Afc).norm(), 0.0);
  // Reference: half-cotangent edge weights from each face, summed by Eigen.
  std::vector<Eigen::Triplet<double>> ff, fc;
  for (Eigen::Index f = 0; f < mesh.faceCount(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int i = mesh.F(f, (c + 1) % 3), j = mesh.F(f, (c + 2) % 3);
      const Eigen::Vector3d a = mesh.V.row(i) - mesh.V.row(mesh.F(f, c)), b = mesh.V.row(j) - mesh.V.row(mesh.F(f, c));
      const double w = 0.5 * a.dot(b) / a.cross(b).norm();
      for (const auto &[p, q] : {std::pair{i, j}, std::pair{j, i}}) {
        if (freeIndex(p) < 0) continue;
        if (freeIndex(q) >= 0) ff.emplace_back(freeIndex(p), freeIndex(q), -w);
        if (fixedIndex(q) >= 0) fc.emplace_back(freeIndex(p), fixedIndex(q), -w);
        ff.emplace_back(freeIndex(p), freeIndex(p), w);
      }
    }
  Eigen::SparseMatrix<double> Aff(free, free), Afc(free, fixed);
  Aff.setFromTriplets(ff.begin(), ff.end());
  Afc.setFromTriplets(fc.begin(), fc.end());
  EXPECT_LT((one.Aff - Aff).norm(), 1e-12 * Aff.norm());
  EXPECT_LT((one.Afc - Afc).norm(), 1e-12 * Afc.norm());
}

TEST(CotangentLaplacianBlocks, RejectsInconsistentIndexMaps) {
  const Mesh mesh = makeTube().character.mesh;
  const Eigen::Index n = mesh.vertexCount();
  Eigen::VectorXi freeIndex = Eigen::VectorXi::LinSpaced(n, 0, int(n) - 1);
  Eigen::VectorXi fixedIndex = Eigen::VectorXi::Constant(n, -1);
  fixedIndex(3) = 0;  // vertex 3 both free and fixed
  EXPECT_THROW(cotangentLaplacianBlocks(mesh.V, mesh.F, freeIndex, fixedIndex), Error);
  fixedIndex(3) = -1;
  freeIndex(4) = 3;  // free index 3 used twice
  EXPECT_THROW(cotangentLaplacianBlocks(mesh.V, mesh.F, freeIndex, fixedIndex), Error);
  EXPECT_THROW(cotangentLaplacianBlocks(mesh.V, mesh.F, freeIndex.head(5), fixedIndex), Error);
  Eigen::MatrixXi badF = mesh.F;
  badF(0, 0) = int(n);
  EXPECT_THROW(cotangentLaplacian(mesh.V, badF), Error);
}
