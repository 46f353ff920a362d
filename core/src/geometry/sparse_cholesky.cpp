#include "skinning/geometry/sparse_cholesky.h"

#include <cmath>

#include <Eigen/SparseCholesky>
#ifdef SKINNING_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

#include "skinning/error.h"

namespace skinning {

struct SparseCholesky::Impl {
#ifdef SKINNING_HAVE_CHOLMOD
  // Simplicial beats supernodal at these sizes with Debian's reference BLAS.
  Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>> solver;
#else
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
#endif
  Eigen::Index n = 0;
  bool factored = false;
};

SparseCholesky::SparseCholesky() : impl_(std::make_unique<Impl>()) {}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

void SparseCholesky::factor(const Eigen::SparseMatrix<double>& A, const std::string& what) {
  if (A.rows() != A.cols()) throw Error(what + ": matrix to factor is not square");
  impl_->factored = false;
  impl_->n = A.rows();
  if (A.rows() == 0) {
    impl_->factored = true;
    return;
  }
  impl_->solver.compute(A);
  if (impl_->solver.info() != Eigen::Success)
    throw Error(what + ": sparse Cholesky factorization failed (the matrix is singular or not positive definite)");
  // An LDL^T of an indefinite matrix can "succeed"; check the pivots.
#ifdef SKINNING_HAVE_CHOLMOD
  const bool positive = std::isfinite(impl_->solver.logDeterminant());  // NaN/-inf for a pivot <= 0
#else
  const auto D = impl_->solver.vectorD();
  const bool positive = (D.array() > 0).all() && D.allFinite();
#endif
  if (!positive)
    throw Error(what + ": sparse Cholesky factorization failed (the matrix is singular or not positive definite)");
  impl_->factored = true;
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& B) const {
  Eigen::MatrixXd X = B;
  solveInPlace(X);
  return X;
}

void SparseCholesky::solveInPlace(Eigen::MatrixXd& BX) const {
  if (!impl_->factored) throw Error("SparseCholesky::solve called before a successful factor()");
  if (BX.rows() != impl_->n) throw Error("SparseCholesky::solve: right-hand side has the wrong number of rows");
  if (impl_->n == 0) return;
  BX = impl_->solver.solve(BX);
}

Eigen::Index SparseCholesky::size() const { return impl_->n; }

std::string SparseCholesky::backend() {
#ifdef SKINNING_HAVE_CHOLMOD
  return "CHOLMOD simplicial LDL^T";
#else
  return "Eigen SimplicialLDLT";
#endif
}

}  // namespace skinning
