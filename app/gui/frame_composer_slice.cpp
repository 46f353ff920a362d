// FrameComposer's slice plane (frame_composer.h, slice_plane.h): every view's
// cross-section, its area against the rest section, the twist collapse, the
// drawing meshes and the inset.
#include <chrono>

#include "frame_composer.h"
#include "skinning/metrics.h"

namespace skinning::gui {

namespace {

// Room around the rest section in the plane's square, and the outline's radius
// (of the bounding-box diagonal).
constexpr double kSquareMargin = 1.3, kOutlineRadius = 0.004;

// "71.3%" or "n/a".
QString percentText(double percent) {
  return std::isfinite(percent) ? QString::number(percent, 'f', 1) + "%" : QString("n/a");
}
QString collapseText(double collapse) {
  return std::isfinite(collapse) ? QString::number(collapse, 'f', 2) : QString("n/a");
}

}  // namespace

void FrameComposer::composeSlice(const FrameInput& in, const SkeletonPose& pose, ComposedFrame& out) {
  const Character& c = *in.character;
  if (!in.slice.on || in.bone < 0 || in.bone >= c.skeleton.boneCount()) return;
  const auto start = std::chrono::steady_clock::now();
  ComposedFrame::Slice& slice = out.slice;
  slice.on = true;
  const auto bone = static_cast<std::size_t>(in.bone);
  slice.rest = restSlicePlane(c.skeleton, in.bone, in.slice);
  slice.posed = movedPlane(slice.rest, pose.affine[bone]);
  const Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // where the plane meets the bone
  const SliceSettings& settings = in.slice;
  if (!restSection_ || restSection_->bone != in.bone || restSection_->at != settings.at ||
      restSection_->tiltA != settings.tiltA || restSection_->tiltB != settings.tiltB)
    restSection_ =
        RestSection{in.bone, settings.at, settings.tiltA, settings.tiltB, crossSection(c.mesh.V, c.mesh.F, slice.rest)};
  slice.restLoops = restSection_->loops;
  slice.restMeasured = loopAround(slice.restLoops, origin);
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  double half = 0.1 * diagonal;  // no rest section: a square of a tenth of the character
  if (slice.restMeasured >= 0) {
    const SectionLoop& measured = slice.restLoops[static_cast<std::size_t>(slice.restMeasured)];
    slice.restArea = measured.area;
    half = kSquareMargin * std::max(halfExtent(measured), 1e-6 * diagonal);
  }
  slice.square = planeSquare(slice.posed, half);
  slice.restSquare = planeSquare(slice.rest, half);

  const Eigen::Vector3d head = c.skeleton.heads().row(in.bone).transpose();
  const Eigen::Vector3d tail = c.skeleton.tails().row(in.bone).transpose();
  SectionInset& inset = slice.inset;
  inset.title = QString("section of bone %1 at %2 (rest dashed)").arg(in.bone).arg(in.slice.at, 0, 'f', 2);
  if (slice.restMeasured >= 0)
    inset.curves.push_back(
        {slice.restLoops[static_cast<std::size_t>(slice.restMeasured)].plane, true, kRestSectionColor, true});
  for (std::size_t i = 0; i < out.views.size(); ++i) {
    ComposedView& view = out.views[i];
    ComposedView::Section& section = view.section;
    // The view shows its result with the posed plane, or the rest mesh with the rest plane.
    const Eigen::MatrixXd& V = view.deformed ? view.V : c.mesh.V;
    section.loops = crossSection(V, c.mesh.F, view.deformed ? slice.posed : slice.rest);
    section.measured = loopAround(section.loops, origin);
    if (section.measured >= 0) {
      section.area = section.loops[static_cast<std::size_t>(section.measured)].area;
      section.percentOfRest = section.area / slice.restArea * 100.0;  // exactly 100 for equal areas
      inset.curves.push_back({section.loops[static_cast<std::size_t>(section.measured)].plane, true,
                              viewColor(static_cast<int>(i)), false});
    }
    const Eigen::Matrix3d linear =
        view.deformed ? Eigen::Matrix3d(pose.affine[bone].leftCols<3>()) : Eigen::Matrix3d::Identity();
    section.twistCollapse = twistCollapse(c.mesh.V, V, head, tail, linear);
    section.outline = sectionTubes(section.loops, kOutlineRadius * diagonal);
    inset.lines.emplace_back(QString("view %1: %2 of rest, twist collapse %3")
                                 .arg(i + 1)
                                 .arg(percentText(section.percentOfRest), collapseText(section.twistCollapse)),
                             viewColor(static_cast<int>(i)));
  }
  out.timing.slice = millisecondsSince(start);
}

QString sectionReadout(const ComposedView::Section& section) {
  return QString("section %1 of rest, twist collapse %2")
      .arg(percentText(section.percentOfRest), collapseText(section.twistCollapse));
}

}  // namespace skinning::gui
