#pragma once
// Per-vertex colors for the viewer's display modes (all return #V x 3 in [0, 1])
// and the legends that explain them.
#include <vector>

#include <Eigen/Core>
#include <QColor>

namespace skinning::gui {

// A distinct color for bone k: a fixed table of 32 colors separated in hue and
// lightness (any two differ by delta E >= 30); beyond it the table again, darker
// or lighter.
Eigen::RowVector3d boneColor(int bone);
// Handles: bone color for handle vertices, light gray for the rest. With
// onlyBone >= 0, only that bone's handle is colored.
Eigen::MatrixXd handleColors(const Eigen::VectorXi& handles, int onlyBone = -1);
// The sequential ramp (dark blue, purple, orange, yellow) at s in [0, 1] (clamped).
Eigen::RowVector3d rampColor(double s);
// The diverging ramp (blue, white, red) at s in [0, 1] (clamped); 0.5 is white.
Eigen::RowVector3d divergingColor(double s);
// The error ramp (light gray, yellow, orange, red, dark red) at s in [0, 1]:
// zero is light, so the shape stays readable where nothing differs.
Eigen::RowVector3d errorColor(double s);

// Which ramp a scalar field is drawn with.
enum class Ramp { Sequential, Diverging, Error };
Eigen::RowVector3d rampColor(Ramp ramp, double s);
// One weight function w_k (#V) on the sequential ramp over [0, 1].
Eigen::MatrixXd weightColors(const Eigen::VectorXd& w);
// values (#V) mapped linearly from [lo, hi] to a ramp (values outside are clamped;
// NaN is drawn gray).
Eigen::MatrixXd scalarColors(const Eigen::VectorXd& values, double lo, double hi, Ramp ramp = Ramp::Sequential);
// Weights blended with the bone colors: C = W * palette.
Eigen::MatrixXd blendedBoneColors(const Eigen::MatrixXd& W);
Eigen::MatrixXd uniformColors(Eigen::Index n);

// `samples` colors of a ramp from 0 to 1, for a legend's bar.
std::vector<QColor> rampSamples(Ramp ramp, int samples = 64);
QColor toQColor(const Eigen::RowVector3d& c);
// The color of view i (0-based) wherever views are told apart in one picture
// (section outlines and the inset, the metrics curves): blue, red, green, purple.
QColor viewColor(int view);

}  // namespace skinning::gui
