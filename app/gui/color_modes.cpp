#include "color_modes.h"

#include <algorithm>
#include <cmath>

#include "colors.h"
#include "skinning/metrics.h"
#include "skinning/self_intersections.h"

namespace skinning::gui {

namespace {

const QStringList kNames = {"shading",
                            "handles",
                            "handle",
                            "weights",
                            "bones",
                            "difference",
                            "area",
                            "edges",
                            "influences",
                            "signed",
                            "weight-difference",
                            "weight-difference-all",
                            "texture",
                            "checker"};

// The reference of view i (ViewFrame's rules): positions, weights (views only),
// the view's index (or -1), its name, or why there is none.
struct Reference {
  const Eigen::MatrixXd* V = nullptr;
  const Eigen::MatrixXd* weights = nullptr;
  int view = -1;
  QString name, error;
};

Reference referenceOf(const ColoringInput& in, std::size_t i) {
  const ViewFrame& f = in.views[i];
  Reference r;
  if (!f.referenceError.isEmpty()) {
    r.error = f.referenceError;
    return r;
  }
  if (f.referenceView >= 0 || (!f.reference && !in.reference)) {
    r.view = std::max(0, f.referenceView);
    if (r.view >= static_cast<int>(in.views.size())) {
      r.error = QString("view %1 does not exist").arg(r.view + 1);
      return r;
    }
    const ViewFrame& other = in.views[static_cast<std::size_t>(r.view)];
    r.V = other.V;
    r.weights = other.weights;
    r.name = f.referenceName.isEmpty() ? QString("view %1").arg(r.view + 1) : f.referenceName;
    if (!r.V) r.error = QString("%1 has no result on this frame").arg(r.name);
    return r;
  }
  r.V = f.reference ? f.reference : in.reference;
  r.name = f.reference ? f.referenceName : in.referenceName;
  return r;
}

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

// The PLY property name and unit of each continuous mode's values.
QString valueName(ColorMode mode) {
  switch (mode) {
    case ColorMode::Weights:
      return "weight";
    case ColorMode::Difference:
      return "distance";
    case ColorMode::Signed:
      return "signed_deviation";
    case ColorMode::Area:
      return "area_change";
    case ColorMode::Edges:
      return "edge_distortion";
    case ColorMode::Influences:
      return "influence_count";
    case ColorMode::WeightDifference:
      return "weight_difference";
    case ColorMode::WeightDifferenceAll:
      return "weight_difference_all";
    default:
      return "value";
  }
}

QString valueUnit(ColorMode mode) {
  switch (mode) {
    case ColorMode::Difference:
    case ColorMode::Signed:
      return "mesh units";
    case ColorMode::Area:
      return "ratio - 1 of the rest one-ring area";
    case ColorMode::Edges:
      return "max |l/l0 - 1|";
    case ColorMode::Influences:
      return "bones with w > 1e-6";
    default:
      return "weight, 0 to 1";
  }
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

bool comparesWithReference(ColorMode mode) {
  return mode == ColorMode::Difference || mode == ColorMode::Signed || mode == ColorMode::WeightDifference ||
         mode == ColorMode::WeightDifferenceAll;
}

QString colorModeHelp() {
  return "shading: plain; handles: handle vertices by bone; handle: the chosen bone's handle; weights: w_k of the "
         "chosen bone; bones: bone colors blended by the weights; difference: distance of each view to its reference "
         "(view 1, rest, another view, an example, the ground truth); area: local area change against rest; edges: "
         "edge-length distortion; influences: "
         "weights above 1e-6 per vertex; signed: signed deviation from each view's reference along its normals (red "
         "outward, blue inward); weight-difference: |w_A,k - w_B,k| of the chosen bone between a view and its "
         "reference view; weight-difference-all: 1/2 sum_k |w_A,k - w_B,k|; texture: the file's base-colour texture; "
         "checker: a UV checkerboard (squares per UV unit: checker scale), which shows how a method stretches, shears "
         "or twists the surface";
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
        out[i].values = in.views[i].handles->cast<double>();
        out[i].valueName = "handle_bone";
        out[i].valueUnit = "bone index (-1: not a handle)";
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
    case ColorMode::Difference:
    case ColorMode::Signed: {
      const bool sign = in.mode == ColorMode::Signed;
      labelScale = 100 / std::max(diagonal, 1e-300);
      unit = "%";
      if (sign) {
        diverging = true;
        ramp = Ramp::Diverging;
      }
      QStringList names;
      for (std::size_t i = 0; i < count; ++i) {
        const Reference r = referenceOf(in, i);
        out[i].referenceName = r.name;
        if (!r.error.isEmpty()) {
          out[i].readout = "no reference: " + r.error;
          continue;
        }
        if (!in.views[i].V || !r.V) continue;
        if (r.V->rows() != n) {
          out[i].readout = QString("no reference: %1 has %2 vertices, the mesh %3").arg(r.name).arg(r.V->rows()).arg(n);
          continue;
        }
        if (!names.contains(r.name)) names << r.name;
        values[i] = sign ? signedDeviations(*in.views[i].V, *r.V, rest.F) : vertexDistances(*in.views[i].V, *r.V);
      }
      const QString to = names.size() == 1 ? names.front() : QString("each view's reference");
      // The signed title names no reference (the caption does): it is long enough with the sign convention.
      title = sign ? QString("signed deviation along the reference's normals, + outward (% of the diagonal)")
                   : "distance to " + to + " (% of the bounding-box diagonal)";
      break;
    }
    case ColorMode::WeightDifference:
    case ColorMode::WeightDifferenceAll: {
      const bool all = in.mode == ColorMode::WeightDifferenceAll;
      title = all ? QString("weight difference 1/2 sum_k |w_A,k - w_B,k| (0 to 1)")
                  : QString("weight difference |w_A - w_B| of bone %1 (0 to 1)").arg(in.bone);
      for (std::size_t i = 0; i < count; ++i) {
        const Reference r = referenceOf(in, i);
        out[i].referenceName = r.name;
        const Eigen::MatrixXd* A = in.views[i].weights;
        QString refused = r.error;
        if (refused.isEmpty() && r.view < 0)
          refused =
              QString("the reference (%1) is not a view: weight differences compare two views' weights").arg(r.name);
        else if (refused.isEmpty() && (!A || !r.weights))
          refused = QString("%1 has no weights yet").arg(A ? r.name : QString("this view"));
        else if (refused.isEmpty() && (A->cols() != r.weights->cols() || A->rows() != r.weights->rows()))
          refused = QString("this view's weights are %1 x %2, those of %3 %4 x %5 (different bone counts)")
                        .arg(A->rows())
                        .arg(A->cols())
                        .arg(r.name)
                        .arg(r.weights->rows())
                        .arg(r.weights->cols());
        else if (refused.isEmpty() && !all && in.bone >= A->cols())
          refused = QString("bone %1 does not exist").arg(in.bone);
        if (!refused.isEmpty()) {
          out[i].readout = "weight difference refused: " + refused;
          continue;
        }
        values[i] = weightDifferences(*A, *r.weights, all ? -1 : in.bone);
      }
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
  } else if (in.mode == ColorMode::Weights || in.mode == ColorMode::WeightDifference ||
             in.mode == ColorMode::WeightDifferenceAll) {
    hi = 1;
  } else {
    for (const auto& v : values)
      if (v.size()) hi = std::max(hi, diverging ? v.cwiseAbs().maxCoeff() : v.maxCoeff());
    const bool inUnits = in.mode == ColorMode::Difference || in.mode == ColorMode::Signed;
    if (!(hi > 0)) hi = inUnits ? 1e-9 * std::max(diagonal, 1e-300) : (diverging ? 1e-6 : 1);
    if (diverging) lo = -hi;
  }
  const bool measuresVolume = in.mode == ColorMode::Area || in.mode == ColorMode::Edges;
  const bool closed = measuresVolume && (in.closed ? *in.closed : isClosedSurface(rest.F));
  for (std::size_t i = 0; i < count; ++i) {
    if (!values[i].size()) continue;
    out[i].values = values[i];
    out[i].valueName = valueName(in.mode);
    out[i].valueUnit = valueUnit(in.mode);
    out[i].colors = scalarColors(values[i], lo, hi, ramp);
    out[i].legend = barLegend(title, lo, hi, ramp, labelScale, unit);
    const Eigen::VectorXd& v = values[i];
    switch (in.mode) {
      case ColorMode::Signed: {
        out[i].mostInward = v.minCoeff();
        out[i].mostOutward = v.maxCoeff();
        const double toPercent = 100 / std::max(diagonal, 1e-300);
        out[i].readout = QString("vs %1: most inward %2 (%3), most outward %4 (%5 of diagonal)")
                             .arg(out[i].referenceName)
                             .arg(out[i].mostInward, 0, 'g', 3)
                             .arg(percent(toPercent * out[i].mostInward))
                             .arg(out[i].mostOutward, 0, 'g', 3)
                             .arg(percent(toPercent * out[i].mostOutward));
        break;
      }
      case ColorMode::WeightDifference:
      case ColorMode::WeightDifferenceAll:
        out[i].readout = QString("vs %1: weight difference max %2, mean %3")
                             .arg(out[i].referenceName)
                             .arg(v.maxCoeff(), 0, 'g', 3)
                             .arg(v.mean(), 0, 'g', 3);
        break;
      case ColorMode::Difference: {
        const DistanceSummary s = summarizeDistances(v, diagonal);
        out[i].rms = s.rms;
        out[i].max = s.max;
        out[i].readout = QString("vs %1: RMS %2 (%3), max %4 (%5 of diagonal)")
                             .arg(out[i].referenceName)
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
