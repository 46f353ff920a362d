#pragma once
// Deformer `lbs`: per-vertex linear blend skinning (assignment section 5, eq. 3).
//
//   bind:   W #V x K  ->  sparse rows (only the non-zero influences, optionally
//                         the `max-influences` largest, renormalized to sum 1)
//   deform: V'_i = sum_k w_ik (R_k V_i + T_k)
//
// One pass over the non-zeros per frame (core/geometry/sparse_weights.h), so a
// frame costs O(nnz(W)), not O(#V K). Vertices without any weight follow the
// skeleton's primary root (counted, and warned about at bind).
//
// precision=float32 keeps the weights and rest positions as floats and blends
// into float frames (the same arithmetic in double, rounded once): half the
// bytes per frame; deform() then widens the float frame, so every host sees
// what float32 gives. float64 (the default) is the double kernel, and
// deformFloat() rounds its result.
#include "skinning/geometry/sparse_weights.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

class LinearBlendSkinning : public Deformer {
 public:
  // maxInfluences: keep the N largest weights per vertex; 0 keeps all non-zeros.
  // singlePrecision: the float32 storage described above.
  explicit LinearBlendSkinning(int maxInfluences = 0, bool singlePrecision = false);

  // Throws Error if W is not #V x K.
  void bind(const BindInput& input, const ProgressCallback& progress = {}) override;
  // Throws Error before bind() or for a pose with the wrong bone count.
  void deform(const SkeletonPose& pose, Eigen::MatrixXd& V) override;
  // V #V x 3 (not resized; Error otherwise).
  void deformFloat(const SkeletonPose& pose, Eigen::Ref<PositionsF> V) override;
  // "influences per vertex", "zero-weight vertices", "truncated vertices",
  // "largest dropped weight", "bind ms".
  Statistics statistics() const override;

  const SparseWeights& weights() const { return weights_; }

  static DeformerInfo info();

 private:
  void packPose(const SkeletonPose& pose);

  int maxInfluences_;
  bool singlePrecision_;
  Eigen::MatrixXd rest_;  // #V x 3 (float64)
  SparseWeights weights_;
  FloatBinding float_;  // float32: the weights and rest positions as floats; frame buffers
  SparseWeightReport report_;
  BoneMatrices bones_;  // per-frame buffer, K slots
  double bindMs_ = 0;
  bool bound_ = false;
};

}  // namespace skinning::plugins
