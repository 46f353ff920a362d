#include "colors.h"

#include <QColor>
#include <cmath>

namespace skinning::gui {

Eigen::RowVector3d boneColor(int bone) {
  const double hue = std::fmod(bone * 137.50776, 360.0) / 360.0;
  const QColor c = QColor::fromHsvF(static_cast<float>(hue), 0.75f, 0.95f);
  return {c.redF(), c.greenF(), c.blueF()};
}

Eigen::MatrixXd handleColors(const Eigen::VectorXi& handles, int onlyBone) {
  Eigen::MatrixXd C(handles.size(), 3);
  for (Eigen::Index i = 0; i < handles.size(); ++i) {
    const bool shown = handles(i) >= 0 && (onlyBone < 0 || handles(i) == onlyBone);
    C.row(i) = shown ? (onlyBone < 0 ? boneColor(handles(i)) : Eigen::RowVector3d(0.85, 0.1, 0.1))
                     : Eigen::RowVector3d(0.82, 0.82, 0.82);
  }
  return C;
}

Eigen::MatrixXd weightColors(const Eigen::VectorXd& w) {
  // A short perceptual ramp: dark blue, purple, orange, yellow.
  static const Eigen::RowVector3d stops[] = {
      {0.05, 0.03, 0.35}, {0.50, 0.10, 0.55}, {0.93, 0.40, 0.20}, {0.99, 0.93, 0.35}};
  Eigen::MatrixXd C(w.size(), 3);
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    const double x = std::clamp(w(i), 0.0, 1.0) * 3.0;
    const int s = std::min(2, static_cast<int>(x));
    C.row(i) = stops[s] + (x - s) * (stops[s + 1] - stops[s]);
  }
  return C;
}

Eigen::MatrixXd blendedBoneColors(const Eigen::MatrixXd& W) {
  Eigen::MatrixXd palette(W.cols(), 3);
  for (Eigen::Index k = 0; k < W.cols(); ++k) palette.row(k) = boneColor(static_cast<int>(k));
  return W * palette;
}

Eigen::MatrixXd uniformColors(Eigen::Index n) { return Eigen::RowVector3d(0.72, 0.78, 0.86).replicate(n, 1); }

}  // namespace skinning::gui
