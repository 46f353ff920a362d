#pragma once
// Per-vertex blends of the bones' rotations as unit quaternions, and of their
// rigid motions as unit dual quaternions, with the double-cover (hemisphere)
// fix: the part that dual quaternion skinning (Kavan et al. 2007, "Skinning
// with dual quaternions"), optimized centers of rotation (Le & Hodgins 2016)
// and spherical / weight-blended variants share.
//
// Per frame, BoneQuaternions::update() turns the K rigid bone transforms
// x -> R_k x + t_k into unit dual quaternions q_k = r_k + eps d_k
// (DualQuaternion::fromRigid in rotation.h; d_k = 0.5 (0, t_k) r_k), and
// fills a K x K sign table
//   s(d, k) = -1 if <r_k, r_d> < 0, else +1      (all +1 without the fix),
// row d being used for the vertices whose dominant bone (the first entry of
// their SparseWeights row, the largest weight) is d. q and -q are the same
// motion; the signs put every bone on the hemisphere of the dominant bone's
// rotation, so the blend takes the short way round.
//
// Per vertex i with sparse row (k_j, w_j), dominant bone d:
//   blendRotation:        r_i = n(sum_j w_j s(d, k_j) r_{k_j})          unit quaternion
//   blendDualQuaternion:  b_i = sum_j w_j s(d, k_j) q_{k_j} / |real part|
// With the fix and non-negative weights, <sum, r_d> >= w_d > 0, so the real
// part never vanishes. Without the fix (or with negative weights) it can: such
// a blend is "degenerate" and the dominant bone's value is used instead.
//
// Layout: 8 doubles per bone in one 64-byte slot (real x y z w, dual x y z w,
// Eigen's coefficient order), so the kernels load a bone with one cache line.
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "skinning/geometry/sparse_weights.h"
#include "skinning/rotation.h"

namespace skinning {

class BoneQuaternions {
 public:
  // bones: K rigid transforms (their rotations need not be normalized: they
  // are, as in DualQuaternion::fromRigid). The sign of each rotation is kept
  // as given; the sign table decides. Allocates only when K changes.
  void update(const std::vector<RigidTransform>& bones, bool hemisphereFix = true);

  int boneCount() const { return static_cast<int>(slots_.size()); }
  // 8 doubles of bone k: real x y z w, dual x y z w.
  const double* bone(int k) const { return slots_[static_cast<std::size_t>(k)].value; }
  // K signs (+1 / -1) for the vertices whose dominant bone is `dominant`.
  const double* signs(int dominant) const { return signs_.data() + static_cast<std::size_t>(dominant) * slots_.size(); }
  // The whole K x 8 table and the K x K sign table, for kernels over raw arrays.
  const double* data() const { return slots_.empty() ? nullptr : slots_.data()->value; }
  const double* signTable() const { return signs_.data(); }

 private:
  struct alignas(64) Slot {
    double value[8];
  };
  std::vector<Slot> slots_;
  std::vector<double> signs_;  // K x K, row-major by dominant bone
};

// The blended rotation of vertex i as a unit quaternion, x y z w in q[0..3].
// Returns false when the blend cancelled (|sum| <= 1e-12): q is then the
// dominant bone's rotation. W and Q must have the same bone count.
inline bool blendRotation(const SparseWeights& W, const BoneQuaternions& Q, Eigen::Index i, double q[4]) {
  const int begin = W.begin(i), end = W.end(i);
  const int dominant = W.bone(begin);
  const double* s = Q.signs(dominant);
  double x = 0, y = 0, z = 0, w = 0;
  for (int j = begin; j < end; ++j) {
    const int k = W.bone(j);
    const double c = W.weight(j) * s[k];
    const double* b = Q.bone(k);
    x += c * b[0];
    y += c * b[1];
    z += c * b[2];
    w += c * b[3];
  }
  const double norm2 = x * x + y * y + z * z + w * w;
  if (!(norm2 > 1e-24)) {
    const double* b = Q.bone(dominant);
    q[0] = b[0], q[1] = b[1], q[2] = b[2], q[3] = b[3];
    return false;
  }
  const double inv = 1.0 / std::sqrt(norm2);
  q[0] = x * inv, q[1] = y * inv, q[2] = z * inv, q[3] = w * inv;
  return true;
}

// The blended unit dual quaternion of vertex i: q[0..3] the real part (unit),
// q[4..7] the dual part, both divided by the norm of the blended real part
// (the dual's component along the real part is left in: applyDualQuaternion
// ignores it). Returns false for a cancelled blend (then the dominant bone's).
inline bool blendDualQuaternion(const SparseWeights& W, const BoneQuaternions& Q, Eigen::Index i, double q[8]) {
  const int begin = W.begin(i), end = W.end(i);
  const int dominant = W.bone(begin);
  const double* s = Q.signs(dominant);
  double a[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int j = begin; j < end; ++j) {
    const int k = W.bone(j);
    const double c = W.weight(j) * s[k];
    const double* b = Q.bone(k);
    for (int e = 0; e < 8; ++e) a[e] += c * b[e];
  }
  const double norm2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3];
  if (!(norm2 > 1e-24)) {
    const double* b = Q.bone(dominant);
    for (int e = 0; e < 8; ++e) q[e] = b[e];
    return false;
  }
  const double inv = 1.0 / std::sqrt(norm2);
  for (int e = 0; e < 8; ++e) q[e] = a[e] * inv;
  return true;
}

// x' = R x for the unit quaternion q (x y z w), as x + 2 v x (v x x + w x).
inline Eigen::Vector3d rotateByQuaternion(const double q[4], const Eigen::Vector3d& x) {
  const double vx = q[0], vy = q[1], vz = q[2], vw = q[3];
  const double cx = vy * x.z() - vz * x.y() + vw * x.x();
  const double cy = vz * x.x() - vx * x.z() + vw * x.y();
  const double cz = vx * x.y() - vy * x.x() + vw * x.z();
  return {x.x() + 2.0 * (vy * cz - vz * cy), x.y() + 2.0 * (vz * cx - vx * cz), x.z() + 2.0 * (vx * cy - vy * cx)};
}

// x' = R x + t for a dual quaternion q (real part unit): the rotation of the
// real part r = (v, w), and t = 2 (w dv - dw v + v x dv) from the dual part
// (dv, dw), which ignores the dual's component along r (so the dual part needs
// no normalization of its own).
inline Eigen::Vector3d applyDualQuaternion(const double q[8], const Eigen::Vector3d& x) {
  const double vx = q[0], vy = q[1], vz = q[2], vw = q[3];
  const double dx = q[4], dy = q[5], dz = q[6], dw = q[7];
  const Eigen::Vector3d t(vw * dx - dw * vx + (vy * dz - vz * dy), vw * dy - dw * vy + (vz * dx - vx * dz),
                          vw * dz - dw * vz + (vx * dy - vy * dx));
  return rotateByQuaternion(q, x) + 2.0 * t;
}

// Dual quaternion skinning of the points P (#V x 3, e.g. the rest positions)
// into out (resized to #V x 3, must not alias P): out.row(i) = b_i applied to
// P.row(i). A vertex with a single influence of weight 1 uses the bone's
// [R | t] from `rigid` (packBoneMatrices of the same rigid transforms) directly.
// No allocation once out is sized. Returns the number of degenerate blends
// (vertices that followed their dominant bone). Throws Error when the bone
// counts of W, Q and rigid differ or P is not #V x 3.
int dualQuaternionBlend(const SparseWeights& W, const BoneQuaternions& Q, const BoneMatrices& rigid,
                        const Eigen::MatrixXd& P, Eigen::MatrixXd& out);

// The same with single-precision storage (the precision=float32 of dqs):
// weights W's weights rounded to float (floatWeights in sparse_weights.h), P and
// out #V x 3 row-major floats, out already #V x 3 (a view of the caller's
// buffer, not resized). Computed in double, each coordinate rounded once.
int dualQuaternionBlend(const SparseWeights& W, const std::vector<float>& weights, const BoneQuaternions& Q,
                        const BoneMatrices& rigid, const PositionsF& P, Eigen::Ref<PositionsF> out);

// The blended rotation of every vertex: out (#V x 4, row i = x y z w of r_i).
// Returns the number of degenerate blends. Throws Error on a bone-count mismatch.
int blendRotations(const SparseWeights& W, const BoneQuaternions& Q, Eigen::MatrixXd& out);

}  // namespace skinning
