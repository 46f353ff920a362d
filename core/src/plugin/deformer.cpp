#include "skinning/plugin/interfaces.h"

namespace skinning {

void Deformer::deformFloat(const SkeletonPose& pose, Eigen::Ref<PositionsF> V) {
  Eigen::MatrixXd D;
  deform(pose, D);
  roundPositions(D, V, "deformFloat");
}

}  // namespace skinning
