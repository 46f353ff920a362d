// ViewerPosing.*: posing by hand in the real window (part of test_viewer, under
// Xvfb). The rotation gizmo turns the selected bone by the angle a QTest drag
// sweeps around the ring's projected centre and orbits the camera off the rings;
// its rings are in the picture only when asked; several bones posed at once are
// Session::deform's result for the combined pose; keys make a clip that plays
// SLERP between them and is saved as pose.dmat + times.dmat and as glTF, read
// back through Animation::load and the glTF reader.
#include <gtest/gtest.h>

#include <QApplication>
#include <QComboBox>
#include <QSlider>
#include <QTest>
#include <QTreeWidget>
#include <cmath>
#include <filesystem>

#include "experiment.h"
#include "main_window.h"
#include "mesh_view.h"
#include "rotation_gizmo.h"
#include "scratch_folder.h"
#include "skinning/bone_posing.h"
#include "skinning/workbench.h"

using namespace skinning;
namespace fs = std::filesystem;

PluginManager& plugins();  // test_viewer.cpp's: the default plugins, loaded once

namespace {

// The default character at rest, view 1 with `deformer`, bone 1 selected.
gui::ViewerSettings restPose(const char* deformer) {
  gui::ViewerSettings s;
  s.dataset = SKINNING_SOURCE_DATA_DIR "/default";
  s.views.front().deformer = MethodChoice{deformer, {}};
  s.poseSource = "rest";
  s.bone = 1;
  return s;
}

void showWindow(gui::MainWindow& window) {
  window.resize(1300, 800);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
}

double angleOf(const BoneRotation& r, int ring) { return ring == 0 ? r.twist : ring == 1 ? r.bend : r.side; }

// The signed angle from a to b about c, in the widget's coordinates (y down), computed here with atan2 of cross and
// dot.
double signedAngle(const QPointF& c, const QPointF& a, const QPointF& b) {
  const double ax = a.x() - c.x(), ay = a.y() - c.y(), bx = b.x() - c.x(), by = b.y() - c.y();
  return std::atan2(ax * by - ay * bx, ax * bx + ay * by);
}

double rotationDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

// A session of the window's methods, made here (the same plugins, the same character).
std::unique_ptr<Session> sessionOf(const char* deformer) {
  const Registry& r = plugins().registry();
  static std::shared_ptr<Workbench> bench =
      Workbench::create(r, std::make_shared<const Character>(loadCharacter(r, SKINNING_SOURCE_DATA_DIR "/default")));
  return bench->session(bench->resolve({{}, {}, {deformer, {}}}));
}

}  // namespace

// Dragging each ring along its own projected circle turns the bone about that
// axis by the swept angle; the other two angles stay; the sliders follow.
TEST(ViewerPosing, DraggingARingTurnsTheBoneByTheSweptAngle) {
  gui::ViewerSettings s = restPose("rigid");
  // Oblique, so that every ring has a stretch of 60 degrees clear of the others
  // under the mouse. The search below is sensitive to the framing: with the
  // framing to what the animation sweeps, 35 / 25 left the side ring covered.
  s.yaw = 40;
  s.pitch = 30;
  gui::MainWindow window(plugins(), s);
  showWindow(window);
  window.selectBone(1);
  gui::MeshView* view = window.view(0);
  ASSERT_TRUE(view->gizmo().visible);
  const double radius = view->gizmoRadius();
  ASSERT_GT(radius, 0);
  const QVector3D c3 = view->project(view->gizmo().center);
  const QPointF center(c3.x(), c3.y());
  const Character c = Character::load(SKINNING_SOURCE_DATA_DIR "/default");
  // Bone 1's posed tail under the window's hand rotations (rest pose below them).
  auto tail = [&] {
    PoseParameters p = PoseParameters::rest(c.skeleton.boneCount());
    applyBoneRotations(c.skeleton, window.boneRotations(), p);
    Eigen::MatrixXd heads, tails;
    posedBones(c.skeleton, forwardKinematics(c.skeleton, p), heads, tails);
    return Eigen::Vector3d(tails.row(1).transpose());
  };
  int dragged = 0;
  for (int ring = 0; ring < 3; ++ring) {
    SCOPED_TRACE("ring " + std::to_string(ring));
    // The rings as they are now (a twist turns the bend and side rings with the bone).
    const gui::GizmoRings gizmo = view->gizmo();
    // The ring's circle, computed here: center + r (u cos a + v sin a).
    const Eigen::Vector3d axis = gizmo.axes[static_cast<std::size_t>(ring)];
    const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
    auto onRing = [&](double degrees) {
      const double a = degrees * M_PI / 180.0;
      const QVector3D p = view->project(gizmo.center + radius * (std::cos(a) * u + std::sin(a) * v));
      return QPointF(p.x(), p.y());
    };
    // A stretch of 60 degrees that sweeps at least 30 on screen, stays away from
    // the centre (the ring not seen edge-on) and starts where this ring, not
    // another, is under the mouse.
    double start = -1;
    for (double a = 0; a < 360 && start < 0; a += 5) {
      bool open = std::abs(signedAngle(center, onRing(a), onRing(a + 60))) > 30 * M_PI / 180;
      for (double b = a; b <= a + 60; b += 5) {
        const QPointF p = onRing(b);
        open = open && std::hypot(p.x() - center.x(), p.y() - center.y()) > 25;
      }
      if (open && view->gizmoRingAt(onRing(a).toPoint()) == ring) start = a;
    }
    if (start < 0) continue;  // seen edge-on from this camera
    ++dragged;
    std::vector<QPoint> path;
    for (double b = start; b <= start + 60 + 1e-9; b += 5) path.push_back(onRing(b).toPoint());
    // A rotation about an axis pointing away from the viewer turns the same way as
    // the widget's y-down angles; towards the viewer, the other way.
    const double sign = view->project(gizmo.center + radius * axis).z() > view->project(gizmo.center).z() ? 1.0 : -1.0;
    double swept = 0;  // over the pixels actually sent
    for (std::size_t k = 1; k < path.size(); ++k) swept += signedAngle(center, QPointF(path[k - 1]), QPointF(path[k]));
    const double continuous = signedAngle(center, onRing(start), onRing(start + 60));
    const BoneRotation before = window.boneRotations()[1];
    const Eigen::Vector3d tailBefore = tail();
    // Hovering highlights the ring.
    QTest::mouseMove(view, path.front());
    EXPECT_EQ(view->highlightedRing(), ring);
    QTest::mousePress(view, Qt::LeftButton, Qt::NoModifier, path.front());
    for (std::size_t k = 1; k < path.size(); ++k) QTest::mouseMove(view, path[k]);
    QTest::mouseRelease(view, Qt::LeftButton, Qt::NoModifier, path.back());
    const BoneRotation after = window.boneRotations()[1];
    const double change = angleOf(after, ring) - angleOf(before, ring);
    EXPECT_NEAR(change, sign * swept * 180.0 / M_PI, 1e-9) << "the angle swept over the pixels sent";
    // Against the continuous circle: each end point is rounded by at most 0.5 px
    // in x and y (0.71 px), which turns it by at most asin(0.71 / its distance
    // from the centre) about the centre.
    auto bound = [&](const QPointF& p) {
      return std::asin(0.7072 / std::hypot(p.x() - center.x(), p.y() - center.y()));
    };
    EXPECT_NEAR(change * M_PI / 180.0, sign * continuous, bound(onRing(start)) + bound(onRing(start + 60)));
    EXPECT_GT(std::abs(change), 10.0);
    // The bone turned about the ring's axis through the joint by that angle.
    const Eigen::Vector3d expectedTail =
        gizmo.center + Eigen::AngleAxisd(change * M_PI / 180.0, axis) * (tailBefore - gizmo.center);
    EXPECT_LT((tail() - expectedTail).norm(), 1e-9 * (1 + expectedTail.norm()));
    for (int other = 0; other < 3; ++other)
      if (other != ring) {
        EXPECT_EQ(angleOf(after, other), angleOf(before, other));
      }
    const char* sliders[] = {"twist", "bend", "side"};
    EXPECT_EQ(window.findChild<QSlider*>(sliders[ring])->value(), std::lround(angleOf(after, ring)));
  }
  EXPECT_EQ(dragged, 3) << "seen obliquely, no ring is edge-on";

  // A drag that starts off the rings orbits the camera and leaves the bone.
  const BoneRotation posed = window.boneRotations()[1];
  QPoint off(view->width() - 20, 20);
  ASSERT_EQ(view->gizmoRingAt(off), -1);
  const gui::CameraState camera = window.currentSettings().camera.value_or(gui::CameraState{});
  QTest::mousePress(view, Qt::LeftButton, Qt::NoModifier, off);
  QTest::mouseMove(view, off - QPoint(60, 0));
  QTest::mouseRelease(view, Qt::LeftButton, Qt::NoModifier, off - QPoint(60, 0));
  const gui::CameraState orbited = window.currentSettings().camera.value_or(gui::CameraState{});
  EXPECT_NE(orbited.yaw, camera.yaw) << "the drag orbited";
  EXPECT_EQ(window.boneRotations()[1].twist, posed.twist);
  EXPECT_EQ(window.boneRotations()[1].bend, posed.bend);
  EXPECT_EQ(window.boneRotations()[1].side, posed.side);
}

// The rings' colours are drawn around the joint when the gizmo is in pictures,
// and absent when it is off, or on screen only ("auto", the default).
TEST(ViewerPosing, TheGizmoRingsAreInThePictureOnlyWhenAsked) {
  gui::ViewerSettings s = restPose("rigid");
  s.gizmo = "on";
  s.showMesh = false;  // the rings over the background and the skeleton
  gui::MainWindow window(plugins(), s);
  showWindow(window);
  auto ringPixels = [&](const QImage& image) {
    const QVector3D c = window.view(0)->project(window.view(0)->gizmo().center);
    const int reach = static_cast<int>(gui::kGizmoRadiusPixels) + 8;
    std::array<int, 3> counts{0, 0, 0};
    for (int y = std::max(0, int(c.y()) - reach); y < std::min(image.height(), int(c.y()) + reach); ++y)
      for (int x = std::max(0, int(c.x()) - reach); x < std::min(image.width(), int(c.x()) + reach); ++x)
        for (int ring = 0; ring < 3; ++ring)
          if (image.pixelColor(x, y) == gui::gizmoColor(ring)) ++counts[static_cast<std::size_t>(ring)];
    return counts;
  };
  const std::array<int, 3> on = ringPixels(window.renderAt(0.0));
  for (int ring = 0; ring < 3; ++ring) EXPECT_GT(on[static_cast<std::size_t>(ring)], 20) << "ring " << ring;
  for (const char* choice : {"off", "auto"}) {
    window.findChild<QComboBox*>("gizmo")->setCurrentText(choice);
    const std::array<int, 3> none = ringPixels(window.renderAt(0.0));
    for (int ring = 0; ring < 3; ++ring)
      EXPECT_EQ(none[static_cast<std::size_t>(ring)], 0) << choice << " ring " << ring;
  }
  EXPECT_TRUE(window.view(0)->gizmo().visible) << "auto: on screen";
  window.findChild<QComboBox*>("gizmo")->setCurrentText("off");
  EXPECT_FALSE(window.view(0)->gizmo().visible);
}

// Two bones posed by hand, one after the other: both rotations are kept, the tree
// marks them, and the frame is Session::deform's at the combined pose, exactly.
TEST(ViewerPosing, SeveralBonesPosedAtOnceAreOnePose) {
  gui::MainWindow window(plugins(), restPose("lbs"));
  showWindow(window);
  window.selectBone(1);
  window.findChild<QSlider*>("twist")->setValue(40);
  window.selectBone(3);
  window.findChild<QSlider*>("bend")->setValue(-25);
  window.findChild<QSlider*>("side")->setValue(15);
  ASSERT_EQ(window.boneRotations()[1].twist, 40) << "kept when another bone is selected";
  window.renderAt(0.0);
  // The pose, built here from the bone axes.
  const Character c = Character::load(SKINNING_SOURCE_DATA_DIR "/default");
  PoseParameters pose = PoseParameters::rest(c.skeleton.boneCount());
  auto about = [](const Eigen::Vector3d& axis, double degrees) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * M_PI / 180.0, axis));
  };
  const BoneAxes a1 = boneAxes(c.skeleton, 1), a3 = boneAxes(c.skeleton, 3);
  pose.local[1] = about(a1.twist, 40);
  pose.local[3] = about(a3.bend, -25) * about(a3.side, 15);
  PoseParameters combined = PoseParameters::rest(c.skeleton.boneCount());
  applyBoneRotations(c.skeleton, window.boneRotations(), combined);
  for (int b = 0; b < c.skeleton.boneCount(); ++b) EXPECT_LT(rotationDistance(combined.local[b], pose.local[b]), 1e-12);
  Eigen::MatrixXd expected;
  sessionOf("lbs")->deform(combined, expected);
  ASSERT_EQ(window.frameVertices(0).rows(), expected.rows());
  EXPECT_TRUE(window.frameVertices(0) == expected) << "Session::deform's result, exactly";
  // The tree marks the posed bones, bold, with the angles.
  int marked = 0;
  for (QTreeWidgetItemIterator it(window.findChild<QTreeWidget*>("boneTree")); *it; ++it) {
    const int b = (*it)->data(0, Qt::UserRole).toInt();
    EXPECT_EQ((*it)->font(0).bold(), b == 1 || b == 3) << b;
    if ((*it)->font(0).bold()) ++marked;
    if (b == 3) {
      EXPECT_EQ((*it)->text(2), "twist 0.0, bend -25.0, side 15.0");
    }
  }
  EXPECT_EQ(marked, 2);
  // The experiment file keeps both and gives them back; "Reset all" clears them.
  skinning::test::ScratchFolder dir("vpo");
  window.saveExperiment(QString::fromStdString((dir / "posed.json").string()));
  const gui::ViewerSettings read = gui::readExperiment(QString::fromStdString((dir / "posed.json").string()));
  ASSERT_GE(read.boneRotations.size(), 4u);
  EXPECT_EQ(read.boneRotations[1].twist, 40);
  EXPECT_EQ(read.boneRotations[3].bend, -25);
  EXPECT_EQ(read.boneRotations[3].side, 15);
  gui::MainWindow again(plugins(), read);
  showWindow(again);
  again.renderAt(0.0);
  EXPECT_TRUE(again.frameVertices(0) == expected) << "the experiment gives the same frame";
  window.resetAllBones();
  for (const BoneRotation& r : window.boneRotations()) EXPECT_TRUE(r.isIdentity());
  window.renderAt(0.0);
  Eigen::MatrixXd rest;
  sessionOf("lbs")->deform(PoseParameters::rest(c.skeleton.boneCount()), rest);
  EXPECT_TRUE(window.frameVertices(0) == rest) << "the rest pose again";
}

// Keys make a clip: at a key's time its pose, halfway between two keys the SLERP
// of their rotations; saved as pose.dmat + times.dmat and as glTF, both read back.
TEST(ViewerPosing, KeysMakeAClipSavedAsCourseFilesAndGltf) {
  gui::MainWindow window(plugins(), restPose("lbs"));
  showWindow(window);
  const Character c = Character::load(SKINNING_SOURCE_DATA_DIR "/default");
  const int K = c.skeleton.boneCount();
  window.setBoneRotation(1, {30, 0, 0});
  window.renderAt(0.2);
  EXPECT_EQ(window.addKey(), 0);
  window.setBoneRotation(1, {-20, 40, 0});
  window.setBoneRotation(3, {0, 0, 50});
  window.renderAt(1.0);
  EXPECT_EQ(window.addKey(), 1);
  // Keyed again at the same time: replaced, not added.
  window.setBoneRotation(3, {0, 0, 60});
  EXPECT_EQ(window.addKey(), 1);
  ASSERT_EQ(window.keys().size(), 2);
  EXPECT_EQ(window.keys().keys()[1].bones[3].side, 60);
  EXPECT_EQ(window.findChild<QTreeWidget*>("keyList")->topLevelItemCount(), 2);
  EXPECT_EQ(window.findChild<QTreeWidget*>("keyList")->topLevelItem(1)->text(1), "1, 3");
  window.resetAllBones();
  auto* pose = window.findChild<QComboBox*>("pose");
  pose->setCurrentIndex(pose->findData("clip"));
  const std::unique_ptr<Session> lbs = sessionOf("lbs");
  // The rotations of the keys, computed here.
  auto q = [&](int bone, const BoneRotation& r) { return boneRotation(c.skeleton, bone, r); };
  const Eigen::Quaterniond a1 = q(1, {30, 0, 0}), b1 = q(1, {-20, 40, 0}), b3 = q(3, {0, 0, 60});
  auto frameAt = [&](double t) {
    window.renderAt(t);
    return window.frameVertices(0);
  };
  auto deformed = [&](const std::vector<Eigen::Quaterniond>& local) {
    PoseParameters p = PoseParameters::rest(K);
    p.local = local;
    Eigen::MatrixXd V;
    lbs->deform(p, V);
    return V;
  };
  std::vector<Eigen::Quaterniond> atKey(static_cast<std::size_t>(K), Eigen::Quaterniond::Identity());
  atKey[1] = b1;
  atKey[3] = b3;
  EXPECT_LT((frameAt(1.0) - deformed(atKey)).cwiseAbs().maxCoeff(), 1e-12) << "the second key's pose";
  std::vector<Eigen::Quaterniond> half(static_cast<std::size_t>(K), Eigen::Quaterniond::Identity());
  half[1] = a1.slerp(0.5, b1);
  half[3] = Eigen::Quaterniond::Identity().slerp(0.5, b3);
  EXPECT_LT((frameAt(0.6) - deformed(half)).cwiseAbs().maxCoeff(), 1e-12) << "halfway: Eigen's SLERP";

  // pose.dmat + times.dmat, read back through Animation::load.
  skinning::test::ScratchFolder dir("vpk");
  window.saveClip(QString::fromStdString((dir / "clip" / "pose.dmat").string()));
  const Animation course = Animation::load(c.skeleton, dir / "clip" / "pose.dmat", "", dir / "clip" / "times.dmat");
  ASSERT_EQ(course.frameCount(), 2);
  for (int l = 0; l < 2; ++l) {
    const PoseParameters expected = window.keys().keyPose(c.skeleton, l);
    for (int b = 0; b < K; ++b) EXPECT_LT(rotationDistance(course.rotation(l, b), expected.local[b]), 1e-12);
  }
  EXPECT_NEAR(course.clip()->keyTimes().back(), 0.8, 1e-12);

  // glTF: view 1's rig with the clip; the reader gives the joints' rotations back
  // to float precision (components rounded to float: 2^-24 relative, so 1e-6).
  const fs::path gltf = dir / "clip.glb";
  window.saveClip(QString::fromStdString(gltf.string()));
  const Character back = loadCharacter(plugins().registry(), gltf);
  ASSERT_TRUE(back.animation);
  ASSERT_EQ(back.skeleton.boneCount(), K);
  for (int l = 0; l < 2; ++l) {
    const double t = window.keys().keys()[static_cast<std::size_t>(l)].time - 0.2;
    const PoseParameters read = back.animation->sample(t, back.animation->defaultDuration());
    const PoseParameters expected = window.keys().keyPose(c.skeleton, l);
    for (int b = 0; b < K; ++b) EXPECT_LT(rotationDistance(read.local[b], expected.local[b]), 1e-6) << l << " " << b;
  }
  // Loaded back as keys (the glTF's key times start at 0).
  window.loadClip(QString::fromStdString(gltf.string()));
  ASSERT_EQ(window.keys().size(), 2);
  EXPECT_NEAR(window.keys().keys()[1].time, 0.8, 1e-6);
  EXPECT_EQ(pose->currentData().toString(), "clip");
  for (int b = 0; b < K; ++b)
    EXPECT_LT(rotationDistance(window.keys().keyPose(c.skeleton, 1).local[b], atKey[static_cast<std::size_t>(b)]),
              1e-6);
  // The experiment file keeps the keys and the pose source.
  window.saveExperiment(QString::fromStdString((dir / "keys.json").string()));
  const gui::ViewerSettings read = gui::readExperiment(QString::fromStdString((dir / "keys.json").string()));
  ASSERT_EQ(read.keys.size(), 2u);
  EXPECT_EQ(read.poseSource, "clip");
  EXPECT_NEAR(read.keys[1].bones[3].side, window.keys().keys()[1].bones[3].side, 1e-12);
  // Delete and move.
  window.renderAt(0.5);
  window.moveKeyToCurrentTime(1);
  EXPECT_EQ(window.keys().keys()[1].time, 0.5);
  window.removeKey(0);
  EXPECT_EQ(window.keys().size(), 1);
}
