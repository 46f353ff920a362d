#include "skinning/geometry/sparse_cholesky.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <new>
#include <utility>
#include <vector>

#include <Eigen/SparseCholesky>
#ifdef SKINNING_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

#include "skinning/error.h"
#include "skinning/huge_pages.h"
#include "skinning/parallel.h"

namespace skinning {

#ifdef SKINNING_HAVE_CHOLMOD
namespace {

// Eigen's CHOLMOD wrappers keep the factor to themselves; these expose it to
// the solve below.
template <class Base>
struct Exposed : Base {
  cholmod_factor* factor() { return this->m_cholmodFactor; }
};
using Simplicial = Exposed<Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>>>;
using Supernodal = Exposed<Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>>>;

// X = A^-1 B for C columns at once (C <= 8: one 64-byte line per row), over a simplicial CHOLMOD factor
// of P A P^T: L D L^T (is_ll false; D on L's diagonal) or L L^T. Column j of L
// holds Lx[Lp[j] .. Lp[j] + Lnz[j]), the diagonal first. The right-hand sides
// are interleaved (C values per row), so one pass over L serves all of them:
// a solve streams the factor twice (forward, backward) whatever C is, where
// cholmod_solve streams it per column. Serial, so the result does not depend
// on the thread count.
template <int C>
void solveColumns(const cholmod_factor& L, Eigen::MatrixXd& BX, Eigen::Index first, std::vector<double>& y) {
  const Eigen::Index n = static_cast<Eigen::Index>(L.n);
  const int* Lp = static_cast<const int*>(L.p);
  const int* Li = static_cast<const int*>(L.i);
  const int* Lnz = static_cast<const int*>(L.nz);
  const int* perm = static_cast<const int*>(L.Perm);
  const double* Lx = static_cast<const double*>(L.x);
  const bool ll = L.is_ll != 0;
  const std::size_t size = static_cast<std::size_t>(C * n);
  if (y.capacity() < size) {
    std::vector<double>().swap(y);
    y.reserve(size);
    adviseHugePages(y.data(), size * sizeof(double));
  }
  y.resize(size);
  for (Eigen::Index k = 0; k < n; ++k)
    for (int c = 0; c < C; ++c) y[C * k + c] = BX(perm ? perm[k] : k, first + c);
  // Forward: L z = P b.
  for (Eigen::Index j = 0; j < n; ++j) {
    const int p0 = Lp[j], p1 = Lp[j] + Lnz[j];
    double v[C];
    for (int c = 0; c < C; ++c) v[c] = ll ? (y[C * j + c] /= Lx[p0]) : y[C * j + c];
    for (int p = p0 + 1; p < p1; ++p) {
      double* t = y.data() + static_cast<std::ptrdiff_t>(C) * Li[p];
      const double l = Lx[p];
      for (int c = 0; c < C; ++c) t[c] -= l * v[c];
    }
  }
  // D (LDL^T only), then backward: L^T x = z.
  if (!ll)
    for (Eigen::Index j = 0; j < n; ++j) {
      const double d = Lx[Lp[j]];
      for (int c = 0; c < C; ++c) y[C * j + c] /= d;
    }
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    const int p0 = Lp[j], p1 = Lp[j] + Lnz[j];
    double v[C];
    for (int c = 0; c < C; ++c) v[c] = y[C * j + c];
    for (int p = p0 + 1; p < p1; ++p) {
      const double* t = y.data() + static_cast<std::ptrdiff_t>(C) * Li[p];
      const double l = Lx[p];
      for (int c = 0; c < C; ++c) v[c] -= l * t[c];
    }
    for (int c = 0; c < C; ++c) y[C * j + c] = ll ? v[c] / Lx[p0] : v[c];
  }
  for (Eigen::Index k = 0; k < n; ++k)
    for (int c = 0; c < C; ++c) BX(perm ? perm[k] : k, first + c) = y[C * k + c];
}

// CHOLMOD allocates the factor (up to a gigabyte at a million unknowns)
// through SuiteSparse's hooks: when loading core, let them use huge pages
// (huge_pages.h), unless the host has installed hooks of its own (all four are
// replaced together or none).
const bool kHugePageHooks = [] {
  if (SuiteSparse_config.malloc_func == static_cast<void* (*)(std::size_t)>(std::malloc) &&
      SuiteSparse_config.calloc_func == static_cast<void* (*)(std::size_t, std::size_t)>(std::calloc) &&
      SuiteSparse_config.realloc_func == static_cast<void* (*)(void*, std::size_t)>(std::realloc) &&
      SuiteSparse_config.free_func == static_cast<void (*)(void*)>(std::free)) {
    SuiteSparse_config.malloc_func = hugePageMalloc;
    SuiteSparse_config.calloc_func = hugePageCalloc;
    SuiteSparse_config.realloc_func = hugePageRealloc;
    SuiteSparse_config.free_func = hugePageFree;
  }
  return true;
}();

// CHOLMOD's name of an ordering method (Common->method[i].ordering).
std::string orderingName(int ordering) {
  const std::pair<int, const char*> names[] = {
      {CHOLMOD_AMD, "AMD"}, {CHOLMOD_METIS, "METIS"}, {CHOLMOD_NESDIS, "NESDIS"}, {CHOLMOD_NATURAL, "natural"}};
  for (const auto& [code, name] : names)
    if (code == ordering) return name;
  return "CHOLMOD ordering " + std::to_string(ordering);
}

}  // namespace
#endif

struct SparseCholesky::Impl {
#ifdef SKINNING_HAVE_CHOLMOD
  // Simplicial LDL^T up to kSupernodalFrom unknowns (faster there, and with
  // Debian's reference BLAS); supernodal LL^T above, where the dense kernels of
  // an optimized BLAS (libopenblas0-pthread, installed by ./run) win by 2-3x.
  // The supernodal factor is then converted to a simplicial one for the solve.
  static constexpr Eigen::Index kSupernodalFrom = 150000;
  Simplicial simplicial;
  Supernodal supernodal;
  bool super = false;
  cholmod_common& common() { return super ? supernodal.cholmod() : simplicial.cholmod(); }
  cholmod_factor* factor() { return super ? supernodal.factor() : simplicial.factor(); }
#else
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
#endif
  Eigen::Index n = 0;
  double lnz = 0;
  std::string ordering;
  bool triedNestedDissection = false;
  double analysisMs = 0, numericMs = 0;
  bool factored = false;
  std::mutex workspaceMutex;
  std::vector<std::vector<double>> workspace;  // per column group of a solve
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
    impl_->super = A.rows() >= Impl::kSupernodalFrom;
    cholmod_common& common = impl_->common();
    common.print = 0;
    // The factor is never modified (no updates or downdates): allocate each column
    // of a simplicial L at its exact count instead of with 20% + 5 entries of room
    // to grow. Less memory to touch at the factorization and to stream per solve;
    // the values, and every solve's result, are the same.
    common.grow0 = 0;
    common.grow2 = 0;
    using Clock = std::chrono::steady_clock;
    auto run = [&](auto& solver) {
      const auto start = Clock::now();
      solver.analyzePattern(A);
      const auto analysed = Clock::now();
      impl_->analysisMs = std::chrono::duration<double, std::milli>(analysed - start).count();
      if (common.status == CHOLMOD_OUT_OF_MEMORY)
        throw Error(what + ": out of memory while analysing the " + size + " for factorization");
      if (common.status < 0)
        throw Error(what + ": CHOLMOD could not analyse the " + size + " (status " + std::to_string(common.status) +
                    ")");
      impl_->triedNestedDissection = common.called_nd != 0;
      impl_->ordering = orderingName(common.method[common.selected].ordering);
      solver.factorize(A);
      impl_->numericMs = std::chrono::duration<double, std::milli>(Clock::now() - analysed).count();
      if (common.status == CHOLMOD_OUT_OF_MEMORY) throw Error(what + ": out of memory while factoring the " + size);
      if (common.status < 0)
        throw Error(what + ": CHOLMOD could not factor the " + size + " (status " + std::to_string(common.status) +
                    ")");
    };
    if (impl_->super)
      run(impl_->supernodal);
    else
      run(impl_->simplicial);
#else
    const auto start = std::chrono::steady_clock::now();
    impl_->solver.compute(A);
    impl_->ordering = "Eigen AMD";
    impl_->analysisMs = 0;
    impl_->numericMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
#endif
  } catch (const std::bad_alloc&) {
    throw Error(what + ": out of memory while factoring the " + size);
  }
#ifdef SKINNING_HAVE_CHOLMOD
  const bool success =
      impl_->super ? impl_->supernodal.info() == Eigen::Success : impl_->simplicial.info() == Eigen::Success;
  if (!success)
    throw Error(what + ": sparse Cholesky factorization failed (the matrix is singular or not positive definite)");
  // An LDL^T of an indefinite matrix can "succeed"; check the pivots.
  const bool positive = std::isfinite(impl_->super ? impl_->supernodal.logDeterminant()
                                                   : impl_->simplicial.logDeterminant());  // NaN/-inf for a pivot <= 0
  if (positive && impl_->super) {
    // To simplicial LL^T, packed, for solveColumns (one pass over L per 8 columns).
    if (!cholmod_change_factor(CHOLMOD_REAL, 1, 0, 1, 1, impl_->factor(), &impl_->common()))
      throw Error(what + ": out of memory while converting the factor of the " + size);
  }
#else
  if (impl_->solver.info() != Eigen::Success)
    throw Error(what + ": sparse Cholesky factorization failed (the matrix is singular or not positive definite)");
  const auto D = impl_->solver.vectorD();
  const bool positive = (D.array() > 0).all() && D.allFinite();
#endif
  if (!positive)
    throw Error(what + ": sparse Cholesky factorization failed (the matrix is singular or not positive definite)");
#ifdef SKINNING_HAVE_CHOLMOD
  impl_->lnz = impl_->common().lnz;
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
#ifdef SKINNING_HAVE_CHOLMOD
  try {
    // Groups of up to 8 columns; the groups in parallel (each is serial inside,
    // so the result is the same for any thread count).
    const cholmod_factor& L = *impl_->factor();
    const Eigen::Index groups = (BX.cols() + 7) / 8;
    // Work arrays kept between solves (a frame's solve should not pay for fresh
    // pages): one per group; the lock makes concurrent solves on one object wait.
    std::lock_guard<std::mutex> lock(impl_->workspaceMutex);
    if (impl_->workspace.size() < static_cast<std::size_t>(groups)) impl_->workspace.resize(groups);
    parallelFor(groups, 1, [&](std::int64_t g0, std::int64_t g1) {
      for (std::int64_t g = g0; g < g1; ++g) {
        std::vector<double>& y = impl_->workspace[static_cast<std::size_t>(g)];
        const Eigen::Index first = 8 * g;
        switch (std::min<Eigen::Index>(8, BX.cols() - first)) {
          case 1:
            solveColumns<1>(L, BX, first, y);
            break;
          case 2:
            solveColumns<2>(L, BX, first, y);
            break;
          case 3:
            solveColumns<3>(L, BX, first, y);
            break;
          case 4:
            solveColumns<4>(L, BX, first, y);
            break;
          case 5:
            solveColumns<5>(L, BX, first, y);
            break;
          case 6:
            solveColumns<6>(L, BX, first, y);
            break;
          case 7:
            solveColumns<7>(L, BX, first, y);
            break;
          default:
            solveColumns<8>(L, BX, first, y);
            break;
        }
      }
    });
  } catch (const std::bad_alloc&) {
    throw Error("sparse solve: out of memory for " + std::to_string(BX.cols()) + " right-hand sides of size " +
                std::to_string(BX.rows()));
  }
#else
  try {
    BX = impl_->solver.solve(BX);
  } catch (const std::bad_alloc&) {
    throw Error("sparse solve: out of memory for " + std::to_string(BX.cols()) + " right-hand sides of size " +
                std::to_string(BX.rows()));
  }
#endif
}

Eigen::Index SparseCholesky::size() const { return impl_->n; }

double SparseCholesky::factorNonZeros() const { return impl_->lnz; }
std::string SparseCholesky::ordering() const { return impl_->ordering; }
bool SparseCholesky::triedNestedDissection() const { return impl_->triedNestedDissection; }
double SparseCholesky::analysisMilliseconds() const { return impl_->analysisMs; }
double SparseCholesky::numericMilliseconds() const { return impl_->numericMs; }

std::string SparseCholesky::backend() {
#ifdef SKINNING_HAVE_CHOLMOD
  return "CHOLMOD (simplicial LDL^T, supernodal LL^T from " + std::to_string(Impl::kSupernodalFrom) + " unknowns)";
#else
  return "Eigen SimplicialLDLT";
#endif
}

}  // namespace skinning
