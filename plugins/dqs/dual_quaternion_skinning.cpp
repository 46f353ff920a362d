#include "dual_quaternion_skinning.h"

#include <chrono>
#include <cmath>

#include "skinning/geometry/simd.h"

namespace skinning::plugins {
namespace {

using simd::v4d;

// Blends, normalizes and applies the dual quaternions of every vertex; returns the
// number of degenerate blends. dq: 8 doubles per bone (real x y z w, dual x y z w);
// signs: K x K, row d for vertices whose dominant bone is d.
SKINNING_SIMD_CLONES
int dqsKernel(Eigen::Index n, int K, const int* start, const int* bone, const double* w, const double* dq,
              const double* signs, const double* X, const double* Y, const double* Z, double* OX, double* OY,
              double* OZ) {
  int degenerate = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    int j = start[i];
    const int e = start[i + 1];
    const int dominant = bone[j];
    const double* s = signs + static_cast<std::ptrdiff_t>(dominant) * K;
    v4d r = {0, 0, 0, 0}, d = r, r2 = r, d2 = r;
    for (; j + 1 < e; j += 2) {
      const double* a = dq + 8 * bone[j];
      const double* b = dq + 8 * bone[j + 1];
      const double wa = w[j] * s[bone[j]], wb = w[j + 1] * s[bone[j + 1]];
      r += wa * SKINNING_LOAD4(a);
      d += wa * SKINNING_LOAD4(a + 4);
      r2 += wb * SKINNING_LOAD4(b);
      d2 += wb * SKINNING_LOAD4(b + 4);
    }
    if (j < e) {
      const double* a = dq + 8 * bone[j];
      const double wa = w[j] * s[bone[j]];
      r += wa * SKINNING_LOAD4(a);
      d += wa * SKINNING_LOAD4(a + 4);
    }
    r += r2;
    d += d2;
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
  dualQuaternions_.assign(8 * K, 0.0);
  signs_.assign(K * K, 1.0);
  degenerate_ = 0;
  bound_ = true;
  bindMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void DualQuaternionSkinning::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  if (!bound_) throw Error("dqs: deform() called before bind()");
  const int K = weights_.boneCount();
  if (static_cast<int>(pose.bones.size()) != K)
    throw Error("dqs: pose has " + std::to_string(pose.bones.size()) + " bones, the weights " + std::to_string(K));
  for (int k = 0; k < K; ++k) {
    // Keeps the sign of the rotation as given: the hemisphere test below decides.
    const DualQuaternion q = DualQuaternion::fromRigid(pose.bones[k]);
    std::copy_n(q.real.coeffs().data(), 4, dualQuaternions_.data() + 8 * k);
    std::copy_n(q.dual.coeffs().data(), 4, dualQuaternions_.data() + 8 * k + 4);
  }
  if (options_.hemisphereFix)
    for (int a = 0; a < K; ++a)
      for (int b = 0; b < K; ++b) {
        const Eigen::Map<const Eigen::Vector4d> qa(dualQuaternions_.data() + 8 * a), qb(dualQuaternions_.data() + 8 * b);
        signs_[static_cast<std::size_t>(a) * K + b] = qa.dot(qb) < 0 ? -1.0 : 1.0;
      }
  const Eigen::Index n = rest_.rows();
  V.resize(n, 3);
  degenerate_ = dqsKernel(n, K, weights_.starts(), weights_.bones(), weights_.weights(), dualQuaternions_.data(),
                          signs_.data(), rest_.col(0).data(), rest_.col(1).data(), rest_.col(2).data(),
                          V.col(0).data(), V.col(1).data(), V.col(2).data());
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
