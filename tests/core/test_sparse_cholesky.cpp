#include <gtest/gtest.h>

#include "skinning/error.h"
#include "skinning/geometry/sparse_cholesky.h"

using skinning::SparseCholesky;

namespace {
Eigen::SparseMatrix<double> tridiagonal(int n, double diagonal, double offDiagonal) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, diagonal);
    if (i + 1 < n) {
      t.emplace_back(i, i + 1, offDiagonal);
      t.emplace_back(i + 1, i, offDiagonal);
    }
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}
}  // namespace

TEST(SparseCholesky, SolvesSeveralRightHandSidesOfAPositiveDefiniteSystem) {
  const auto A = tridiagonal(50, 4.0, -1.0);
  SparseCholesky solver;
  solver.factor(A, "test matrix");
  const Eigen::MatrixXd X = Eigen::MatrixXd::Random(50, 3);
  const Eigen::MatrixXd B = A * X;
  EXPECT_LT((solver.solve(B) - X).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(solver.size(), 50);
}

TEST(SparseCholesky, SingularMatrixIsAClearErrorNamingTheSystem) {
  // The 1D Laplacian with free ends: rows sum to zero, so it is singular.
  auto A = tridiagonal(20, 2.0, -1.0);
  A.coeffRef(0, 0) = 1.0;
  A.coeffRef(19, 19) = 1.0;
  SparseCholesky solver;
  try {
    solver.factor(A, "harmonic system");
    FAIL() << "expected an error";
  } catch (const skinning::Error& e) {
    EXPECT_NE(std::string(e.what()).find("harmonic system"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("factorization failed"), std::string::npos) << e.what();
  }
  EXPECT_THROW(solver.solve(Eigen::MatrixXd::Ones(20, 1)), skinning::Error);
}

TEST(SparseCholesky, IndefiniteMatrixIsRejected) {
  SparseCholesky solver;
  EXPECT_THROW(solver.factor(tridiagonal(10, -3.0, 1.0), "indefinite"), skinning::Error);
}

TEST(SparseCholesky, WrongRightHandSideSizeIsAnError) {
  SparseCholesky solver;
  solver.factor(tridiagonal(5, 3.0, 1.0));
  EXPECT_THROW(solver.solve(Eigen::MatrixXd::Ones(4, 1)), skinning::Error);
}
