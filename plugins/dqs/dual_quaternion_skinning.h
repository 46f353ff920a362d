#pragma once
// Deformer `dqs`: dual quaternion skinning (assignment section 6, eq. 4; Kavan
// et al. 2007, "Skinning with dual quaternions").
//
//   bind:   W #V x K -> sparse rows (largest weight first: the dominant bone)
//   deform: per bone the unit dual quaternion q_k of x -> R_k x + T_k; per vertex
//             b_i = sum_k w_ik s_ik q_k,   s_ik = sign(<real(q_k), real(q_dom(i))>)
//             V'_i = (b_i / |real(b_i)|) applied to V_i
//
// The signs s_ik are the double-cover fix: q and -q are the same rigid motion,
// and blending across hemispheres of S^3 takes the long way round (or cancels to
// nothing). Each bone's dual quaternion is negated when its rotation lies on the
// other hemisphere than that of the vertex's most influential bone. The fix can
// be switched off (`hemisphere-fix=false`) to show the artifact.
//
// A vertex whose weights are all zero keeps its rest position under the
// primary root's transform (counted in "zero-weight vertices", warned at bind).
//
// precision=float32 keeps the weights and rest positions as floats and blends
// into float frames (the same arithmetic in double, rounded once): half the
// bytes per frame; deform() then widens the float frame, so every host sees
// what float32 gives. float64 (the default) is the double kernel, and
// deformFloat() rounds its result.
#include "skinning/geometry/quaternion_blend.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct DualQuaternionOptions {
  int maxInfluences = 0;         // 0 keeps every non-zero weight
  bool hemisphereFix = true;     // the double-cover fix described above
  bool singlePrecision = false;  // precision=float32, described above
};

class DualQuaternionSkinning : public Deformer {
 public:
  explicit DualQuaternionSkinning(DualQuaternionOptions options = {});

  // Throws Error if W is not #V x K.
  void bind(const BindInput& input, const ProgressCallback& progress = {}) override;
  // Throws Error before bind() or for a pose with the wrong bone count.
  void deform(const SkeletonPose& pose, Eigen::MatrixXd& V) override;
  // V #V x 3 (not resized; Error otherwise).
  void deformFloat(const SkeletonPose& pose, Eigen::Ref<PositionsF> V) override;
  // "influences per vertex", "zero-weight vertices", "degenerate blends" (blends
  // whose rotation part vanished in the last frame; only possible without the
  // hemisphere fix; those vertices follow their dominant bone), "bind ms".
  Statistics statistics() const override;

  static DeformerInfo info();

 private:
  void packPose(const SkeletonPose& pose);

  StretchWarning stretchWarning_;  // rotation-based: uses the rigid part of scaling joints
  DualQuaternionOptions options_;
  Eigen::MatrixXd rest_;  // #V x 3 (float64)
  SparseWeights weights_;
  FloatBinding float_;  // float32: the weights and rest positions as floats; frame buffers
  SparseWeightReport report_;
  BoneQuaternions quaternions_;  // per frame: K unit dual quaternions and the K x K hemisphere signs
  BoneMatrices matrices_;        // per frame: K rigid transforms, for single-influence vertices
  int degenerate_ = 0;
  double bindMs_ = 0;
  bool bound_ = false;
};

}  // namespace skinning::plugins
