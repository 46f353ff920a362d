#pragma once
// Deformer `rigid`: every vertex follows the single bone with its largest weight.
//
// This is the smallest complete Deformer and the worked example of
// docs/writing_a_plugin.md; it is also the baseline the blending methods improve
// on (segments stay rigid, joints tear apart).
//
//   bind:   W (#V x K) -> bone (#V), the argmax of each row of W
//   deform: V'_i = R_bone(i) V_i + T_bone(i)
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

class RigidSkinning : public Deformer {
 public:
  void bind(const BindInput& input, const ProgressCallback& progress = {}) override;
  void deform(const SkeletonPose& pose, Eigen::MatrixXd& V) override;
  Statistics statistics() const override;

  // The registry entry: name, description, parameters (none) and factory.
  static DeformerInfo info();

 private:
  StretchWarning stretchWarning_;  // rotation-based: uses the rigid part of scaling joints
  Eigen::MatrixXd rest_;           // #V x 3 rest positions
  Eigen::VectorXi bone_;           // #V, the bone each vertex follows
  int unweighted_ = 0;             // vertices whose weights are all zero
};

}  // namespace skinning::plugins
