#include "dual_quaternion_skinning.h"

#include <chrono>
#include <cmath>

#include "skinning/geometry/simd.h"

namespace skinning::plugins {
namespace {

using simd::v4d;
using simd::v8d;

// Blends, normalizes and applies the dual quaternions of every vertex; returns the
// number of degenerate blends. dq: 8 doubles per bone (real x y z w, dual x y z w);
// signs: K x K, row d for vertices whose dominant bone is d; M: the bones' packed
// [R | t] (16 doubles each), used directly for vertices with a single influence.
SKINNING_SIMD_CLONES
int dqsKernel(Eigen::Index n, int K, const int* start, const int* bone, const double* w, const double* dq,
              const double* signs, const double* M, const double* X, const double* Y, const double* Z, double* OX,
              double* OY, double* OZ) {
  int degenerate = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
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

}  // namespace

DualQuaternionSkinning::DualQuaternionSkinning(DualQuaternionOptions options) : options_(options) {
  if (options.maxInfluences < 0) throw Error("dqs: max-influences must be >= 0");
}

void DualQuaternionSkinning::bind(const BindInput& input, const ProgressCallback&) {
  const auto start = std::chrono::steady_clock::now();
  bound_ = false;
  weights_ =
      bindWeights(input.weights, input.rest.vertexCount(), input.skeleton, options_.maxInfluences, "dqs", &report_);
  rest_ = input.rest.V;
  const std::size_t K = static_cast<std::size_t>(input.skeleton.boneCount());
  dualQuaternions_.assign(K, Packed{});
  signs_.assign(K * K, 1.0);
  degenerate_ = 0;
  bound_ = true;
  bindMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void DualQuaternionSkinning::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  stretchWarning_.check(pose, "dqs");
  if (!bound_) throw Error("dqs: deform() called before bind()");
  const int K = weights_.boneCount();
  if (static_cast<int>(pose.bones.size()) != K)
    throw Error("dqs: pose has " + std::to_string(pose.bones.size()) + " bones, the weights " + std::to_string(K));
  for (int k = 0; k < K; ++k) {
    // Keeps the sign of the rotation as given: the hemisphere test below decides.
    const DualQuaternion q = DualQuaternion::fromRigid(pose.bones[k]);
    std::copy_n(q.real.coeffs().data(), 4, dualQuaternions_[k].value);
    std::copy_n(q.dual.coeffs().data(), 4, dualQuaternions_[k].value + 4);
  }
  if (options_.hemisphereFix)
    for (int a = 0; a < K; ++a)
      for (int b = 0; b < K; ++b) {
        const Eigen::Map<const Eigen::Vector4d> qa(dualQuaternions_[a].value), qb(dualQuaternions_[b].value);
        signs_[static_cast<std::size_t>(a) * K + b] = qa.dot(qb) < 0 ? -1.0 : 1.0;
      }
  const Eigen::Index n = rest_.rows();
  V.resize(n, 3);
  packBoneMatrices(pose.bones, matrices_);
  degenerate_ = dqsKernel(n, K, weights_.starts(), weights_.bones(), weights_.weights(), dualQuaternions_.data()->value,
                          signs_.data(), matrices_.data()->value, rest_.col(0).data(), rest_.col(1).data(),
                          rest_.col(2).data(), V.col(0).data(), V.col(1).data(), V.col(2).data());
}

Statistics DualQuaternionSkinning::statistics() const {
  return {{"influences per vertex", report_.averageInfluences},
          {"zero-weight vertices", report_.zeroWeightVertices},
          {"degenerate blends", degenerate_},
          {"bind ms", bindMs_}};
}

DeformerInfo DualQuaternionSkinning::info() {
  DeformerInfo info;
  info.name = "dqs";
  info.description = "Dual quaternion skinning: normalized blend of the bones' unit dual quaternions (eq. 4)";
  info.parameters = {
      ParameterSpec::integer("max-influences", 0, 0, 64,
                             "Keep only the N largest weights of each vertex (renormalized); 0 keeps every non-zero "
                             "weight"),
      ParameterSpec::flag("hemisphere-fix", true,
                          "Negate a bone's dual quaternion whose rotation lies on the other hemisphere than the "
                          "vertex's dominant bone (the double-cover fix); off shows the artifact")};
  info.capabilities.needsExamples = false;
  info.create = [](const ParameterSet& p) {
    DualQuaternionOptions o;
    o.maxInfluences = static_cast<int>(p.integer("max-influences"));
    o.hemisphereFix = p.flag("hemisphere-fix");
    return std::make_unique<DualQuaternionSkinning>(o);
  };
  return info;
}

}  // namespace skinning::plugins
