#include "skinning/geometry/quaternion_blend.h"

#include <algorithm>
#include <string>

#include "skinning/error.h"
#include "skinning/geometry/simd.h"
#include "skinning/parallel.h"

namespace skinning {

void BoneQuaternions::update(const std::vector<RigidTransform>& bones, bool hemisphereFix) {
  const std::size_t K = bones.size();
  if (slots_.size() != K) {
    slots_.assign(K, Slot{});
    signs_.assign(K * K, 1.0);
  }
  for (std::size_t k = 0; k < K; ++k) {
    const DualQuaternion q = DualQuaternion::fromRigid(bones[k]);
    std::copy_n(q.real.coeffs().data(), 4, slots_[k].value);
    std::copy_n(q.dual.coeffs().data(), 4, slots_[k].value + 4);
  }
  if (!hemisphereFix) {
    std::fill(signs_.begin(), signs_.end(), 1.0);
    return;
  }
  for (std::size_t d = 0; d < K; ++d) {
    const double* a = slots_[d].value;
    for (std::size_t k = 0; k < K; ++k) {
      const double* b = slots_[k].value;
      const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
      signs_[d * K + k] = dot < 0 ? -1.0 : 1.0;
    }
  }
}

namespace {

using simd::v4d;
using simd::v8d;

// Blends, normalizes and applies the dual quaternions of every vertex; returns the
// number of degenerate blends. dq: 8 doubles per bone (real x y z w, dual x y z w);
// signs: K x K, row d for vertices whose dominant bone is d; M: the bones' packed
// [R | t] (16 doubles each), used directly for vertices with a single influence.
//
// Vertices go in blocks of kBlock: the blends (a gather per influence) are
// written to per-block arrays, then the normalization and the transform (about
// 50 flops a vertex, with a square root and a division) run as one loop over
// the block that the compiler vectorizes across vertices.
//
// Real: the storage type of the weights, points and output (double or float);
// everything is computed in double, the result rounded once to Real. Coordinate
// c of point i is at X/Y/Z[kStride * i]: the columns of a column-major #V x 3
// matrix (kStride 1), or x y z interleaved (kStride 3, X, Y, Z = P, P + 1, P + 2).
template <class Real, int kStride>
SKINNING_SIMD_CLONES int dqsKernel(Eigen::Index begin, Eigen::Index end, int K, const int* start, const int* bone,
                                   const Real* w, const double* dq, const double* signs, const double* M, const Real* X,
                                   const Real* Y, const Real* Z, Real* OX, Real* OY, Real* OZ) {
  constexpr int kBlock = 64;
  alignas(64) double qr[4][kBlock], qd[4][kBlock], px[kBlock], py[kBlock], pz[kBlock], ox[kBlock], oy[kBlock],
      oz[kBlock];
  int target[kBlock];
  int degenerate = 0;
  for (Eigen::Index base = begin; base < end; base += kBlock) {
    const Eigen::Index stop = std::min<Eigen::Index>(end, base + kBlock);
    int m = 0;
    for (Eigen::Index i = base; i < stop; ++i) {
      int j = start[i];
      const int e = start[i + 1];
      const int dominant = bone[j];
      if (e - j == 1 && w[j] == 1.0) {  // one bone (e.g. a handle vertex): its rigid transform, [R | t]
        const double* mat = M + 16 * static_cast<unsigned>(dominant);
        const double x = X[kStride * i], y = Y[kStride * i], z = Z[kStride * i];
        OX[kStride * i] = static_cast<Real>(mat[0] * x + mat[3] * y + mat[6] * z + mat[9]);
        OY[kStride * i] = static_cast<Real>(mat[1] * x + mat[4] * y + mat[7] * z + mat[10]);
        OZ[kStride * i] = static_cast<Real>(mat[2] * x + mat[5] * y + mat[8] * z + mat[11]);
        continue;
      }
      const double* s = signs + static_cast<std::ptrdiff_t>(dominant) * K;
      // Real and dual part together: one 8-wide multiply-add per influence.
      v8d q0 = {0, 0, 0, 0, 0, 0, 0, 0}, q1 = q0, q2 = q0, q3 = q0;
      for (; j + 3 < e; j += 4) {
        q0 += w[j] * s[bone[j]] * SKINNING_LOAD8(dq + 8 * static_cast<unsigned>(bone[j]));
        q1 += w[j + 1] * s[bone[j + 1]] * SKINNING_LOAD8(dq + 8 * static_cast<unsigned>(bone[j + 1]));
        q2 += w[j + 2] * s[bone[j + 2]] * SKINNING_LOAD8(dq + 8 * static_cast<unsigned>(bone[j + 2]));
        q3 += w[j + 3] * s[bone[j + 3]] * SKINNING_LOAD8(dq + 8 * static_cast<unsigned>(bone[j + 3]));
      }
      for (; j < e; ++j) q0 += w[j] * s[bone[j]] * SKINNING_LOAD8(dq + 8 * static_cast<unsigned>(bone[j]));
      q0 += q1;
      q2 += q3;
      q0 += q2;
      const double norm2 = q0[0] * q0[0] + q0[1] * q0[1] + q0[2] * q0[2] + q0[3] * q0[3];
      if (!(norm2 > 1e-24)) {  // blend cancelled out (only without the hemisphere fix)
        ++degenerate;
        const double* d = dq + 8 * dominant;
        for (int c = 0; c < 8; ++c) q0[c] = d[c];
      }
      for (int c = 0; c < 4; ++c) {
        qr[c][m] = q0[c];
        qd[c][m] = q0[4 + c];
      }
      px[m] = X[kStride * i];
      py[m] = Y[kStride * i];
      pz[m] = Z[kStride * i];
      target[m++] = static_cast<int>(i);
    }
    // x' = x + 2 v x (v x x + w x) + 2 (w dv - dw v + v x dv) for the normalized
    // real (v, w) and dual (dv, dw); the translation part ignores the component
    // of the dual along the real part.
    for (int k = 0; k < m; ++k) {
      const double inv =
          1.0 / std::sqrt(qr[0][k] * qr[0][k] + qr[1][k] * qr[1][k] + qr[2][k] * qr[2][k] + qr[3][k] * qr[3][k]);
      const double vx = qr[0][k] * inv, vy = qr[1][k] * inv, vz = qr[2][k] * inv, vw = qr[3][k] * inv;
      const double dx = qd[0][k] * inv, dy = qd[1][k] * inv, dz = qd[2][k] * inv, dw = qd[3][k] * inv;
      const double x = px[k], y = py[k], z = pz[k];
      const double cx = vy * z - vz * y + vw * x, cy = vz * x - vx * z + vw * y, cz = vx * y - vy * x + vw * z;
      const double tx = vw * dx - dw * vx + (vy * dz - vz * dy);
      const double ty = vw * dy - dw * vy + (vz * dx - vx * dz);
      const double tz = vw * dz - dw * vz + (vx * dy - vy * dx);
      ox[k] = x + 2.0 * (vy * cz - vz * cy) + 2.0 * tx;
      oy[k] = y + 2.0 * (vz * cx - vx * cz) + 2.0 * ty;
      oz[k] = z + 2.0 * (vx * cy - vy * cx) + 2.0 * tz;
    }
    for (int k = 0; k < m; ++k) {
      OX[kStride * target[k]] = static_cast<Real>(ox[k]);
      OY[kStride * target[k]] = static_cast<Real>(oy[k]);
      OZ[kStride * target[k]] = static_cast<Real>(oz[k]);
    }
  }
  return degenerate;
}

void checkCounts(const SparseWeights& W, const BoneQuaternions& Q, const char* who) {
  if (W.boneCount() != Q.boneCount())
    throw Error(std::string(who) + ": " + std::to_string(Q.boneCount()) + " bone quaternions for weights of " +
                std::to_string(W.boneCount()) + " bones");
}

void checkBlendInputs(const SparseWeights& W, const BoneQuaternions& Q, const BoneMatrices& rigid) {
  checkCounts(W, Q, "dualQuaternionBlend");
  if (static_cast<int>(rigid.size()) != W.boneCount())
    throw Error("dualQuaternionBlend: " + std::to_string(rigid.size()) + " bone matrices for " +
                std::to_string(W.boneCount()) + " bones");
}

}  // namespace

int dualQuaternionBlend(const SparseWeights& W, const BoneQuaternions& Q, const BoneMatrices& rigid,
                        const Eigen::MatrixXd& P, Eigen::MatrixXd& out) {
  checkBlendInputs(W, Q, rigid);
  const Eigen::Index n = W.vertexCount();
  if (P.rows() != n || P.cols() != 3)
    throw Error("dualQuaternionBlend: points are " + std::to_string(P.rows()) + " x " + std::to_string(P.cols()) +
                ", expected " + std::to_string(n) + " x 3");
  out.resize(n, 3);
  if (n == 0) return 0;
  return parallelSum(n, kVertexGrain, 0, [&](std::int64_t b, std::int64_t e) {
    return dqsKernel<double, 1>(b, e, W.boneCount(), W.starts(), W.bones(), W.weights(), Q.data(), Q.signTable(),
                                rigid.data()->value, P.col(0).data(), P.col(1).data(), P.col(2).data(),
                                out.col(0).data(), out.col(1).data(), out.col(2).data());
  });
}

int dualQuaternionBlend(const SparseWeights& W, const std::vector<float>& weights, const BoneQuaternions& Q,
                        const BoneMatrices& rigid, const PositionsF& P, Eigen::Ref<PositionsF> out) {
  checkBlendInputs(W, Q, rigid);
  checkFloatStorage(W, weights, P, out, "dualQuaternionBlend");
  const Eigen::Index n = W.vertexCount();
  if (n == 0) return 0;
  const float* p = P.data();
  float* o = out.data();
  return parallelSum(n, kVertexGrain, 0, [&](std::int64_t b, std::int64_t e) {
    return dqsKernel<float, 3>(b, e, W.boneCount(), W.starts(), W.bones(), weights.data(), Q.data(), Q.signTable(),
                               rigid.data()->value, p, p + 1, p + 2, o, o + 1, o + 2);
  });
}

int blendRotations(const SparseWeights& W, const BoneQuaternions& Q, Eigen::MatrixXd& out) {
  checkCounts(W, Q, "blendRotations");
  const Eigen::Index n = W.vertexCount();
  out.resize(n, 4);
  int degenerate = 0;
  double q[4];
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!blendRotation(W, Q, i, q)) ++degenerate;
    out.row(i) << q[0], q[1], q[2], q[3];
  }
  return degenerate;
}

}  // namespace skinning
