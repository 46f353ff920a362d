// The k-harmonic operators (geometry/polyharmonic.h) on a regular grid, where
// they are finite differences whose values on polynomials are known exactly,
// their algebraic properties on the tube, the lumped areas and splitBlocks.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "core_test_util.h"
#include "skinning/error.h"
#include "skinning/geometry/polyharmonic.h"
#include "skinning/synthetic.h"

using namespace skinning;

namespace {

// An n x n grid of spacing h in the z = 0 plane from (x0, y0), each square cut
// by its diagonal from (i, j) to (i+1, j+1). Vertex (i, j) is row i * n + j.
// On this grid the cotangent weights are 1 on the axis-aligned edges (two 45
// degree angles opposite) and 0 on the diagonals (two right angles), and the
// lumped area of an interior vertex is 6 (h^2 / 2) / 3 = h^2: -L f is h^2
// times the 5-point Laplacian of f, M^-1 L f the 5-point Laplacian itself.
struct Grid {
  int n;
  double h, x0, y0;
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  Grid(int n_, double h_, double x0_, double y0_) : n(n_), h(h_), x0(x0_), y0(y0_) {
    V.resize(n * n, 3);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) V.row(i * n + j) << x0 + h * i, y0 + h * j, 0.0;
    F.resize(2 * (n - 1) * (n - 1), 3);
    int f = 0;
    for (int i = 0; i + 1 < n; ++i)
      for (int j = 0; j + 1 < n; ++j) {
        const int a = i * n + j, b = (i + 1) * n + j, c = (i + 1) * n + j + 1, d = i * n + j + 1;
        F.row(f++) << a, b, c;
        F.row(f++) << a, c, d;
      }
  }
  // Rings of vertices between (i, j) and the boundary.
  int depth(int v) const {
    const int i = v / n, j = v % n;
    return std::min({i, j, n - 1 - i, n - 1 - j});
  }
};

}  // namespace

// The iterated 5-point Laplacian of x^(2k) + y^(2k) is 2 (2k)! exactly (a
// difference of order 2k of a polynomial of degree 2k), the value of the
// continuous Laplacian^k. So, at vertices k or more rings inside:
//   Q1 f = -L f              = -h^2 * 2 * 2!  = -4 h^2       (f = x^2 + y^2)
//   Q2 f = L M^-1 L f        =  h^2 * 2 * 4!  = 48 h^2       (f = x^4 + y^4)
//   Q3 f = -L M^-1 L M^-1 L f = -h^2 * 2 * 6! = -1440 h^2    (f = x^6 + y^6)
TEST(Polyharmonic, OperatorsOfOrderKAreTheIteratedLaplacianOnPolynomials) {
  const Grid grid(10, 0.5, -1.25, 0.5);
  const double factorial[] = {1, 1, 2, 6, 24, 120, 720};
  for (int k = 1; k <= 3; ++k) {
    SCOPED_TRACE("order " + std::to_string(k));
    int degenerate = -1;
    const Eigen::SparseMatrix<double> Q = polyharmonicMatrix(grid.V, grid.F, k, &degenerate);
    EXPECT_EQ(degenerate, 0);
    Eigen::VectorXd f(grid.V.rows());
    for (Eigen::Index v = 0; v < f.size(); ++v) f(v) = std::pow(grid.V(v, 0), 2 * k) + std::pow(grid.V(v, 1), 2 * k);
    const Eigen::VectorXd Qf = Q * f;
    const double expected = (k % 2 ? -1.0 : 1.0) * grid.h * grid.h * 2.0 * factorial[2 * k];
    int checked = 0;
    double worst = 0;
    for (int v = 0; v < grid.n * grid.n; ++v) {
      if (grid.depth(v) < k) continue;
      worst = std::max(worst, std::abs(Qf(v) - expected));
      ++checked;
    }
    EXPECT_EQ(checked, (grid.n - 2 * k) * (grid.n - 2 * k));
    EXPECT_LT(worst, 1e-9 * std::abs(expected)) << "expected " << expected;
    // A polynomial of lower degree is annihilated there: Laplacian^k of x^(2k-1) y is 0.
    Eigen::VectorXd g(grid.V.rows());
    for (Eigen::Index v = 0; v < g.size(); ++v) g(v) = std::pow(grid.V(v, 0), 2 * k - 1) * grid.V(v, 1);
    const Eigen::VectorXd Qg = Q * g;
    double largest = 0;
    for (int v = 0; v < grid.n * grid.n; ++v)
      if (grid.depth(v) >= k) largest = std::max(largest, std::abs(Qg(v)));
    EXPECT_LT(largest, 1e-9 * std::abs(expected));
  }
}

TEST(Polyharmonic, MatricesAreSymmetricPositiveSemidefiniteAndAnnihilateConstants) {
  const Mesh mesh = makeTube().character.mesh;
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss;
  for (int k = 1; k <= 3; ++k) {
    SCOPED_TRACE("order " + std::to_string(k));
    const Eigen::SparseMatrix<double> Q = polyharmonicMatrix(mesh.V, mesh.F, k);
    ASSERT_EQ(Q.rows(), mesh.vertexCount());
    ASSERT_EQ(Q.cols(), mesh.vertexCount());
    const Eigen::SparseMatrix<double> Qt = Q.transpose();
    EXPECT_EQ((Q - Qt).norm(), 0.0) << "exactly symmetric";
    const double scale = Q.coeffs().cwiseAbs().maxCoeff();
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(mesh.vertexCount());
    EXPECT_LT((Q * ones).cwiseAbs().maxCoeff(), 1e-12 * scale);
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd x(mesh.vertexCount());
      for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = gauss(rng);
      EXPECT_GT(x.dot(Q * x), 0.0) << "a non-constant function has positive energy";
    }
  }
  EXPECT_THROW(polyharmonicMatrix(mesh.V, mesh.F, 0), Error);
  EXPECT_THROW(polyharmonicMatrix(mesh.V, mesh.F, 4), Error);
}

TEST(Polyharmonic, LumpedAreasAreAThirdOfEachTriangle) {
  // The square fan: centre 0, corners (1,0), (0,1), (-1,0), (0,-1), four
  // triangles of area 1/2; vertex 5 in no triangle; a zero-area face (0,1,6)
  // with vertex 6 on the segment from 0 to 1.
  Eigen::MatrixXd V(7, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0, 5, 5, 5, 0.5, 0, 0;
  Eigen::MatrixXi F(5, 3);
  F << 0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1, 0, 1, 6;
  const Eigen::VectorXd a = lumpedVertexAreas(V, F);
  ASSERT_EQ(a.size(), 7);
  EXPECT_NEAR(a(0), 4 * 0.5 / 3, 1e-15);
  for (int c = 1; c <= 4; ++c) EXPECT_NEAR(a(c), 2 * 0.5 / 3, 1e-15) << c;
  EXPECT_EQ(a(5), 0.0);
  EXPECT_EQ(a(6), 0.0);
  EXPECT_NEAR(a.sum(), 2.0, 1e-15);  // the square's area
  // An isolated vertex does not divide by zero: its row of Q is zero, and Q is finite.
  const Eigen::MatrixXd Q = Eigen::MatrixXd(polyharmonicMatrix(V, F.topRows(4), 2));
  EXPECT_TRUE(Q.allFinite());
  EXPECT_EQ(Q.row(5).cwiseAbs().sum(), 0.0);
}

TEST(Polyharmonic, SplitBlocksAreTheSlicesOfTheMatrix) {
  const Mesh mesh = makeTube().character.mesh;
  const Eigen::SparseMatrix<double> Q = polyharmonicMatrix(mesh.V, mesh.F, 2);
  const Eigen::MatrixXd dense = Eigen::MatrixXd(Q);
  const Eigen::Index n = mesh.vertexCount();
  // Every fourth vertex fixed, every ninth left out, the rest free.
  const skinning::test::VertexSplit split = skinning::test::splitVertices(n, 4, 9);
  const std::vector<int> &freeVertices = split.freeVertices, &fixedVertices = split.fixedVertices;
  Eigen::SparseMatrix<double> Aff, Afc;
  splitBlocks(Q, split.freeIndex, split.fixedIndex, Aff, Afc);
  ASSERT_EQ(Aff.rows(), static_cast<Eigen::Index>(freeVertices.size()));
  ASSERT_EQ(Aff.cols(), static_cast<Eigen::Index>(freeVertices.size()));
  ASSERT_EQ(Afc.rows(), static_cast<Eigen::Index>(freeVertices.size()));
  ASSERT_EQ(Afc.cols(), static_cast<Eigen::Index>(fixedVertices.size()));
  const Eigen::MatrixXd ff = Eigen::MatrixXd(Aff), fc = Eigen::MatrixXd(Afc);
  double worst = 0;
  for (std::size_t a = 0; a < freeVertices.size(); ++a) {
    for (std::size_t b = 0; b < freeVertices.size(); ++b)
      worst = std::max(worst, std::abs(ff(a, b) - dense(freeVertices[a], freeVertices[b])));
    for (std::size_t c = 0; c < fixedVertices.size(); ++c)
      worst = std::max(worst, std::abs(fc(a, c) - dense(freeVertices[a], fixedVertices[c])));
  }
  EXPECT_EQ(worst, 0.0);
  EXPECT_GT(Afc.nonZeros(), 0);
  EXPECT_THROW(splitBlocks(Q, split.freeIndex.head(n - 1), split.fixedIndex.head(n - 1), Aff, Afc), Error);
}
