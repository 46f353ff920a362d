#include "colors.h"

#include <algorithm>
#include <cmath>

namespace skinning::gui {

namespace {

// 32 colors chosen by farthest-point sampling in CIE Lab (sRGB gamut, L* 30..88,
// chroma >= 25, away from the gray of unassigned vertices): every pair differs
// by at least 30 (CIE76 delta E), and consecutive bones differ most.
constexpr unsigned char kBonePalette[][3] = {
    {219, 18, 18},  {0, 255, 0},     {0, 0, 255},     {0, 200, 255},   {73, 91, 0},     {255, 109, 219},
    {255, 219, 0},  {255, 182, 164}, {55, 237, 164},  {0, 73, 182},    {109, 55, 73},   {182, 109, 0},
    {109, 182, 0},  {237, 0, 255},   {0, 109, 109},   {200, 0, 91},    {182, 164, 237}, {200, 219, 146},
    {128, 0, 164},  {0, 91, 146},    {146, 237, 219}, {146, 109, 73},  {36, 146, 91},   {182, 73, 55},
    {128, 73, 146}, {182, 128, 255}, {0, 55, 219},    {255, 200, 109}, {219, 128, 164}, {164, 164, 36},
    {0, 146, 255},  {73, 237, 91}};
constexpr int kBonePaletteSize = static_cast<int>(sizeof(kBonePalette) / sizeof(kBonePalette[0]));

}  // namespace

Eigen::RowVector3d boneColor(int bone) {
  const int k = std::abs(bone);
  const unsigned char* c = kBonePalette[k % kBonePaletteSize];
  const Eigen::RowVector3d base(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
  // Beyond the table: the same hues, alternately darker and lighter per round.
  const int round = k / kBonePaletteSize;
  if (round == 0) return base;
  const double t = std::min(0.6, 0.3 * ((round + 1) / 2));
  return round % 2 ? Eigen::RowVector3d((1 - t) * base)
                   : Eigen::RowVector3d(base + t * (Eigen::RowVector3d::Ones() - base));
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

namespace {

template <std::size_t N>
Eigen::RowVector3d interpolate(const Eigen::RowVector3d (&stops)[N], double s) {
  const double x = std::clamp(s, 0.0, 1.0) * static_cast<double>(N - 1);
  const int i = std::min(static_cast<int>(N) - 2, static_cast<int>(x));
  return stops[i] + (x - i) * (stops[i + 1] - stops[i]);
}

}  // namespace

Eigen::RowVector3d rampColor(double s) {
  // A short perceptual ramp: dark blue, purple, orange, yellow.
  static const Eigen::RowVector3d stops[] = {
      {0.05, 0.03, 0.35}, {0.50, 0.10, 0.55}, {0.93, 0.40, 0.20}, {0.99, 0.93, 0.35}};
  return interpolate(stops, s);
}

Eigen::RowVector3d divergingColor(double s) {
  static const Eigen::RowVector3d stops[] = {
      {0.15, 0.25, 0.75}, {0.55, 0.70, 0.95}, {0.97, 0.97, 0.97}, {0.98, 0.62, 0.45}, {0.75, 0.10, 0.12}};
  return interpolate(stops, s);
}

Eigen::RowVector3d errorColor(double s) {
  static const Eigen::RowVector3d stops[] = {
      {0.90, 0.90, 0.92}, {0.99, 0.85, 0.35}, {0.96, 0.50, 0.15}, {0.80, 0.12, 0.10}, {0.40, 0.02, 0.08}};
  return interpolate(stops, s);
}

Eigen::RowVector3d rampColor(Ramp ramp, double s) {
  switch (ramp) {
    case Ramp::Diverging:
      return divergingColor(s);
    case Ramp::Error:
      return errorColor(s);
    case Ramp::Sequential:
      break;
  }
  return rampColor(s);
}

Eigen::MatrixXd weightColors(const Eigen::VectorXd& w) { return scalarColors(w, 0.0, 1.0); }

Eigen::MatrixXd scalarColors(const Eigen::VectorXd& values, double lo, double hi, Ramp ramp) {
  Eigen::MatrixXd C(values.size(), 3);
  const double span = hi > lo ? hi - lo : 1.0;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (std::isnan(values(i))) {
      C.row(i) << 0.6, 0.6, 0.6;
      continue;
    }
    const double s = (values(i) - lo) / span;
    C.row(i) = rampColor(ramp, s);
  }
  return C;
}

Eigen::MatrixXd blendedBoneColors(const Eigen::MatrixXd& W) {
  Eigen::MatrixXd palette(W.cols(), 3);
  for (Eigen::Index k = 0; k < W.cols(); ++k) palette.row(k) = boneColor(static_cast<int>(k));
  return W * palette;
}

Eigen::MatrixXd uniformColors(Eigen::Index n) { return Eigen::RowVector3d(0.72, 0.78, 0.86).replicate(n, 1); }

QColor toQColor(const Eigen::RowVector3d& c) {
  return QColor::fromRgbF(static_cast<float>(std::clamp(c(0), 0.0, 1.0)),
                          static_cast<float>(std::clamp(c(1), 0.0, 1.0)),
                          static_cast<float>(std::clamp(c(2), 0.0, 1.0)));
}

std::vector<QColor> rampSamples(Ramp ramp, int samples) {
  std::vector<QColor> colors;
  for (int i = 0; i < samples; ++i) {
    const double s = samples > 1 ? double(i) / (samples - 1) : 0.0;
    colors.push_back(toQColor(rampColor(ramp, s)));
  }
  return colors;
}

QColor viewColor(int view) {
  static const QColor colors[] = {QColor(20, 80, 200), QColor(220, 30, 30), QColor(20, 150, 50), QColor(150, 50, 190)};
  return colors[static_cast<std::size_t>(std::abs(view)) % 4];
}

}  // namespace skinning::gui
