#include "skinning/geometry/face_rotations.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Eigenvalues>

#include "skinning/error.h"
#include "skinning/geometry/simd.h"
#include "skinning/parallel.h"

namespace skinning {
namespace {

// Unique entries of a symmetric 4 x 4 matrix in (x, y, z, w) coefficient order:
// xx xy xz xw yy yz yw zz zw ww, padded to 12 doubles for the blend kernel.
constexpr int kUnique = 10;
constexpr int kRow = 12;

constexpr int kMaxIterations = 64;
constexpr int kSquareEvery = 3;
constexpr double kConvergedStep2 = 1e-28;  // squared sine of the last step's angle

// Power iteration on the 4 x 4 row-major A (overwritten by its normalized
// powers). x: start on input (non-zero), eigenvector (not normalized) on output.
// Returns the number of products, or -1 if it did not converge.
//
// The iterate is not normalized every step: the next product only waits for the
// previous one (a short chain of multiply-adds), while the convergence test --
// the part of y orthogonal to x, relative to |y| -- runs beside it. A's largest
// eigenvalue is at most trace(A) <= 3 (three vertices' weights of sum 1), so
// between the normalizations at each squaring the iterate cannot overflow.
inline int powerIterate(double A[16], double x[4]) {
  for (int it = 1; it <= kMaxIterations; ++it) {
    double y[4];
    for (int r = 0; r < 4; ++r)
      y[r] = A[4 * r] * x[0] + A[4 * r + 1] * x[1] + A[4 * r + 2] * x[2] + A[4 * r + 3] * x[3];
    const double xx = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
    const double xy = x[0] * y[0] + x[1] * y[1] + x[2] * y[2] + x[3] * y[3];
    const double yy = y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3];
    if (!(yy > 1e-200 * xx)) return -1;  // start orthogonal to the range: let the fallback decide
    const double c = xy / xx;
    double orthogonal2 = 0;
    for (int k = 0; k < 4; ++k) {
      const double e = y[k] - c * x[k];
      orthogonal2 += e * e;
      x[k] = y[k];
    }
    if (orthogonal2 <= kConvergedStep2 * yy) return it;
    if (it % kSquareEvery == 0) {
      // A <- A^2 / trace(A^2): squares the convergence ratio lambda_2 / lambda_1.
      double S[16];
      double trace = 0;
      for (int r = 0; r < 4; ++r)
        for (int c2 = r; c2 < 4; ++c2) {
          const double v =
              A[4 * r] * A[c2] + A[4 * r + 1] * A[4 + c2] + A[4 * r + 2] * A[8 + c2] + A[4 * r + 3] * A[12 + c2];
          S[4 * r + c2] = S[4 * c2 + r] = v;
          if (r == c2) trace += v;
        }
      if (!(trace > 1e-300)) return -1;
      const double s = 1.0 / trace;
      for (int k = 0; k < 16; ++k) A[k] = S[k] * s;
      const double n = 1.0 / std::sqrt(yy);
      for (int k = 0; k < 4; ++k) x[k] *= n;
    }
  }
  return -1;
}

inline void unpack(const double m[kUnique], double A[16]) {
  A[0] = m[0], A[1] = A[4] = m[1], A[2] = A[8] = m[2], A[3] = A[12] = m[3];
  A[5] = m[4], A[6] = A[9] = m[5], A[7] = A[13] = m[6];
  A[10] = m[7], A[11] = A[14] = m[8];
  A[15] = m[9];
}

// Power iteration converges to the eigenvector of the largest eigenvalue unless
// the start is orthogonal to it (then to another one). A certificate that the
// result is the largest: its Rayleigh quotient is at least half the trace, so
// no other eigenvalue (they are >= 0 and sum to the rest of the trace) exceeds
// it. Faces with widely disagreeing bone rotations may fail this and take the
// fallback.
inline bool certified(const double m[kUnique], const double x[4]) {
  double A[16];
  unpack(m, A);
  double xMx = 0, xx = 0;
  for (int r = 0; r < 4; ++r) {
    const double y = A[4 * r] * x[0] + A[4 * r + 1] * x[1] + A[4 * r + 2] * x[2] + A[4 * r + 3] * x[3];
    xMx += x[r] * y;
    xx += x[r] * x[r];
  }
  const double trace = m[0] + m[4] + m[7] + m[9];
  return xMx >= 0.5 * trace * xx;
}

// Fallback: the full symmetric eigen-decomposition.
inline void eigenSolve(const double m[kUnique], double x[4]) {
  double A[16];
  unpack(m, A);
  const Eigen::Matrix4d M = Eigen::Map<const Eigen::Matrix4d>(A);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(M);
  const Eigen::Vector4d v = solver.eigenvectors().col(3);
  for (int c = 0; c < 4; ++c) x[c] = v[c];
}

struct FaceStats {
  long long iterations = 0;
  int fallbacks = 0;
  FaceStats& operator+=(const FaceStats& o) {
    iterations += o.iterations;
    fallbacks += o.fallbacks;
    return *this;
  }
};

SKINNING_SIMD_CLONES
FaceStats faceKernel(Eigen::Index begin, Eigen::Index end, Eigen::Index faces, const int* F /* column-major #F x 3 */,
                     const double* vertexTable, const double* boneQuaternions /* 4 K */, const int* dominant,
                     const unsigned char* single, double* out /* 4 #F */) {
  FaceStats stats;
  for (Eigen::Index f = begin; f < end; ++f) {
    if (single[f]) {  // one bone: its rotation, exactly
      const double* q = boneQuaternions + 4 * dominant[f];
      const double s = q[3] < 0 ? -1.0 : 1.0;
      for (int k = 0; k < 4; ++k) out[4 * f + k] = s * q[k];
      continue;
    }
    const double* a = vertexTable + kRow * static_cast<std::ptrdiff_t>(F[f]);
    const double* b = vertexTable + kRow * static_cast<std::ptrdiff_t>(F[faces + f]);
    const double* c = vertexTable + kRow * static_cast<std::ptrdiff_t>(F[2 * faces + f]);
    double m[kRow];
    SKINNING_STORE4(m, SKINNING_LOAD4(a) + SKINNING_LOAD4(b) + SKINNING_LOAD4(c));
    SKINNING_STORE4(m + 4, SKINNING_LOAD4(a + 4) + SKINNING_LOAD4(b + 4) + SKINNING_LOAD4(c + 4));
    SKINNING_STORE4(m + 8, SKINNING_LOAD4(a + 8) + SKINNING_LOAD4(b + 8) + SKINNING_LOAD4(c + 8));
    double A[16];
    unpack(m, A);
    double x[4];
    const double* start = boneQuaternions + 4 * dominant[f];
    for (int k = 0; k < 4; ++k) x[k] = start[k];
    const int it = powerIterate(A, x);
    if (it < 0 || !certified(m, x)) {
      eigenSolve(m, x);
      ++stats.fallbacks;
    } else {
      stats.iterations += it;
    }
    const double n = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3]);
    const double s = (x[3] < 0 ? -1.0 : 1.0) / n;
    double* o = out + 4 * f;
    for (int k = 0; k < 4; ++k) o[k] = x[k] * s;
  }
  return stats;
}

}  // namespace

Eigen::Vector4d dominantEigenvector(const Eigen::Matrix4d& M, const Eigen::Vector4d& start, int* iterations) {
  const Eigen::Matrix4d S = 0.5 * (M + M.transpose());
  const double m[kUnique] = {S(0, 0), S(0, 1), S(0, 2), S(0, 3), S(1, 1), S(1, 2), S(1, 3), S(2, 2), S(2, 3), S(3, 3)};
  double A[16];
  unpack(m, A);
  const double norm = start.norm();
  double x[4] = {1, 0, 0, 0};
  if (norm > 0)
    for (int k = 0; k < 4; ++k) x[k] = start[k] / norm;
  int it = powerIterate(A, x);
  if (it < 0 || !certified(m, x)) {
    eigenSolve(m, x);
    it = -1;
  }
  if (iterations) *iterations = it;
  return Eigen::Vector4d(x[0], x[1], x[2], x[3]).normalized();
}

void FaceRotationBlender::bind(const Eigen::MatrixXi& F, SparseWeights W) {
  const Eigen::Index n = W.vertexCount();
  if (F.rows() > 0 && (F.cols() != 3 || F.minCoeff() < 0 || F.maxCoeff() >= n))
    throw Error("face rotations: F must be #F x 3 with indices in [0, " + std::to_string(n) + ")");
  F_ = F;
  W_ = std::move(W);
  const int K = W_.boneCount();
  // Dominant bone of each face: the largest h_k(f) = mean of the vertex weights.
  dominant_.assign(static_cast<std::size_t>(F.rows()), 0);
  single_.assign(static_cast<std::size_t>(F.rows()), 0);
  std::vector<double> h(static_cast<std::size_t>(K), 0.0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int c = 0; c < 3; ++c)
      for (int j = W_.begin(F(f, c)); j < W_.end(F(f, c)); ++j) h[W_.bone(j)] += W_.weight(j);
    int best = 0;
    for (int k = 1; k < K; ++k)
      if (h[k] > h[best]) best = k;
    dominant_[f] = best;
    single_[f] = h[best] == 3.0 && W_.end(F(f, 0)) - W_.begin(F(f, 0)) == 1 &&
                 W_.end(F(f, 1)) - W_.begin(F(f, 1)) == 1 && W_.end(F(f, 2)) - W_.begin(F(f, 2)) == 1;
    for (int c = 0; c < 3; ++c)
      for (int j = W_.begin(F(f, c)); j < W_.end(F(f, c)); ++j) h[W_.bone(j)] = 0.0;
  }
  singleBoneFaces_ = static_cast<int>(std::count(single_.begin(), single_.end(), 1));
  boneTable_.assign(static_cast<std::size_t>(K), PackedRow{});
  quaternions_.assign(4 * static_cast<std::size_t>(K), 0.0);
  vertexTable_.clear();  // a per-frame buffer: sized by the first blend()
}

void FaceRotationBlender::blend(const std::vector<RigidTransform>& bones, std::vector<Eigen::Quaterniond>& out) {
  const int K = W_.boneCount();
  if (static_cast<int>(bones.size()) != K)
    throw Error("face rotations: " + std::to_string(bones.size()) + " bone transforms for weights of " +
                std::to_string(K) + " bones");
  std::vector<double>& quaternions = quaternions_;
  for (int k = 0; k < K; ++k) {
    const Eigen::Vector4d q = bones[k].rotation.coeffs().normalized();
    double* t = boneTable_[k].value;
    t[0] = q[0] * q[0], t[1] = q[0] * q[1], t[2] = q[0] * q[2], t[3] = q[0] * q[3];
    t[4] = q[1] * q[1], t[5] = q[1] * q[2], t[6] = q[1] * q[3];
    t[7] = q[2] * q[2], t[8] = q[2] * q[3];
    t[9] = q[3] * q[3];
    for (int c = 0; c < 4; ++c) quaternions[4 * k + c] = q[c];
  }
  vertexTable_.resize(kRow * static_cast<std::size_t>(W_.vertexCount()));
  blendTable(W_, boneTable_, vertexTable_.data());
  out.resize(static_cast<std::size_t>(F_.rows()));
  static_assert(sizeof(Eigen::Quaterniond) == 4 * sizeof(double));
  const FaceStats stats = parallelSum(F_.rows(), kVertexGrain, FaceStats{}, [&](std::int64_t b, std::int64_t e) {
    return faceKernel(b, e, F_.rows(), F_.data(), vertexTable_.data(), quaternions.data(), dominant_.data(),
                      single_.data(), reinterpret_cast<double*>(out.data()));
  });
  fallbacks_ = stats.fallbacks;
  const Eigen::Index solved = F_.rows() - stats.fallbacks - singleBoneFaces_;
  meanIterations_ = solved > 0 ? static_cast<double>(stats.iterations) / static_cast<double>(solved) : 0.0;
}

}  // namespace skinning
