#include "rigid_skinning.h"

namespace skinning::plugins {

void RigidSkinning::bind(const BindInput& input, const ProgressCallback&) {
  // Validate once at bind time so deform() can stay free of checks.
  if (input.weights.rows() != input.rest.vertexCount() || input.weights.cols() != input.skeleton.boneCount())
    throw Error("rigid: weights must be #V x K");
  rest_ = input.rest.V;
  bone_.resize(rest_.rows());
  unweighted_ = 0;
  for (Eigen::Index i = 0; i < rest_.rows(); ++i) {
    Eigen::Index k = 0;
    const double largest = input.weights.row(i).maxCoeff(&k);
    // A vertex no bone influences follows the primary root instead of staying behind.
    if (!(largest > 0)) {
      k = input.skeleton.primaryRoot();
      ++unweighted_;
    }
    bone_(i) = static_cast<int>(k);
  }
  if (unweighted_ > 0)
    warn("rigid: " + std::to_string(unweighted_) + " vertices have no weight and follow the root bone");
}

void RigidSkinning::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  stretchWarning_.check(pose, "rigid");
  // Rotation matrices once per frame, not once per vertex.
  std::vector<Eigen::Matrix3d> R(pose.bones.size());
  for (std::size_t k = 0; k < R.size(); ++k) R[k] = pose.bones[k].rotation.toRotationMatrix();
  V.resize(rest_.rows(), 3);
  for (Eigen::Index i = 0; i < rest_.rows(); ++i) {
    const int k = bone_(i);
    V.row(i) = (R[k] * rest_.row(i).transpose() + pose.bones[k].translation).transpose();
  }
}

Statistics RigidSkinning::statistics() const { return {{"vertices without weight", unweighted_}}; }

DeformerInfo RigidSkinning::info() {
  DeformerInfo info;
  info.name = "rigid";
  info.description = "Each vertex follows the bone with its largest weight (baseline, example plugin)";
  info.create = [](const ParameterSet&) { return std::make_unique<RigidSkinning>(); };
  return info;
}

}  // namespace skinning::plugins
