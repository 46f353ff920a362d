#include "skinning/geometry/sparse_cholesky.h"

#include <cmath>
#include <new>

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
  double lnz = 0;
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
  const std::string size = std::to_string(A.rows()) + " x " + std::to_string(A.cols()) + " system with " +
                           std::to_string(A.nonZeros()) + " non-zeros";
  try {
#ifdef SKINNING_HAVE_CHOLMOD
    // Eigen's wrapper does not check CHOLMOD's status between the two phases (a
    // failed analysis leaves a null factor that factorize() dereferences): check
    // it here, and report it ourselves instead of CHOLMOD's printout.
    cholmod_common& common = impl_->solver.cholmod();
    common.print = 0;
    impl_->solver.analyzePattern(A);
    if (common.status == CHOLMOD_OUT_OF_MEMORY)
      throw Error(what + ": out of memory while analysing the " + size + " for factorization");
    if (common.status < 0)
      throw Error(what + ": CHOLMOD could not analyse the " + size + " (status " + std::to_string(common.status) + ")");
    impl_->solver.factorize(A);
    if (common.status == CHOLMOD_OUT_OF_MEMORY)
      throw Error(what + ": out of memory while factoring the " + size);
    if (common.status < 0)
      throw Error(what + ": CHOLMOD could not factor the " + size + " (status " + std::to_string(common.status) + ")");
#else
    impl_->solver.compute(A);
#endif
  } catch (const std::bad_alloc&) {
    throw Error(what + ": out of memory while factoring the " + size);
  }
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
#ifdef SKINNING_HAVE_CHOLMOD
  impl_->lnz = impl_->solver.cholmod().lnz;
#else
  impl_->lnz = static_cast<double>(impl_->solver.matrixL().nestedExpression().nonZeros());
#endif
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
  try {
    BX = impl_->solver.solve(BX);
  } catch (const std::bad_alloc&) {
    throw Error("sparse solve: out of memory for " + std::to_string(BX.cols()) + " right-hand sides of size " +
                std::to_string(BX.rows()));
  }
#ifdef SKINNING_HAVE_CHOLMOD
  if (impl_->solver.cholmod().status == CHOLMOD_OUT_OF_MEMORY)
    throw Error("sparse solve: out of memory for " + std::to_string(BX.cols()) + " right-hand sides of size " +
                std::to_string(BX.rows()));
#endif
}

Eigen::Index SparseCholesky::size() const { return impl_->n; }

double SparseCholesky::factorNonZeros() const { return impl_->lnz; }

std::string SparseCholesky::backend() {
#ifdef SKINNING_HAVE_CHOLMOD
  return "CHOLMOD simplicial LDL^T";
#else
  return "Eigen SimplicialLDLT";
#endif
}

}  // namespace skinning
