#pragma once
// Per-vertex colors for the viewer's display modes. All return #V x 3 in [0, 1].
#include <Eigen/Core>

namespace skinning::gui {

// A distinct color for bone k (golden-angle hues).
Eigen::RowVector3d boneColor(int bone);
// Handles: bone color for handle vertices, light gray for the rest. With
// onlyBone >= 0, only that bone's handle is colored.
Eigen::MatrixXd handleColors(const Eigen::VectorXi& handles, int onlyBone = -1);
// One weight function w_k as a heat map (dark blue 0 -> yellow 1), handles unchanged.
Eigen::MatrixXd weightColors(const Eigen::VectorXd& w);
// Weights blended with the bone colors: C = W * palette.
Eigen::MatrixXd blendedBoneColors(const Eigen::MatrixXd& W);
Eigen::MatrixXd uniformColors(Eigen::Index n);

}  // namespace skinning::gui
