// MainWindow: posing by hand like an animator. The rotation gizmo of the
// selected joint (rotation_gizmo.h), the hand rotations of any number of bones
// (marked in the bone tree), and keyed clips: keys of the hand pose at chosen
// times, played by the pose source "clip" (SLERP between keys, keyed_clip.h),
// saved and loaded as a course clip (pose.dmat + times.dmat) or glTF.
#include <QComboBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFont>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "main_window_parts.h"
#include "skinning/error.h"
#include "skinning/frame_export.h"

namespace skinning::gui {

namespace {
// An angle in (-180, 180] degrees.
double wrapDegrees(double degrees) {
  degrees = std::fmod(degrees, 360.0);
  if (degrees > 180) degrees -= 360;
  if (degrees <= -180) degrees += 360;
  return degrees;
}

QString anglesText(const BoneRotation& r) {
  return QString("twist %1, bend %2, side %3").arg(r.twist, 0, 'f', 1).arg(r.bend, 0, 'f', 1).arg(r.side, 0, 'f', 1);
}
}  // namespace

QWidget* MainWindow::buildKeyControls() {
  auto* box = new QGroupBox("Keys (a clip posed by hand)");
  auto* layout = new QVBoxLayout(box);
  auto* gizmoRow = new QHBoxLayout;
  gizmoCombo_ = new QComboBox;
  gizmoCombo_->setObjectName("gizmo");
  gizmoCombo_->addItems(kGizmoChoices);
  gizmoCombo_->setCurrentText(settings_.gizmo);
  gizmoCombo_->setToolTip(
      "The rotation gizmo on the selected joint: drag a ring (red twist, green bend, blue side) to turn the bone "
      "about that axis. auto: on screen, not in pictures; on: in pictures too; off: hidden");
  connect(gizmoCombo_, &QComboBox::currentIndexChanged, this, &MainWindow::refreshFrame);
  gizmoRow->addWidget(new QLabel("rotation gizmo"));
  gizmoRow->addWidget(gizmoCombo_, 1);
  layout->addLayout(gizmoRow);

  keyList_ = new QTreeWidget;
  keyList_->setObjectName("keyList");
  keyList_->setHeaderLabels({"time (s)", "bones posed"});
  keyList_->setRootIsDecorated(false);
  keyList_->setMinimumHeight(90);
  keyList_->header()->setStretchLastSection(true);
  // Double click: go to the key's time.
  connect(keyList_, &QTreeWidget::itemDoubleClicked, this, [this](QTreeWidgetItem* item) {
    const int i = keyList_->indexOfTopLevelItem(item);
    if (i < 0 || i >= keys_.size()) return;
    time_ = std::clamp(keys_.keys()[static_cast<std::size_t>(i)].time, 0.0, duration());
    syncTimeSlider();
    refreshFrame();
  });
  layout->addWidget(keyList_);

  auto selectedKey = [this] { return keyList_->indexOfTopLevelItem(keyList_->currentItem()); };
  auto button = [&](const QString& text, const QString& name, const QString& tip, auto action) {
    auto* b = new QPushButton(text);
    b->setObjectName(name);
    b->setToolTip(tip);
    connect(b, &QPushButton::clicked, this, action);
    return b;
  };
  auto* row = new QHBoxLayout;
  row->addWidget(button("Key", "key", "Store the hand pose of every bone at the current time (replaces a key there)",
                        [this] { addKey(); }));
  row->addWidget(button("Delete key", "deleteKey", "Remove the key selected in the list", [this, selectedKey] {
    if (selectedKey() >= 0) removeKey(selectedKey());
  }));
  row->addWidget(button("Move key here", "moveKey", "Move the selected key to the current time", [this, selectedKey] {
    if (selectedKey() >= 0) moveKeyToCurrentTime(selectedKey());
  }));
  layout->addLayout(row);
  auto* files = new QHBoxLayout;
  // A file from the dialog, then `use` it; a failure is reported in the log.
  auto withFile = [this](const QString& file, void (MainWindow::*use)(const QString&)) {
    if (file.isEmpty()) return;
    try {
      (this->*use)(file);
    } catch (...) {
      appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
    }
  };
  files->addWidget(
      button("Save clip...", "saveClip", "pose.dmat + times.dmat (a folder), or glTF (view 1's rig)", [this, withFile] {
        withFile(QFileDialog::getSaveFileName(this, "Save the keyed clip", "clip.glb",
                                              "glTF (*.glb *.gltf);;Course clip folder (pose.dmat)"),
                 &MainWindow::saveClip);
      }));
  files->addWidget(
      button("Load clip...", "loadClip", "Keys from a glTF clip or a pose.dmat (+ times.dmat)", [this, withFile] {
        withFile(QFileDialog::getOpenFileName(this, "Load a clip", QFileInfo(settings_.dataset).path(),
                                              "Clips (*.glb *.gltf pose.dmat)"),
                 &MainWindow::loadClip);
      }));
  layout->addLayout(files);
  return box;
}

// ---------------------------------------------------------------------------
// Hand rotations of several bones

void MainWindow::markPosedBones() {
  const QSignalBlocker block(boneTree_);
  for (QTreeWidgetItemIterator it(boneTree_); *it; ++it) {
    const int b = (*it)->data(0, Qt::UserRole).toInt();
    const bool posed = b >= 0 && b < static_cast<int>(boneRotations_.size()) &&
                       !boneRotations_[static_cast<std::size_t>(b)].isIdentity();
    QFont font = (*it)->font(0);
    font.setBold(posed);
    for (int column = 0; column < 3; ++column) (*it)->setFont(column, font);
    (*it)->setText(2, posed ? anglesText(boneRotations_[static_cast<std::size_t>(b)]) : QString());
  }
}

void MainWindow::resetAllBones() {
  boneRotations_.assign(boneRotations_.size(), BoneRotation{});
  syncBoneSliders();
  markPosedBones();
  refreshFrame();
}

GizmoRings MainWindow::gizmoFor(int bone, const PoseParameters& pose) const {
  GizmoRings g;
  const QString choice = gizmoCombo_->currentText();
  if (!character_ || choice == "off" || bone < 0 || bone >= character_->skeleton.boneCount()) return g;
  const BoneRotation r =
      bone < static_cast<int>(boneRotations_.size()) ? boneRotations_[static_cast<std::size_t>(bone)] : BoneRotation{};
  g = gizmoRings(character_->skeleton, forwardKinematics(character_->skeleton, pose), bone, r);
  g.inPictures = choice == "on";
  return g;
}

void MainWindow::dragGizmo(int ring, double degrees) {
  const int bone = selectedBone();
  if (bone < 0 || bone >= static_cast<int>(boneRotations_.size()) || ring < 0 || ring > 2) return;
  BoneRotation r = boneRotations_[static_cast<std::size_t>(bone)];
  double& angle = ring == 0 ? r.twist : ring == 1 ? r.bend : r.side;
  angle = wrapDegrees(angle + degrees);
  setBoneRotation(bone, r);
}

// ---------------------------------------------------------------------------
// Keys

int MainWindow::addKey() {
  if (!character_) return -1;
  KeyedClip keys = keys_;
  PoseKey key;
  key.time = time_;
  key.bones = boneRotations_;
  const int posed = key.posedBoneCount();
  const int i = keys.setKey(std::move(key));
  setKeys(std::move(keys));
  appendLog(QString("key at t = %1 s: %2 bones posed").arg(time_, 0, 'f', 3).arg(posed));
  return i;
}

void MainWindow::removeKey(int i) {
  if (i < 0 || i >= keys_.size()) return;
  KeyedClip keys = keys_;
  keys.removeKey(i);
  setKeys(std::move(keys));
}

void MainWindow::moveKeyToCurrentTime(int i) {
  if (i < 0 || i >= keys_.size()) return;
  KeyedClip keys = keys_;
  keys.moveKey(i, time_);
  setKeys(std::move(keys));
}

void MainWindow::setKeys(KeyedClip keys) {
  keys_ = std::move(keys);
  keyedClip_ = keys_.empty() || !character_ ? nullptr : keys_.clip(character_->skeleton);
  updateKeyList();
  refreshFrame();
}

void MainWindow::updateKeyList() {
  keyList_->clear();
  for (const PoseKey& key : keys_.keys()) {
    QStringList bones;
    for (std::size_t b = 0; b < key.bones.size(); ++b)
      if (!key.bones[b].isIdentity()) bones << QString::number(b);
    auto* item = new QTreeWidgetItem(keyList_);
    item->setText(0, QString::number(key.time, 'f', 3));
    item->setText(1, bones.isEmpty() ? QString("none (the rest pose)") : bones.join(", "));
  }
}

void MainWindow::saveClip(const QString& path) {
  if (!character_) throw Error("no character is loaded");
  if (keys_.empty()) throw Error(path.toStdString() + ": there are no keys to save (press Key, or --key)");
  const std::filesystem::path file = path.toStdString();
  if (!isCharacterFile(file)) {
    writeKeyedClipFolder(keyedClipFolder(file), character_->skeleton, keys_);
    appendLog(QString("wrote the clip (%1 keys) as pose.dmat and times.dmat into %2")
                  .arg(keys_.size())
                  .arg(QString::fromStdString(keyedClipFolder(file).string())));
    return;
  }
  writerFor(plugins_.registry(), file);  // an unknown extension fails before any work
  if (!pipeline_ || pipeline_->views.empty() || !pipeline_->views[0]->session)
    throw Error(path.toStdString() + ": view 1's methods are not set up (its rig is what the file holds)");
  Session& session = *pipeline_->views[0]->session;
  if (!session.deformerInfo()->capabilities.exportsAsSkinnedRig)
    throw Error(path.toStdString() + ": view 1's deformer cannot be written as a skinned rig (use lbs)");
  std::vector<double> times;
  std::vector<PoseParameters> poses;
  const double first = keys_.keys().front().time;
  for (int l = 0; l < keys_.size(); ++l) {
    times.push_back(keys_.keys()[static_cast<std::size_t>(l)].time - first);
    poses.push_back(keys_.keyPose(character_->skeleton, l));
  }
  writeCharacterFile(plugins_.registry(), file, animationExport(session, std::move(times), std::move(poses), true));
  appendLog(QString("wrote the clip (%1 keys) as %2, view 1's rig").arg(keys_.size()).arg(path));
}

void MainWindow::loadClip(const QString& path) {
  if (!character_) throw Error("no character is loaded");
  setKeys(readKeyedClip(plugins_.registry(), character_->skeleton, path.toStdString()));
  poseCombo_->setCurrentIndex(poseCombo_->findData("clip"));
  appendLog(QString("clip %1: %2 keys").arg(displayName(path)).arg(keys_.size()));
}

}  // namespace skinning::gui
