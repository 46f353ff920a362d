#pragma once
// Deformer `blend`: per-vertex blend of linear blend skinning and dual
// quaternion skinning, as Maya's "weight blended" skinning method:
//
//   V'_i = (1 - b_i) LBS_i + b_i DQS_i
//
// Inputs: rest mesh V (#V x 3), skeleton (K bones), weights W (#V x K), and
// the blend weights b (#V x 1, each in [0, 1]): read from a .dmat file
// (`blend-map`, #V rows and 1 column; read at bind, when #V is known), or one
// value `blend` for every vertex when no map is given. Output: V' (#V x 3).
//
//   LBS_i = sum_k w_ik (A_k V_i + c_k)    with the pose's affine transforms (as `lbs`)
//   DQS_i = dual quaternion skinning     with its rigid transforms and the hemisphere
//                                        fix against the dominant bone (as `dqs`;
//                                        geometry/quaternion_blend.h)
// b = 0 is LBS and b = 1 is DQS, bit for bit: (1 - 0) x + 0 y = x and
// 0 x + 1 y = y for finite x, y. The usual use: b = 1 where DQS keeps the
// volume (twisting forearms), b < 1 where its bulge at bent joints shows
// (elbows, knees), painted as a map.
//
// Vertices without any weight follow the primary root (bindWeights, warned and
// counted). A map with the wrong shape, a value outside [0, 1], NaN/Inf or a
// missing/unreadable file is an Error naming the file (FileError). No
// deviation from the formula; the map is per vertex, as Maya paints it.
#include <string>

#include "skinning/geometry/quaternion_blend.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct WeightBlendedOptions {
  double blend = 0.5;    // b of every vertex when blendMap is empty
  std::string blendMap;  // .dmat of #V x 1 values in [0, 1]; empty: `blend` everywhere
};

class WeightBlendedSkinning : public Deformer {
 public:
  // Throws Error for blend outside [0, 1] or not finite.
  explicit WeightBlendedSkinning(WeightBlendedOptions options = {});

  // Throws Error if W is not #V x K, or for a bad blend map (naming the file).
  void bind(const BindInput& input, const ProgressCallback& progress = {}) override;
  // Throws Error before bind() or for a pose with the wrong bone count.
  void deform(const SkeletonPose& pose, Eigen::MatrixXd& V) override;
  // "mean blend", "vertices with b = 0", "vertices with b = 1",
  // "influences per vertex", "zero-weight vertices", "degenerate blends", "bind ms".
  Statistics statistics() const override;

  // #V: the blend weight of each vertex.
  const Eigen::VectorXd& blendWeights() const { return b_; }

  static DeformerInfo info();

 private:
  WeightBlendedOptions options_;
  StretchWarning stretchWarning_;
  Eigen::MatrixXd rest_;  // #V x 3
  Eigen::VectorXd b_;     // #V
  SparseWeights weights_;
  SparseWeightReport report_;
  BoneQuaternions quaternions_;  // per frame
  BoneMatrices affine_, rigid_;  // per frame: the pose's affine and rigid [A | c]
  Eigen::MatrixXd lbs_, dqs_;    // per frame: #V x 3 each
  bool anyDqs_ = false;          // some b_i > 0
  int degenerate_ = 0;
  double bindMs_ = 0;
  bool bound_ = false;
};

}  // namespace skinning::plugins
