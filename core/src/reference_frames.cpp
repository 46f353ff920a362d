#include "skinning/reference_frames.h"

#include <algorithm>

#include "skinning/error.h"

namespace skinning {

std::vector<PoseParameters> referencePoses(const Animation& animation) {
  std::vector<PoseParameters> poses;
  if (animation.clip()) {
    const double D = animation.defaultDuration();
    for (int l = 0; l < kClipReferenceSamples; ++l)
      poses.push_back(animation.sample(D * l / std::max(1, kClipReferenceSamples - 1), D));
  } else {
    for (int l = 0; l < animation.frameCount(); ++l) poses.push_back(animation.frame(l));
  }
  return poses;
}

Eigen::MatrixXd ownSkinning(const Character& c, const PoseParameters& parameters) {
  if (!c.weights) throw Error("ownSkinning: " + c.directory.string() + " has no skin weights of its own");
  const SkeletonPose pose = forwardKinematics(c.skeleton, parameters);
  const Eigen::MatrixXd& W = *c.weights;
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(c.mesh.V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector4d x = c.mesh.V.row(i).transpose().homogeneous();
    for (Eigen::Index k = 0; k < W.cols(); ++k)
      if (W(i, k) != 0) V.row(i) += W(i, k) * (pose.affine[static_cast<std::size_t>(k)] * x).transpose();
  }
  return V;
}

}  // namespace skinning
