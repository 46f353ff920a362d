#include "rotation_gizmo.h"

#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace skinning::gui {

namespace {
// Distance from p to the segment [a, b] in pixels.
double segmentDistance(const QPointF& p, const QPointF& a, const QPointF& b) {
  const QPointF d = b - a;
  const double length2 = QPointF::dotProduct(d, d);
  const double t = length2 > 0 ? std::clamp(QPointF::dotProduct(p - a, d) / length2, 0.0, 1.0) : 0.0;
  const QPointF q = a + t * d - p;
  return std::hypot(q.x(), q.y());
}
}  // namespace

GizmoRings gizmoRings(const Skeleton& skeleton, const SkeletonPose& posed, int bone, const BoneRotation& hand) {
  Eigen::MatrixXd heads, tails;
  posedBones(skeleton, posed, heads, tails);
  // The bone's frame before its hand rotation: R_world = W * R_t * R_b * R_s.
  const Eigen::Quaterniond W =
      posed.bones[static_cast<std::size_t>(bone)].rotation * boneRotation(skeleton, bone, hand).inverse();
  const Eigen::Quaterniond Rt = boneRotation(skeleton, bone, {hand.twist, 0, 0});
  const Eigen::Quaterniond Rb = boneRotation(skeleton, bone, {0, hand.bend, 0});
  const BoneAxes axes = boneAxes(skeleton, bone);
  GizmoRings g;
  g.visible = true;
  g.center = heads.row(bone).transpose();
  g.axes = {(W * axes.twist).normalized(), (W * (Rt * axes.bend)).normalized(),
            (W * (Rt * (Rb * axes.side))).normalized()};
  return g;
}

QColor gizmoColor(int ring) {
  static const QColor colors[3] = {QColor(225, 40, 40), QColor(40, 185, 40), QColor(40, 80, 235)};
  return colors[std::clamp(ring, 0, 2)];
}

double gizmoWorldRadius(const GizmoRings& gizmo, const Projector& project, const Eigen::Vector3d& screenRight) {
  // A step small enough that perspective does not bend it, large enough for floats.
  const double step = 1e-2 * std::max(1e-9, gizmo.center.norm() + 1.0);
  const QVector3D a = project(gizmo.center), b = project(gizmo.center + step * screenRight);
  const double pixelsPerUnit = std::hypot(b.x() - a.x(), b.y() - a.y()) / step;
  return pixelsPerUnit > 0 ? kGizmoRadiusPixels / pixelsPerUnit : 0.0;
}

std::vector<Eigen::Vector3d> gizmoCircle(const GizmoRings& gizmo, int ring, double radius) {
  const Eigen::Vector3d axis = gizmo.axes[static_cast<std::size_t>(ring)].normalized();
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k <= kGizmoSamples; ++k) {
    const double a = 2 * M_PI * (k % kGizmoSamples) / kGizmoSamples;
    points.push_back(gizmo.center + radius * (std::cos(a) * u + std::sin(a) * v));
  }
  return points;
}

int gizmoRingAt(const GizmoRings& gizmo, const Projector& project, double radius, const QPointF& pixel) {
  if (!gizmo.visible || !(radius > 0)) return -1;
  int best = -1;
  double bestDistance = kGizmoPickPixels;
  for (int ring = 0; ring < 3; ++ring) {
    const std::vector<Eigen::Vector3d> circle = gizmoCircle(gizmo, ring, radius);
    QVector3D previous = project(circle.front());
    for (std::size_t k = 1; k < circle.size(); ++k) {
      const QVector3D next = project(circle[k]);
      const double d = segmentDistance(pixel, previous.toPointF(), next.toPointF());
      if (d < bestDistance) bestDistance = d, best = ring;
      previous = next;
    }
  }
  return best;
}

double gizmoDragSign(const GizmoRings& gizmo, const Projector& project, double radius, int ring) {
  const double towards =
      project(gizmo.center + radius * gizmo.axes[static_cast<std::size_t>(ring)]).z() - project(gizmo.center).z();
  return towards > 0 ? 1.0 : -1.0;
}

double sweptAngle(const QPointF& center, const QPointF& from, const QPointF& to) {
  const QPointF a = from - center, b = to - center;
  // atan2 of the cross and dot products: the signed angle from a to b.
  return std::atan2(a.x() * b.y() - a.y() * b.x(), a.x() * b.x() + a.y() * b.y());
}

void paintGizmo(QPainter& painter, const GizmoRings& gizmo, const Projector& project, double radius, int highlighted) {
  if (!(radius > 0)) return;
  painter.save();
  painter.setRenderHint(QPainter::Antialiasing);
  const double centerDepth = project(gizmo.center).z();
  for (int ring = 0; ring < 3; ++ring) {
    const std::vector<Eigen::Vector3d> circle = gizmoCircle(gizmo, ring, radius);
    std::vector<QVector3D> pixels;
    for (const Eigen::Vector3d& p : circle) pixels.push_back(project(p));
    QPainterPath front, back;
    const QPainterPath* previous = nullptr;
    for (std::size_t k = 1; k < pixels.size(); ++k) {
      // A segment behind the joint's depth is on the far half of the ring; each
      // half is one polyline per stretch (few subpaths: cheap to stroke).
      QPainterPath& path = 0.5 * (pixels[k - 1].z() + pixels[k].z()) > centerDepth ? back : front;
      if (&path != previous) path.moveTo(pixels[k - 1].toPointF());
      path.lineTo(pixels[k].toPointF());
      previous = &path;
    }
    const bool lit = ring == highlighted;
    QColor color = lit ? gizmoColor(ring).lighter(140) : gizmoColor(ring);
    const double width = lit ? 5.0 : 3.0;
    QColor faded = color;
    faded.setAlphaF(0.35);
    painter.setPen(QPen(faded, width, Qt::SolidLine, Qt::RoundCap));
    painter.drawPath(back);
    painter.setPen(QPen(color, width, Qt::SolidLine, Qt::RoundCap));
    painter.drawPath(front);
  }
  // The joint itself: a small dark dot.
  painter.setPen(Qt::NoPen);
  painter.setBrush(QColor(30, 30, 30));
  painter.drawEllipse(project(gizmo.center).toPointF(), 3.0, 3.0);
  painter.restore();
}

}  // namespace skinning::gui
