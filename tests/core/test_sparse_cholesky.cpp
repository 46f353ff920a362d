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

#ifdef SKINNING_HAVE_CHOLMOD
#include <SuiteSparse_config.h>

namespace {
// CHOLMOD allocates through SuiteSparse_config.malloc_func: refuse every block
// above a size, as an exhausted address space (ulimit -v) would.
std::size_t gLargestAllowed = 0;
void* limitedMalloc(std::size_t size) { return size > gLargestAllowed ? nullptr : std::malloc(size); }

// 2D grid Laplacian plus identity: n*n unknowns, positive definite, with fill-in.
Eigen::SparseMatrix<double> grid(int n) {
  std::vector<Eigen::Triplet<double>> t;
  auto id = [n](int i, int j) { return i * n + j; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      t.emplace_back(id(i, j), id(i, j), 5.0);
      if (i + 1 < n) t.emplace_back(id(i, j), id(i + 1, j), -1.0), t.emplace_back(id(i + 1, j), id(i, j), -1.0);
      if (j + 1 < n) t.emplace_back(id(i, j), id(i, j + 1), -1.0), t.emplace_back(id(i, j + 1), id(i, j), -1.0);
    }
  Eigen::SparseMatrix<double> A(n * n, n * n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}
}  // namespace

// Was: "CHOLMOD error: out of memory", then SIGSEGV in Eigen's wrapper.
TEST(SparseCholesky, OutOfMemoryInTheFactorizationIsAnErrorNamingTheSystemAndItsSize) {
  const auto A = grid(120);  // 14 400 unknowns
  auto* const original = SuiteSparse_config.malloc_func;
  for (std::size_t limit : {std::size_t(1) << 12, std::size_t(1) << 17}) {  // fails in analysis, then in factoring
    gLargestAllowed = limit;
    SuiteSparse_config.malloc_func = limitedMalloc;
    std::string message;
    try {
      SparseCholesky solver;
      solver.factor(A, "grid system");
    } catch (const skinning::Error& e) {
      message = e.what();
    }
    SuiteSparse_config.malloc_func = original;
    EXPECT_NE(message.find("grid system: out of memory while"), std::string::npos) << limit << ": " << message;
    EXPECT_NE(message.find("14400 x 14400 system"), std::string::npos) << message;
  }
  SparseCholesky solver;  // and the solver works again once memory is back
  solver.factor(A, "grid system");
  const Eigen::VectorXd x = Eigen::VectorXd::Ones(A.rows());
  EXPECT_LT((solver.solve(A * x) - x).cwiseAbs().maxCoeff(), 1e-10);
}
#endif

TEST(SparseCholesky, ReportsItsOrderingAndFactorNonZeros) {
  // A tridiagonal matrix has no fill: its factor holds the diagonal and the
  // sub-diagonal (2n - 1 entries), and AMD's fill is so low that CHOLMOD tries
  // no other ordering.
  const int n = 2000;
  SparseCholesky solver;
  solver.factor(tridiagonal(n, 4.0, -1.0), "test matrix");
  EXPECT_EQ(solver.factorNonZeros(), 2.0 * n - 1);
  EXPECT_EQ(solver.ordering(), SparseCholesky::backend().rfind("CHOLMOD", 0) == 0 ? "AMD" : "Eigen AMD");
  EXPECT_FALSE(solver.triedNestedDissection());
  EXPECT_GE(solver.analysisMilliseconds(), 0.0);
  EXPECT_GT(solver.analysisMilliseconds() + solver.numericMilliseconds(), 0.0);
}
