// The tetrahedral cotangent Laplacian and lumped mass (geometry/tet_laplacian.h)
// against the linear finite element stiffness computed here from the basis
// gradients, on linear functions of a jittered grid, and the TetGen wrapper
// (geometry/tetrahedralize.h) on a cube.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include <Eigen/Dense>

#include "skinning/error.h"
#include "skinning/geometry/tet_laplacian.h"
#include "skinning/geometry/tetrahedralize.h"

using namespace skinning;

namespace {

// An n^3 grid of cubes of side h from the origin, each cut into the 6
// tetrahedra around its diagonal from (0,0,0) to (1,1,1) (Kuhn's subdivision,
// conforming between cubes). Vertex (i, j, k) is row (i * (n+1) + j) * (n+1) + k.
struct TetGrid {
  int n;
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  std::vector<bool> boundary;
  TetGrid(int n_, double h) : n(n_) {
    const int m = n + 1;
    V.resize(m * m * m, 3);
    boundary.assign(static_cast<std::size_t>(m * m * m), false);
    auto id = [m](int i, int j, int k) { return (i * m + j) * m + k; };
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j)
        for (int k = 0; k < m; ++k) {
          V.row(id(i, j, k)) << h * i, h * j, h * k;
          boundary[static_cast<std::size_t>(id(i, j, k))] = i == 0 || j == 0 || k == 0 || i == n || j == n || k == n;
        }
    // The 6 monotone paths from corner 000 to 111, one tetrahedron each.
    const int paths[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    T.resize(6 * n * n * n, 4);
    int t = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          for (const auto& path : paths) {
            int c[3] = {i, j, k};
            T(t, 0) = id(c[0], c[1], c[2]);
            for (int s = 0; s < 3; ++s) {
              ++c[path[s]];
              T(t, s + 1) = id(c[0], c[1], c[2]);
            }
            ++t;
          }
  }
};

// -volume * grad(phi_i) . grad(phi_j), the P1 stiffness, from the inverse of
// the edge matrix (the gradients of the barycentric coordinates).
Eigen::Matrix4d elementStiffness(const Eigen::Matrix<double, 4, 3>& P) {
  Eigen::Matrix3d E;
  for (int r = 0; r < 3; ++r) E.row(r) = P.row(r + 1) - P.row(0);
  const Eigen::Matrix3d G = E.inverse();  // column r: grad of phi_{r+1}
  Eigen::Matrix<double, 3, 4> grads;
  grads.col(0) = -(G.col(0) + G.col(1) + G.col(2));
  grads.rightCols(3) = G;
  const double volume = std::abs(E.determinant()) / 6.0;
  return -volume * grads.transpose() * grads;
}

}  // namespace

TEST(TetLaplacian, OneTetrahedronEqualsTheFiniteElementStiffness) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix<double, 4, 3> P;
    for (int i = 0; i < 4; ++i)
      for (int c = 0; c < 3; ++c) P(i, c) = coordinate(random);
    Eigen::MatrixXd V = P;
    Eigen::MatrixXi T(1, 4);
    T << 0, 1, 2, 3;
    if (trial % 2) T << 1, 0, 2, 3;  // either orientation
    int degenerate = -1;
    const Eigen::MatrixXd L = Eigen::MatrixXd(tetCotangentLaplacian(V, T, &degenerate));
    EXPECT_EQ(degenerate, 0);
    const Eigen::Matrix4d expected = elementStiffness(P);
    EXPECT_LT((L - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.cwiseAbs().maxCoeff()) << trial;
    Eigen::Matrix3d E;
    for (int r = 0; r < 3; ++r) E.row(r) = P.row(r + 1) - P.row(0);
    const Eigen::VectorXd mass = lumpedVertexVolumes(V, T);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(mass(i), std::abs(E.determinant()) / 24.0, 1e-15);
  }
}

TEST(TetLaplacian, ReproducesLinearFunctionsAndTheVolume) {
  TetGrid grid(5, 0.2);
  // Jitter the interior vertices (by at most 0.15 h: no tetrahedron inverts).
  std::mt19937 random(3);
  std::uniform_real_distribution<double> jitter(-0.03, 0.03);
  for (Eigen::Index v = 0; v < grid.V.rows(); ++v)
    if (!grid.boundary[static_cast<std::size_t>(v)])
      for (int c = 0; c < 3; ++c) grid.V(v, c) += jitter(random);
  int degenerate = -1;
  const Eigen::SparseMatrix<double> L = tetCotangentLaplacian(grid.V, grid.T, &degenerate);
  EXPECT_EQ(degenerate, 0);
  const Eigen::MatrixXd dense = Eigen::MatrixXd(L);
  EXPECT_LT((dense - dense.transpose()).cwiseAbs().maxCoeff(), 1e-14);
  // A linear function x -> a . x + b.
  const Eigen::Vector3d a(0.7, -1.3, 2.1);
  const Eigen::VectorXd f = (grid.V * a).array() + 0.4;
  const Eigen::VectorXd Lf = L * f;
  double interior = 0, boundaryLargest = 0;
  for (Eigen::Index v = 0; v < grid.V.rows(); ++v) {
    if (grid.boundary[static_cast<std::size_t>(v)])
      boundaryLargest = std::max(boundaryLargest, std::abs(Lf(v)));
    else
      interior = std::max(interior, std::abs(Lf(v)));
  }
  EXPECT_LT(interior, 1e-13);
  EXPECT_GT(boundaryLargest, 1e-3);  // the boundary flux of a linear function is not zero
  EXPECT_LT((L * Eigen::VectorXd::Ones(grid.V.rows())).cwiseAbs().maxCoeff(), 1e-13);
  // Negative semi-definite: the energy of the linear function is -f^T L f = |a|^2 volume.
  EXPECT_NEAR(-f.dot(Lf), a.squaredNorm() * 1.0, 1e-12);
  EXPECT_NEAR(lumpedVertexVolumes(grid.V, grid.T).sum(), 1.0, 1e-13);
}

TEST(TetLaplacian, SkipsDegenerateTetrahedraAndChecksIndices) {
  Eigen::MatrixXd V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 0;
  Eigen::MatrixXi T(2, 4);
  T << 0, 1, 2, 3,  //
      0, 1, 2, 4;   // flat: all four in z = 0
  int degenerate = 0;
  const Eigen::SparseMatrix<double> L = tetCotangentLaplacian(V, T, &degenerate);
  EXPECT_EQ(degenerate, 1);
  EXPECT_EQ(Eigen::MatrixXd(L).row(4).cwiseAbs().sum(), 0.0);
  EXPECT_NEAR(lumpedVertexVolumes(V, T).sum(), 1.0 / 6.0, 1e-15);
  EXPECT_EQ(lumpedVertexVolumes(V, T)(4), 0.0);
  Eigen::MatrixXi bad(1, 4);
  bad << 0, 1, 2, 5;
  EXPECT_THROW(tetCotangentLaplacian(V, bad), Error);
  EXPECT_THROW(lumpedVertexVolumes(V, Eigen::MatrixXi::Zero(1, 3)), Error);
}

namespace {

// The unit cube's surface (8 vertices, 12 outward triangles), shifted by `offset`.
void cubeSurface(const Eigen::RowVector3d& offset, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  V.resize(8, 3);
  for (int i = 0; i < 8; ++i) V.row(i) << (i & 1), (i >> 1) & 1, (i >> 2) & 1;
  V.rowwise() += offset;
  F.resize(12, 3);
  F << 0, 2, 1, 1, 2, 3,  // z = 0
      4, 5, 6, 5, 7, 6,   // z = 1
      0, 1, 4, 1, 5, 4,   // y = 0
      2, 6, 3, 3, 6, 7,   // y = 1
      0, 4, 2, 2, 4, 6,   // x = 0
      1, 3, 5, 3, 7, 5;   // x = 1
}

}  // namespace

TEST(Tetrahedralize, FillsTheCubeKeepingItsVerticesFacesAndPoints) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  cubeSurface(Eigen::RowVector3d::Zero(), V, F);
  Eigen::MatrixXd points(3, 3);
  points << 0.5, 0.5, 0.2, 0.5, 0.5, 0.5, 0.5, 0.5, 0.8;
  TetrahedralizeOptions options;
  options.maxTetVolume = 0.01;
  const TetMesh mesh = tetrahedralizeSurface(V, F, points, options);
  ASSERT_GE(mesh.V.rows(), 11);
  EXPECT_EQ(mesh.V.topRows(8), V);
  EXPECT_EQ(mesh.V.middleRows(8, 3), points);
  EXPECT_NEAR(lumpedVertexVolumes(mesh.V, mesh.T).sum(), 1.0, 1e-12);
  // With the surface kept (-Y) TetGen adds no point that would encroach on a
  // surface triangle, so the 8-vertex cube gets no point of its own: at least
  // the 3 given points split it into more than the 5 or 6 tetrahedra of a cube.
  EXPECT_GE(mesh.T.rows(), 8);
  // Every surface triangle is a face of a tetrahedron, every point a vertex.
  std::set<std::set<int>> faces;
  std::set<int> used;
  for (Eigen::Index t = 0; t < mesh.T.rows(); ++t)
    for (int skip = 0; skip < 4; ++skip) {
      std::set<int> face;
      for (int c = 0; c < 4; ++c)
        if (c != skip) face.insert(mesh.T(t, c));
      faces.insert(face);
      used.insert(mesh.T(t, skip));
    }
  for (Eigen::Index f = 0; f < F.rows(); ++f) EXPECT_TRUE(faces.count({F(f, 0), F(f, 1), F(f, 2)})) << f;
  for (int p = 8; p < 11; ++p) EXPECT_TRUE(used.count(p)) << p;
  // No vertex outside the cube.
  EXPECT_GE(mesh.V.minCoeff(), -1e-12);
  EXPECT_LE(mesh.V.maxCoeff(), 1 + 1e-12);
}

TEST(Tetrahedralize, RejectsIntersectingSurfacesWithTetGensMessage) {
  Eigen::MatrixXd A, B;
  Eigen::MatrixXi FA, FB;
  cubeSurface(Eigen::RowVector3d::Zero(), A, FA);
  cubeSurface(Eigen::RowVector3d(0.5, 0.3, 0.2), B, FB);
  Eigen::MatrixXd V(16, 3);
  V << A, B;
  Eigen::MatrixXi F(24, 3);
  F << FA, (FB.array() + 8).matrix();
  try {
    tetrahedralizeSurface(V, F, Eigen::MatrixXd(0, 3));
    FAIL() << "intersecting cubes were accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("TetGen failed"), std::string::npos) << e.what();
  }
  EXPECT_THROW(tetrahedralizeSurface(V, Eigen::MatrixXi(0, 3), Eigen::MatrixXd(0, 3)), Error);
  TetrahedralizeOptions negative;
  negative.maxTetVolume = -1;
  EXPECT_THROW(tetrahedralizeSurface(A, FA, Eigen::MatrixXd(0, 3), negative), Error);
}

TEST(Tetrahedralize, CancelsWhileTetGenRuns) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  cubeSurface(Eigen::RowVector3d::Zero(), V, F);
  TetrahedralizeOptions fine;
  fine.maxTetVolume = 1e-7;  // ~10 million tetrahedra: seconds of work, stopped at once
  EXPECT_THROW(tetrahedralizeSurface(V, F, Eigen::MatrixXd(0, 3), fine, [] { return false; }), Cancelled);
}
