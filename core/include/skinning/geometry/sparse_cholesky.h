#pragma once
// Sparse symmetric positive-definite solves: factor once, back-substitute many
// times. Uses CHOLMOD (SuiteSparse) through Eigen when available, Eigen's own
// SimplicialLDLT otherwise; both with a fill-reducing ordering.
#include <memory>
#include <string>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace skinning {

class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;

  // Factors the symmetric positive-definite A (n x n; the full matrix, not just a
  // triangle). Throws Error naming `what` if the factorization fails (A singular
  // or not positive definite).
  void factor(const Eigen::SparseMatrix<double>& A, const std::string& what = "sparse matrix");
  // X = A^-1 B for B n x m. Requires factor().
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;
  void solveInPlace(Eigen::MatrixXd& BX) const;

  Eigen::Index size() const;
  // Non-zeros of the factor L (after factor()): what a solve streams, twice.
  double factorNonZeros() const;
  // The last factor(): the fill-reducing ordering it used ("AMD", "METIS",
  // "NESDIS", "natural"; "Eigen AMD" without CHOLMOD), whether the analysis also
  // tried a nested dissection (METIS) ordering, and the milliseconds of the
  // symbolic analysis (ordering included) and of the numeric factorization.
  std::string ordering() const;
  bool triedNestedDissection() const;
  double analysisMilliseconds() const;
  double numericMilliseconds() const;
  // "CHOLMOD simplicial LDL^T" or "Eigen SimplicialLDLT".
  static std::string backend();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skinning
