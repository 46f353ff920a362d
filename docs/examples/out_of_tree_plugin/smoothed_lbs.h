#pragma once
// Deformer `smoothed_lbs`: linear blend skinning with weights smoothed at bind.
//
// Bind: `iterations` steps of W_i <- (1 - s) W_i + s * mean_{j ~ i} W_j over the
// mesh's vertex adjacency (skinning::vertexAdjacency), s = `strength`, handle
// vertices kept fixed. Averaging keeps every row's sum, so the weights stay a
// partition of unity in [0, 1]. Deform: V_i = sum_k W_ik (A_k x_i + c_k) with the
// pose's affine bone transforms [A_k | c_k].
//
// Input : rest mesh V (#V x 3), F, weights W (#V x K), handles (#V).
// Output: V (#V x 3) per frame.
#include "skinning/plugin/registry.h"

namespace example {

class SmoothedLbs : public skinning::Deformer {
 public:
  SmoothedLbs(int iterations, double strength) : iterations_(iterations), strength_(strength) {}
  void bind(const skinning::BindInput& input, const skinning::ProgressCallback& progress) override;
  void deform(const skinning::SkeletonPose& pose, Eigen::MatrixXd& V) override;
  skinning::Statistics statistics() const override;
  // The smoothed weights (#V x K), after bind.
  const Eigen::MatrixXd& weights() const { return weights_; }

  static skinning::DeformerInfo info();

 private:
  int iterations_;
  double strength_;
  Eigen::MatrixXd rest_, weights_;
  double bindMs_ = 0;
};

}  // namespace example
