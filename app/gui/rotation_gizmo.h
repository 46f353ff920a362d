#pragma once
// The rotation gizmo of the selected joint: three rings, one per axis of the
// bone's frame (bone_posing.h: twist along the bone, bend, side), centred at the
// posed head, kGizmoRadiusPixels in radius in every view whatever the zoom.
//
// Dragging ring i rotates the bone about axes[i] by the angle the mouse sweeps
// around the ring's projected centre (right-handed: counter-clockwise on screen
// when the axis points at the viewer). The window gives axes such that changing
// only angle i of the bone's BoneRotation is exactly that rotation (see
// MainWindow::gizmoFor): twist about W t, bend about W R_t b, side about
// W R_t R_b s, with W the bone's posed frame before the hand rotation.
//
// Pure geometry and painting on pixels given by a projector (a view's
// project()), so the views and the tests share it.
#include <QColor>
#include <QPointF>
#include <QStringList>
#include <QVector3D>
#include <array>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "skinning/bone_posing.h"

class QPainter;

namespace skinning::gui {

inline constexpr double kGizmoRadiusPixels = 60;  // the rings' radius on screen
inline constexpr double kGizmoPickPixels = 7;     // how far from a ring a press still grabs it
inline constexpr int kGizmoSamples = 96;          // points per ring

// ViewerSettings::gizmo: "auto" on screen only, "on" also in pictures, "off" never.
inline const QStringList kGizmoChoices = {"auto", "on", "off"};

struct GizmoRings {
  bool visible = false;     // on screen
  bool inPictures = false;  // also in render() (screenshots, recordings)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 3> axes{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                      Eigen::Vector3d::UnitZ()};  // unit, world: twist, bend, side
};

// The rings of `bone` posed by `posed` (forwardKinematics of a pose that includes
// the hand rotation `hand` of the bone): at its posed head, about W t, W R_t b and
// W R_t R_b s (see above). Visible, not in pictures.
GizmoRings gizmoRings(const Skeleton& skeleton, const SkeletonPose& posed, int bone, const BoneRotation& hand);

// Twist red, bend green, side blue (opaque, exact on the front half of a ring).
QColor gizmoColor(int ring);

// Pixel position (x, y) and depth (z in [0, 1]) of a world point.
using Projector = std::function<QVector3D(const Eigen::Vector3d&)>;

// The world radius whose circle about `center` projects kGizmoRadiusPixels wide
// (measured along `screenRight`, a unit world vector parallel to the image plane).
double gizmoWorldRadius(const GizmoRings& gizmo, const Projector& project, const Eigen::Vector3d& screenRight);

// kGizmoSamples + 1 world points of ring i (closed: the last is the first), radius r:
// center + r (u cos a + v sin a) with u = axes[i].unitOrthogonal(), v = axes[i] x u.
std::vector<Eigen::Vector3d> gizmoCircle(const GizmoRings& gizmo, int ring, double radius);

// The ring whose projection passes within kGizmoPickPixels of `pixel` (the
// nearest), or -1.
int gizmoRingAt(const GizmoRings& gizmo, const Projector& project, double radius, const QPointF& pixel);

// +1 when ring i's axis points away from the viewer, else -1: a rotation
// about the axis is sign * (the angle swept in widget coordinates, y down).
double gizmoDragSign(const GizmoRings& gizmo, const Projector& project, double radius, int ring);

// The angle (radians, in (-pi, pi]) swept around `center` from pixel `from` to `to`.
double sweptAngle(const QPointF& center, const QPointF& from, const QPointF& to);

// Draws the rings (the back halves faded; `highlighted` wider and lighter, -1 none).
void paintGizmo(QPainter& painter, const GizmoRings& gizmo, const Projector& project, double radius, int highlighted);

}  // namespace skinning::gui
