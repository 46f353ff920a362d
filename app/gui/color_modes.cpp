#include "color_modes.h"

#include <algorithm>
#include <cmath>

#include "colors.h"
#include "skinning/metrics.h"
#include "skinning/self_intersections.h"

namespace skinning::gui {

namespace {

const QStringList kNames = {"shading", "handles", "handle",     "weights", "bones",  "difference",
                            "area",    "edges",   "influences", "texture", "checker"};

Legend boneLegend(const QString& title, Eigen::Index bones) {
  Legend legend;
  legend.title = title;
  for (Eigen::Index k = 0; k < bones; ++k)
    legend.swatches.emplace_back(QString::number(k), toQColor(boneColor(static_cast<int>(k))));
  return legend;
}

// A bar over [lo, hi] whose tick labels show value * labelScale + unit.
Legend barLegend(const QString& title, double lo, double hi, Ramp ramp, double labelScale, const QString& unit) {
  Legend legend;
  legend.title = title;
  legend.lo = lo;
  legend.hi = hi;
  legend.labelScale = labelScale;
  legend.unit = unit;
  legend.colors = rampSamples(ramp);
  return legend;
}

QString percent(double value) { return QString::number(value, 'g', 3) + "%"; }

// The volume ratio of V to rest for a closed surface; with checkIntersections,
// flagged when V passes through itself (its volume then means nothing).
QString volumeText(const Mesh& rest, const Eigen::MatrixXd& V, bool closed, bool checkIntersections,
                   const SelfIntersectionMeter* meter) {
  if (!closed) return "volume: open surface, not measured";
  const double ratio = volumeRatio(rest.V, V, rest.F);
  QString text =
      std::isfinite(ratio) ? QString("volume %1 of rest").arg(percent(100 * ratio)) : QString("volume: rest volume ~0");
  if (checkIntersections) {
    const int faces = meter ? (*meter)(V) : SelfIntersectionMeter(rest.V, rest.F)(V);
    if (faces > 0)
      text += QString(" (self-intersecting: %1 faces; the volume of a self-intersecting surface is not meaningful)")
                  .arg(faces);
  }
  return text;
}

}  // namespace

QStringList colorModeNames() { return kNames; }

std::optional<ColorMode> parseColorMode(const QString& name) {
  const int i = static_cast<int>(kNames.indexOf(name));
  if (i < 0) return std::nullopt;
  return static_cast<ColorMode>(i);
}

QString colorModeName(ColorMode mode) { return kNames[static_cast<int>(mode)]; }

QString colorModeHelp() {
  return "shading: plain; handles: handle vertices by bone; handle: the chosen bone's handle; weights: w_k of the "
         "chosen bone; bones: bone colors blended by the weights; difference: distance of each view to view 1 (or "
         "to the ground truth); area: local area change against rest; edges: edge-length distortion; influences: "
         "weights above 1e-6 per vertex; texture: the file's base-colour texture; checker: a UV checkerboard "
         "(squares per UV unit: checker scale), which shows how a method stretches, shears or twists the surface";
}

std::vector<ViewColoring> colorViews(const ColoringInput& in) {
  const Mesh& rest = *in.rest;
  const Eigen::Index n = rest.V.rows();
  const std::size_t count = in.views.size();
  std::vector<ViewColoring> out(count);
  for (auto& view : out) view.colors = uniformColors(n);
  const double diagonal = boundingBoxDiagonal(rest.V);

  // Per-view scalar fields of the continuous modes, then one shared range.
  std::vector<Eigen::VectorXd> values(count);
  bool diverging = false;
  Ramp ramp = Ramp::Error;  // zero light: measures of what went wrong
  QString title;
  double labelScale = 1;  // the bar's labels: value * labelScale + unit
  QString unit;
  switch (in.mode) {
    case ColorMode::Shading:
    case ColorMode::Texture:  // the surface is sampled in the fragment shader (mesh_view.h: SurfaceStyle)
    case ColorMode::Checker:
      return out;
    case ColorMode::Handles:
    case ColorMode::Handle:
      for (std::size_t i = 0; i < count; ++i) {
        if (!in.views[i].handles || in.views[i].handles->size() != n) continue;
        const bool one = in.mode == ColorMode::Handle;
        out[i].colors = handleColors(*in.views[i].handles, one ? in.bone : -1);
        if (one) {
          out[i].legend.title = QString("handle of bone %1").arg(in.bone);
          out[i].legend.swatches = {{QString::number(in.bone), QColor::fromRgbF(0.85f, 0.1f, 0.1f)},
                                    {"none", QColor::fromRgbF(0.82f, 0.82f, 0.82f)}};
        } else {
          Eigen::Index bones = in.views[i].weights ? in.views[i].weights->cols() : in.views[i].handles->maxCoeff() + 1;
          out[i].legend = boneLegend("handles by bone", bones);
        }
        out[i].readout = QString("%1 handle vertices").arg((in.views[i].handles->array() >= 0).count());
      }
      return out;
    case ColorMode::Bones:
      for (std::size_t i = 0; i < count; ++i) {
        if (!in.views[i].weights || in.views[i].weights->rows() != n) continue;
        out[i].colors = blendedBoneColors(*in.views[i].weights);
        out[i].legend = boneLegend("bone colors blended by the weights", in.views[i].weights->cols());
      }
      return out;
    case ColorMode::Weights:
      ramp = Ramp::Sequential;  // as the course's weight figures
      title = QString("weight of bone %1 (0 to 1)").arg(in.bone);
      for (std::size_t i = 0; i < count; ++i)
        if (in.views[i].weights && in.views[i].weights->rows() == n && in.bone < in.views[i].weights->cols())
          values[i] = in.views[i].weights->col(in.bone);
      break;
    case ColorMode::Influences:
      ramp = Ramp::Sequential;
      title = "influences per vertex (bones with w > 1e-6)";
      for (std::size_t i = 0; i < count; ++i)
        if (in.views[i].weights && in.views[i].weights->rows() == n)
          values[i] = influenceCounts(*in.views[i].weights).cast<double>();
      break;
    case ColorMode::Difference: {
      const Eigen::MatrixXd* reference = in.reference ? in.reference : (count ? in.views[0].V : nullptr);
      title = "distance to " + in.referenceName + " (% of the bounding-box diagonal)";
      labelScale = 100 / std::max(diagonal, 1e-300);
      unit = "%";
      for (std::size_t i = 0; i < count; ++i)
        if (in.views[i].V && reference && reference->rows() == n)
          values[i] = vertexDistances(*in.views[i].V, *reference);
      break;
    }
    case ColorMode::Area:
      title = "area change vs rest (% of the rest one-ring area)";
      labelScale = 100;
      unit = "%";
      diverging = true;
      ramp = Ramp::Diverging;
      for (std::size_t i = 0; i < count; ++i)
        if (in.views[i].V) values[i] = vertexAreaChange(rest.V, *in.views[i].V, rest.F);
      break;
    case ColorMode::Edges:
      title = "edge-length distortion max |l/l0 - 1| (% of the rest length)";
      labelScale = 100;
      unit = "%";
      for (std::size_t i = 0; i < count; ++i)
        if (in.views[i].V)
          values[i] =
              in.edgeMeter ? (*in.edgeMeter)(*in.views[i].V) : vertexEdgeDistortion(rest.V, *in.views[i].V, rest.F);
      break;
  }

  double lo = 0, hi = 0;
  if (in.range.fixed) {
    lo = in.range.lo;
    hi = in.range.hi;
  } else if (in.mode == ColorMode::Weights) {
    hi = 1;
  } else {
    for (const auto& v : values)
      if (v.size()) hi = std::max(hi, diverging ? v.cwiseAbs().maxCoeff() : v.maxCoeff());
    if (!(hi > 0)) hi = diverging ? 1e-6 : (in.mode == ColorMode::Difference ? 1e-9 * std::max(diagonal, 1e-300) : 1);
    if (diverging) lo = -hi;
  }
  const bool measuresVolume = in.mode == ColorMode::Area || in.mode == ColorMode::Edges;
  const bool closed = measuresVolume && (in.closed ? *in.closed : isClosedSurface(rest.F));
  for (std::size_t i = 0; i < count; ++i) {
    if (!values[i].size()) continue;
    out[i].colors = scalarColors(values[i], lo, hi, ramp);
    out[i].legend = barLegend(title, lo, hi, ramp, labelScale, unit);
    const Eigen::VectorXd& v = values[i];
    switch (in.mode) {
      case ColorMode::Difference: {
        const DistanceSummary s = summarizeDistances(v, diagonal);
        out[i].rms = s.rms;
        out[i].max = s.max;
        out[i].readout = QString("vs %1: RMS %2 (%3), max %4 (%5 of diagonal)")
                             .arg(in.referenceName)
                             .arg(s.rms, 0, 'g', 3)
                             .arg(percent(s.rmsPercent()))
                             .arg(s.max, 0, 'g', 3)
                             .arg(percent(s.maxPercent()));
        break;
      }
      case ColorMode::Area:
        out[i].readout =
            QString("area change %1 .. %2; %3")  // in %, as the bar
                .arg(percent(100 * v.minCoeff()), percent(100 * v.maxCoeff()))
                .arg(volumeText(rest, *in.views[i].V, closed, in.checkSelfIntersections, in.crossingMeter));
        break;
      case ColorMode::Edges:
        out[i].readout =
            QString("edge distortion max %1, mean %2; %3")  // in %, as the bar
                .arg(percent(100 * v.maxCoeff()), percent(100 * v.mean()))
                .arg(volumeText(rest, *in.views[i].V, closed, in.checkSelfIntersections, in.crossingMeter));
        break;
      case ColorMode::Influences:
        out[i].readout = QString("influences: max %1, mean %2").arg(v.maxCoeff()).arg(v.mean(), 0, 'g', 3);
        break;
      default:
        break;
    }
  }
  return out;
}

}  // namespace skinning::gui
