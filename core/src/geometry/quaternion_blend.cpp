#include "skinning/geometry/quaternion_blend.h"

#include <algorithm>
#include <string>

#include "skinning/error.h"
#include "skinning/parallel.h"
#include "skinning/geometry/simd.h"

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
SKINNING_SIMD_CLONES
int dqsKernel(Eigen::Index begin, Eigen::Index end, int K, const int* start, const int* bone, const double* w, const double* dq,
              const double* signs, const double* M, const double* X, const double* Y, const double* Z, double* OX,
              double* OY, double* OZ) {
  int degenerate = 0;
  for (Eigen::Index i = begin; i < end; ++i) {
    int j = start[i];
    const int e = start[i + 1];
    const int dominant = bone[j];
    if (e - j == 1 && w[j] == 1.0) {  // one bone (e.g. a handle vertex): its rigid transform, [R | t]
      const double* m = M + 16 * static_cast<unsigned>(dominant);
      const double x = X[i], y = Y[i], z = Z[i];
      OX[i] = m[0] * x + m[3] * y + m[6] * z + m[9];
      OY[i] = m[1] * x + m[4] * y + m[7] * z + m[10];
      OZ[i] = m[2] * x + m[5] * y + m[8] * z + m[11];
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
    v4d r = {q0[0], q0[1], q0[2], q0[3]}, d = {q0[4], q0[5], q0[6], q0[7]};
    double norm2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
    if (!(norm2 > 1e-24)) {  // blend cancelled out (only without the hemisphere fix)
      ++degenerate;
      r = SKINNING_LOAD4(dq + 8 * dominant);
      d = SKINNING_LOAD4(dq + 8 * dominant + 4);
      norm2 = 1.0;
    }
    const double inv = 1.0 / std::sqrt(norm2);
    r *= inv;
    d *= inv;
    // x' = x + 2 v x (v x x + w x) + 2 (w dv - dw v + v x dv) for real (v, w), dual (dv, dw);
    // the translation part ignores the component of the dual along the real part.
    const double vx = r[0], vy = r[1], vz = r[2], vw = r[3];
    const double dx = d[0], dy = d[1], dz = d[2], dw = d[3];
    const double x = X[i], y = Y[i], z = Z[i];
    const double cx = vy * z - vz * y + vw * x, cy = vz * x - vx * z + vw * y, cz = vx * y - vy * x + vw * z;
    const double tx = vw * dx - dw * vx + (vy * dz - vz * dy);
    const double ty = vw * dy - dw * vy + (vz * dx - vx * dz);
    const double tz = vw * dz - dw * vz + (vx * dy - vy * dx);
    OX[i] = x + 2.0 * (vy * cz - vz * cy) + 2.0 * tx;
    OY[i] = y + 2.0 * (vz * cx - vx * cz) + 2.0 * ty;
    OZ[i] = z + 2.0 * (vx * cy - vy * cx) + 2.0 * tz;
  }
  return degenerate;
}


void checkCounts(const SparseWeights& W, const BoneQuaternions& Q, const char* who) {
  if (W.boneCount() != Q.boneCount())
    throw Error(std::string(who) + ": " + std::to_string(Q.boneCount()) + " bone quaternions for weights of " +
                std::to_string(W.boneCount()) + " bones");
}
}  // namespace

int dualQuaternionBlend(const SparseWeights& W, const BoneQuaternions& Q, const BoneMatrices& rigid,
                        const Eigen::MatrixXd& P, Eigen::MatrixXd& out) {
  checkCounts(W, Q, "dualQuaternionBlend");
  if (static_cast<int>(rigid.size()) != W.boneCount())
    throw Error("dualQuaternionBlend: " + std::to_string(rigid.size()) + " bone matrices for " +
                std::to_string(W.boneCount()) + " bones");
  const Eigen::Index n = W.vertexCount();
  if (P.rows() != n || P.cols() != 3)
    throw Error("dualQuaternionBlend: points are " + std::to_string(P.rows()) + " x " + std::to_string(P.cols()) +
                ", expected " + std::to_string(n) + " x 3");
  out.resize(n, 3);
  if (n == 0) return 0;
  return parallelSum(n, kVertexGrain, 0, [&](std::int64_t b, std::int64_t e) {
    return dqsKernel(b, e, W.boneCount(), W.starts(), W.bones(), W.weights(), Q.data(), Q.signTable(),
                     rigid.data()->value, P.col(0).data(), P.col(1).data(), P.col(2).data(), out.col(0).data(),
                     out.col(1).data(), out.col(2).data());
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
