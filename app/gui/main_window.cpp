#include "main_window.h"

#include <QAbstractSpinBox>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QSplitter>
#include <QStandardItemModel>
#include <QStatusBar>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "colors.h"
#include "main_window_parts.h"
#include "references.h"
#include "skinning/error.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"

namespace skinning::gui {

namespace {
const char* kViewNames[kMaxViews] = {"viewA", "viewB", "viewC", "viewD"};

// Space plays and pauses wherever the focus is, except in text fields.
class SpaceFilter : public QObject {
 public:
  SpaceFilter(QWidget* window, std::function<void()> toggle)
      : QObject(window), window_(window), toggle_(std::move(toggle)) {}
  bool eventFilter(QObject* object, QEvent* event) override {
    if ((event->type() == QEvent::KeyPress || event->type() == QEvent::ShortcutOverride) &&
        static_cast<QKeyEvent*>(event)->key() == Qt::Key_Space && window_->isActiveWindow()) {
      QWidget* focus = QApplication::focusWidget();
      const bool textField =
          focus && qobject_cast<QLineEdit*>(focus) && !qobject_cast<QAbstractSpinBox*>(focus->parentWidget());
      if (!textField) {
        if (event->type() == QEvent::KeyPress && !static_cast<QKeyEvent*>(event)->isAutoRepeat()) toggle_();
        event->accept();
        return true;
      }
    }
    return QObject::eventFilter(object, event);
  }

 private:
  QWidget* window_;
  std::function<void()> toggle_;
};

// The box the character's animation sweeps, so it stays in view while it plays: every vertex moved rigidly by the
// bone it depends on most (its largest weight; without weights the bone nearest to it at rest) at up to 64 of the
// animation's reference frames, and the posed joints. Without an animation: the rest mesh. The bind-space rest mesh
// itself is left out when there is an animation: an imported file's bind space may lie elsewhere than where its
// clips play (CesiumMan is bound Z-up and plays Y-up), and framing both left the character in a corner.
// Output: lo, hi (3-vectors).
void sweptBox(const Character& c, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  const Eigen::MatrixXd& V = c.mesh.V;
  lo = V.colwise().minCoeff();
  hi = V.colwise().maxCoeff();
  const int K = c.skeleton.boneCount();
  if (!c.animation || c.animation->frameCount() == 0 || K == 0) return;
  Eigen::VectorXi bone(V.rows());
  if (c.weights && c.weights->rows() == V.rows() && c.weights->cols() == K) {
    for (Eigen::Index i = 0; i < V.rows(); ++i) c.weights->row(i).maxCoeff(&bone(i));
  } else {
    Eigen::MatrixXd heads, tails;
    posedBones(c.skeleton, forwardKinematics(c.skeleton, PoseParameters::rest(K)), heads, tails);
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int k = 0; k < K; ++k) {
        const Eigen::RowVector3d a = heads.row(k), d = tails.row(k) - heads.row(k);
        const double t = d.squaredNorm() > 0 ? std::clamp((V.row(i) - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
        const double distance = (V.row(i) - (a + t * d)).squaredNorm();
        if (distance < best) best = distance, bone(i) = k;
      }
    }
  }
  lo.setConstant(std::numeric_limits<double>::infinity());
  hi.setConstant(-std::numeric_limits<double>::infinity());
  const int frames = c.animation->frameCount(), samples = std::min(frames, 64);
  for (int s = 0; s < samples; ++s) {
    const int l = samples == 1 ? 0 : static_cast<int>(std::lround(double(s) * (frames - 1) / (samples - 1)));
    const SkeletonPose pose = forwardKinematics(c.skeleton, c.animation->frame(l));
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
      const Eigen::Matrix<double, 3, 4>& A = pose.affine[static_cast<std::size_t>(bone(i))];
      const Eigen::Vector3d p = A.leftCols<3>() * V.row(i).transpose() + A.col(3);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    Eigen::MatrixXd heads, tails;
    posedBones(c.skeleton, pose, heads, tails);
    for (const Eigen::MatrixXd* J : {&heads, &tails}) {
      lo = lo.cwiseMin(J->colwise().minCoeff().transpose());
      hi = hi.cwiseMax(J->colwise().maxCoeff().transpose());
    }
  }
}

}  // namespace

MainWindow::MainWindow(PluginManager& plugins, const ViewerSettings& settings)
    : plugins_(plugins), settings_(settings) {
  setWindowTitle("skinning viewer");  // with the dataset's name once loaded (setCharacter), never its path
  if (settings_.views.empty()) settings_.views.push_back(ViewSpec{});
  if (static_cast<int>(settings_.views.size()) > kMaxViews) settings_.views.resize(kMaxViews);
  auto* viewArea = new QWidget;
  viewGrid_ = new QGridLayout(viewArea);
  viewGrid_->setContentsMargins(0, 0, 0, 0);
  viewGrid_->setSpacing(2);
  for (int i = 0; i < kMaxViews; ++i) {
    auto* view = new MeshView(&camera_);
    view->setObjectName(kViewNames[i]);
    connect(view, &MeshView::clicked, this, [this, i](QPoint p, Qt::KeyboardModifiers modifiers) {
      if (modifiers & Qt::ControlModifier)
        pickVertex(i, p);
      else
        pickBone(i, p);
    });
    connect(view, &MeshView::gizmoDragged, this, &MainWindow::dragGizmo);
    views_.push_back(view);
  }
  colorings_.resize(kMaxViews);
  frameV_.resize(kMaxViews);
  log_ = new QPlainTextEdit;
  log_->setObjectName("log");
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(500);
  log_->setMaximumHeight(150);
  auto* right = new QSplitter(Qt::Vertical);
  auto* viewer = new QWidget;
  auto* viewerLayout = new QVBoxLayout(viewer);
  viewerLayout->setContentsMargins(0, 0, 0, 0);
  viewerLayout->addWidget(viewArea, 1);
  viewerLayout->addWidget(buildAnimationBar());
  right->addWidget(viewer);
  right->addWidget(buildMetricsPanel());
  right->addWidget(log_);
  right->setStretchFactor(0, 5);
  right->setStretchFactor(1, 2);
  right->setStretchFactor(2, 1);
  right->setSizes({500, 300, 90});  // in proportion: the views first, then the metrics panel, the log
  auto* main = new QSplitter;
  main->addWidget(buildControls());
  main->addWidget(right);
  main->setStretchFactor(1, 1);
  setCentralWidget(main);
  buildMenus();
  statusBar()->addPermanentWidget(timingLabel_);
  resize(1400, 860);
  qApp->installEventFilter(new SpaceFilter(this, [this] { playButton_->toggle(); }));

  setWarningSink([this](const std::string& message) {
    QMetaObject::invokeMethod(
        this, [this, m = QString::fromStdString(message)] { appendLog("warning: " + m); }, Qt::QueuedConnection);
  });
  for (const auto& failure : plugins_.failures())
    appendLog(QString("plugin refused: %1: %2")
                  .arg(QString::fromStdString(failure.file), QString::fromStdString(failure.reason)));
  connect(&watcher_, &QFutureWatcher<Pipeline*>::finished, this, &MainWindow::pipelineFinished);
  connect(&timer_, &QTimer::timeout, this, &MainWindow::tick);
  camera_.setAngles(settings_.yaw, settings_.pitch);
  camera_.setOrthographic(settings_.orthographic);
  populateMethods();
  applyMetricsSettings();
  time_ = settings_.time;
  if (settings_.character)
    setCharacter(settings_.dataset, std::move(settings_.character));
  else
    loadDataset(settings_.dataset);
}

MainWindow::~MainWindow() {
  setWarningSink({});
  if (cancel_) *cancel_ = true;
  watcher_.waitForFinished();
  // A set-up still running when the window closes: its result was never taken.
  if (busy_ && watcher_.future().resultCount() > 0) delete watcher_.result();
  if (metricsCancel_) *metricsCancel_ = true;
  metricsWatcher_.waitForFinished();
  if (metricsBusy_ && metricsWatcher_.future().resultCount() > 0) delete metricsWatcher_.result();
}

// ---------------------------------------------------------------------------
// Character

void MainWindow::chooseDataset() {
  const QString dir = QFileDialog::getExistingDirectory(this, "Open a character folder", settings_.dataset);
  if (!dir.isEmpty()) loadDataset(dir);
}

void MainWindow::chooseFile() {
  QStringList patterns;
  for (const auto& reader : plugins_.registry().characterReaders.all())
    for (const auto& e : reader.fileExtensions) patterns << "*" + QString::fromStdString(e);
  if (patterns.isEmpty()) {
    appendLog("error: no character reader plugin is loaded (see 'skinning plugins')");
    return;
  }
  const QString file = QFileDialog::getOpenFileName(this, "Open a character file", QFileInfo(settings_.dataset).path(),
                                                    "Characters (" + patterns.join(' ') + ")");
  if (!file.isEmpty()) loadDataset(file);
}

double MainWindow::initialDuration(const Character& c, double requested) {
  const double D = requested > 0 ? requested : c.animation ? c.animation->defaultDuration() : 2.0;
  return std::clamp(D, kMinDuration, kMaxDuration);
}

void MainWindow::loadDataset(const QString& dir) {
  std::shared_ptr<Character> loaded;
  try {
    loaded = std::make_shared<Character>(loadCharacter(plugins_.registry(), dir.toStdString(), settings_.animation));
  } catch (...) {
    // The current character (if any) stays.
    lastError_ = QString::fromStdString(currentExceptionMessage());
    appendLog("error: " + lastError_);
    setStatus("error: " + lastError_);
    return;
  }
  setCharacter(dir, std::move(loaded));
}

void MainWindow::setCharacter(const QString& dir, std::shared_ptr<Character> character) {
  // The results of the previous character do not fit this one (vertex count, bones).
  const bool sameCharacter = character == character_;
  character_ = std::move(character);
  if (!sameCharacter) {
    pipeline_.reset();
    // Handles and weights are computed once per method for this character, so a
    // deformer change binds only.
    workbench_ = Workbench::create(plugins_.registry(), character_);
    for (const auto& v : viewControls_)
      if (v->handles->property("followsDefault").toBool()) {
        const QSignalBlocker block(v->handles);
        v->handles->setCurrentText(QString::fromStdString(defaultHandleSelector(*character_)));
        v->handlesForm->setSpecs(plugins_.registry()
                                     .handleSelectors.get(v->handles->currentText().toStdString(), "handle selector")
                                     .parameters);
      }
    poseFileAnimation_.reset();
    keys_.clear();
    keyedClip_.reset();
    inspectedVertex_ = -1;
    composer_.reset();
  }
  settings_.dataset = dir;
  setWindowTitle("skinning viewer: " + displayName(dir));
  const Character& c = *character_;
  {
    const QSignalBlocker block(clipCombo_);
    clipCombo_->clear();
    for (std::size_t i = 0; i < c.clips.size(); ++i)
      clipCombo_->addItem(QString("%1: %2 (%3 s)")
                              .arg(i)
                              .arg(QString::fromStdString(c.clips[i].name))
                              .arg(c.clips[i].clip->duration(), 0, 'g', 4),
                          QString::number(i));
    if (c.clips.size() > 1) {
      clipCombo_->addItem("all clips one after another", QString("all"));
      if (clipOverlap(c).empty()) clipCombo_->addItem("all clips at once", QString("together"));
    }
    const int current = clipCombo_->findData(QString::fromStdString(c.animationChoice));
    clipCombo_->setCurrentIndex(current >= 0 ? current : 0);
    clipCombo_->setVisible(!c.clips.empty());
  }
  auto readMesh = [&](const QString& path, Eigen::MatrixXd& target) {
    target.resize(0, 3);
    if (path.isEmpty()) return;
    try {
      target = io::readObj(path.toStdString()).mesh.V;
      io::expectShape(path.toStdString(), target.rows(), target.cols(), c.mesh.vertexCount(), 3);
    } catch (...) {
      const QString message = QString::fromStdString(currentExceptionMessage());
      if (configurationError_.isEmpty()) configurationError_ = message;
      appendLog("error: " + message);
      target.resize(0, 3);
    }
  };
  readMesh(settings_.staticMesh, staticV_);
  readMesh(settings_.truthMesh, truthV_);
  truthSequence_.clear();
  if (!settings_.truthSequence.isEmpty()) {
    try {
      truthSequence_ = readTruthSequence(settings_.truthSequence, c.mesh.vertexCount());
    } catch (...) {
      const QString message = QString::fromStdString(currentExceptionMessage());
      if (configurationError_.isEmpty()) configurationError_ = message;
      appendLog("error: " + message);
    }
  }
  fillReferenceCombos();  // the examples of this character
  datasetLabel_->setText(QString("%1\n%2 vertices, %3 faces, %4 bones, %5 reference frames, %6 examples")
                             .arg(displayName(dir))
                             .arg(c.mesh.vertexCount())
                             .arg(c.mesh.faceCount())
                             .arg(c.skeleton.boneCount())
                             .arg(c.animation ? c.animation->frameCount() : 0)
                             .arg(c.examples.size()));
  const int K = c.skeleton.boneCount();
  boneRotations_.assign(static_cast<std::size_t>(K), BoneRotation{});
  for (std::size_t b = 0; b < settings_.boneRotations.size(); ++b) {
    if (b < boneRotations_.size()) {
      boneRotations_[b] = settings_.boneRotations[b];
    } else if (!settings_.boneRotations[b].isIdentity()) {
      const QString message =
          QString("posed bone %1 does not exist (the character has %2 bones); its rotation is not applied")
              .arg(b)
              .arg(K);
      if (configurationError_.isEmpty()) configurationError_ = message;
      appendLog("error: " + message);
    }
  }
  settings_.boneRotations.clear();  // applied once
  if (!settings_.keys.empty()) {
    KeyedClip keys;
    for (PoseKey key : settings_.keys) {
      for (std::size_t b = static_cast<std::size_t>(K); b < key.bones.size(); ++b)
        if (!key.bones[b].isIdentity() && configurationError_.isEmpty())
          configurationError_ = QString(
                                    "the key at t = %1 s poses bone %2, which does not exist (the character has "
                                    "%3 bones)")
                                    .arg(key.time)
                                    .arg(b)
                                    .arg(K);
      key.bones.resize(static_cast<std::size_t>(K));
      keys.setKey(std::move(key));
    }
    settings_.keys.clear();
    setKeys(std::move(keys));
  }
  {
    const QSignalBlocker block(boneSpin_);
    boneSpin_->setRange(0, std::max(0, K - 1));
    boneSpin_->setValue(std::clamp(settings_.bone, 0, std::max(0, K - 1)));
  }
  updateBoneTree();
  updatePoseSources();
  {
    const QSignalBlocker block(durationSpin_);
    durationSpin_->setValue(initialDuration(c, settings_.duration));
  }
  updateSurfaceModes();
  frameCharacter();
  explicitCamera_ = settings_.camera && (settings_.camera->center.allFinite() || settings_.camera->distance > 0);
  if (!settings_.camera && settings_.zoom != 1.0) {
    settings_.camera = camera_.state();
    settings_.camera->yaw = settings_.yaw;
    settings_.camera->pitch = settings_.pitch;
    settings_.camera->distance = 0;
  }
  if (settings_.camera) {
    // An experiment's or the command line's camera, applied once; a NaN center or
    // a zero distance keep the framed ones.
    CameraState state = *settings_.camera;
    const CameraState framed = camera_.state();
    if (!state.center.allFinite()) state.center = framed.center;
    if (!(state.distance > 0)) state.distance = framed.distance / std::max(1e-3, settings_.zoom);
    camera_.setState(state);
    settings_.camera.reset();
    settings_.zoom = 1.0;
  }
  if (!settings_.poseFile.isEmpty()) {
    loadPoseFile(settings_.poseFile);
    settings_.poseFile.clear();
  }
  time_ = std::clamp(time_, 0.0, duration());
  syncTimeSlider();
  appendLog("loaded " + displayName(dir));
  rebuild();
}

void MainWindow::updateSurfaceModes() {
  const Character& c = *character_;
  surface_ = characterSurface(c, displayName(QString::fromStdString(c.directory.string())));
  const Eigen::MatrixXd none(0, 2);
  for (MeshView* view : views_) {
    view->setTextureCoordinates(surface_.hasCoordinates ? *c.textureCoordinates : none);
    view->setTexture(surface_.texture);
  }
  if (!surface_.hasCoordinates && c.baseColorTexture) appendLog("note: " + surface_.textureProblem);
  if (surface_.hasCoordinates && !surface_.textureProblem.isEmpty() && c.baseColorTexture)
    appendLog("error: " + surface_.textureProblem);
  auto* model = qobject_cast<QStandardItemModel*>(colorCombo_->model());
  for (ColorMode mode : {ColorMode::Texture, ColorMode::Checker}) {
    QStandardItem* item = model ? model->item(static_cast<int>(mode)) : nullptr;
    if (!item) continue;
    const QString why = unavailableReason(mode, surface_);
    item->setEnabled(why.isEmpty());
    item->setToolTip(why.isEmpty() ? QString() : colorModeName(mode) + " is not available: " + why);
  }
  const auto current = parseColorMode(colorCombo_->currentText());
  if (current && !unavailableReason(*current, surface_).isEmpty()) {
    appendLog("color mode " + colorModeName(*current) + " is not available: " + unavailableReason(*current, surface_) +
              "; showing shading");
    const QSignalBlocker block(colorCombo_);
    colorCombo_->setCurrentText("shading");
  }
}

void MainWindow::frameCharacter() {
  if (!character_) return;
  Eigen::Vector3d lo, hi;
  sweptBox(*character_, lo, hi);
  camera_.frame(lo, hi);
}

void MainWindow::frameShownMeshes() {
  if (!character_ || explicitCamera_) return;
  const Eigen::MatrixXd& rest = character_->mesh.V;
  Eigen::Vector3d lo = rest.colwise().maxCoeff(), hi = rest.colwise().minCoeff();  // empty, then grown
  const int n = overlayCheck_->isChecked() ? std::min(2, viewCount()) : viewCount();
  for (int i = 0; i < n; ++i) {
    const Eigen::MatrixXd& V =
        frameV_[static_cast<std::size_t>(i)].rows() == rest.rows() ? frameV_[static_cast<std::size_t>(i)] : rest;
    lo = lo.cwiseMin(V.colwise().minCoeff().transpose());
    hi = hi.cwiseMax(V.colwise().maxCoeff().transpose());
  }
  camera_.refit(lo, hi);
}

void MainWindow::updateBoneTree() {
  const QSignalBlocker block(boneTree_);
  boneTree_->clear();
  if (!character_) return;
  const Character& c = *character_;
  std::vector<QTreeWidgetItem*> items(static_cast<std::size_t>(c.skeleton.boneCount()), nullptr);
  for (int b : c.skeleton.topologicalOrder()) {
    const QString name = b < static_cast<int>(c.boneNames.size()) ? QString::fromStdString(c.boneNames[b]) : QString();
    const int parent = c.skeleton.parent(b);
    auto* item = parent >= 0 && items[static_cast<std::size_t>(parent)]
                     ? new QTreeWidgetItem(items[static_cast<std::size_t>(parent)])
                     : new QTreeWidgetItem(boneTree_);
    item->setText(0, QString::number(b));
    item->setText(1, name);
    item->setData(0, Qt::UserRole, b);
    items[static_cast<std::size_t>(b)] = item;
  }
  boneTree_->expandAll();
  markPosedBones();
  const int bone = boneSpin_->value();
  if (bone >= 0 && bone < static_cast<int>(items.size()) && items[static_cast<std::size_t>(bone)])
    boneTree_->setCurrentItem(items[static_cast<std::size_t>(bone)]);
  syncBoneSliders();
}

void MainWindow::updatePoseSources() {
  const QSignalBlocker block(poseCombo_);
  poseCombo_->clear();
  poseCombo_->addItem("animation", "animation");
  poseCombo_->addItem("rest pose", "rest");
  poseCombo_->addItem("stress test of the selected bone", "stress");
  poseCombo_->addItem("keyed clip (the keys below)", "clip");
  for (std::size_t j = 0; character_ && j < character_->examples.size(); ++j)
    poseCombo_->addItem(QString("example %1 (%2)").arg(j).arg(QString::fromStdString(character_->examples[j].name)),
                        QString("example:%1").arg(j));
  QString wanted = settings_.poseSource;
  if (wanted == "example") wanted = QString("example:%1").arg(settings_.example);
  const int index = poseCombo_->findData(wanted);
  if (index < 0 && settings_.poseSource == "example" && configurationError_.isEmpty())
    configurationError_ = QString("example %1 does not exist (the character has %2 example poses)")
                              .arg(settings_.example)
                              .arg(character_ ? character_->examples.size() : 0);
  poseCombo_->setCurrentIndex(std::max(0, index));
}

void MainWindow::loadPoseFile(const QString& path) {
  if (!character_) return;
  try {
    poseFileAnimation_ = std::make_unique<Animation>(Animation::load(character_->skeleton, path.toStdString(), ""));
    settings_.poseFile = QString();
    poseFilePath_ = path;
    appendLog(
        QString("pose file %1: %2 reference frames").arg(displayName(path)).arg(poseFileAnimation_->frameCount()));
    poseCombo_->setCurrentIndex(poseCombo_->findData("animation"));
    refreshFrame();
  } catch (...) {
    const QString message = QString::fromStdString(currentExceptionMessage());
    if (configurationError_.isEmpty() && !isVisible()) configurationError_ = message;
    appendLog("error: " + message);
  }
}

// ---------------------------------------------------------------------------
// Time, pose, selection

double MainWindow::duration() const { return durationSpin_->value(); }

void MainWindow::syncTimeSlider() {
  const QSignalBlocker block(timeSlider_);
  const double D = duration();
  timeSlider_->setValue(static_cast<int>(std::lround(kSliderSteps * std::clamp(time_ / D, 0.0, 1.0))));
  const Character* c = character_.get();
  const int L = poseFileAnimation_ ? poseFileAnimation_->frameCount()
                                   : (c && c->animation && !c->animation->clip() ? c->animation->frameCount() : 0);
  timeSlider_->setTickInterval(L > 1 ? std::max(1, kSliderSteps / (L - 1)) : kSliderSteps / 10);
  timeLabel_->setText(QString("t = %1 / %2 s").arg(time_, 0, 'f', 3).arg(D, 0, 'g', 4));
}

void MainWindow::advance(double seconds) {
  time_ += seconds;
  if (time_ > duration()) {
    if (loopCheck_->isChecked()) {
      time_ = std::fmod(time_, duration());
    } else {
      time_ = duration();
      playButton_->setChecked(false);
    }
  }
  syncTimeSlider();
  refreshFrame();
}

void MainWindow::tick() {
  // A real clock: slow frames skip time instead of stretching the animation.
  const double elapsed = clock_.restart() / 1000.0;
  advance(std::min(elapsed, 0.25) * speedSpin_->value());
}

int MainWindow::selectedBone() const { return character_ ? boneSpin_->value() : -1; }

void MainWindow::selectBone(int bone) {
  if (!character_ || bone < 0 || bone >= character_->skeleton.boneCount()) return;
  if (boneSpin_->value() != bone) {
    const QSignalBlocker block(boneSpin_);
    boneSpin_->setValue(bone);
  }
  {
    const QSignalBlocker block(boneTree_);
    for (QTreeWidgetItemIterator it(boneTree_); *it; ++it)
      if ((*it)->data(0, Qt::UserRole).toInt() == bone) boneTree_->setCurrentItem(*it);
  }
  syncBoneSliders();
  recolor();
}

void MainWindow::syncBoneSliders() {
  const int bone = boneSpin_->value();
  const BoneRotation r = bone >= 0 && bone < static_cast<int>(boneRotations_.size())
                             ? boneRotations_[static_cast<std::size_t>(bone)]
                             : BoneRotation{};
  const QSignalBlocker b1(twistSlider_), b2(bendSlider_), b3(sideSlider_);
  twistSlider_->setValue(static_cast<int>(std::lround(r.twist)));
  bendSlider_->setValue(static_cast<int>(std::lround(r.bend)));
  sideSlider_->setValue(static_cast<int>(std::lround(r.side)));
}

void MainWindow::setBoneRotation(int bone, const BoneRotation& rotation) {
  if (bone < 0 || bone >= static_cast<int>(boneRotations_.size())) return;
  boneRotations_[static_cast<std::size_t>(bone)] = rotation;
  if (bone == selectedBone()) syncBoneSliders();
  markPosedBones();
  refreshFrame();
}

PoseParameters MainWindow::currentPose() const { return poseAt(time_); }

PoseParameters MainWindow::poseAt(double t) const {
  const Character& c = *character_;
  const int K = c.skeleton.boneCount();
  const QString source = poseCombo_->currentData().toString();
  PoseParameters p = PoseParameters::rest(K);
  if (source == "animation") {
    if (poseFileAnimation_)
      p = poseFileAnimation_->sample(t, duration());
    else if (c.animation)
      p = c.animation->sample(t, duration());
  } else if (source == "clip") {
    if (keyedClip_) p = keyedClipAt(*keyedClip_, keys_.keys().front().time, t);
  } else if (source == "stress") {
    p = stressPose(c.skeleton, std::clamp(boneSpin_->value(), 0, K - 1), t / duration());
  } else if (source.startsWith("example:")) {
    const int j = source.mid(8).toInt();
    if (j >= 0 && j < static_cast<int>(c.examples.size())) p = c.examples[static_cast<std::size_t>(j)].pose;
  }
  applyBoneRotations(c.skeleton, boneRotations_, p);
  return p;
}

const Eigen::MatrixXd* MainWindow::groundTruth(QString* name) const {
  const QString source = poseCombo_->currentData().toString();
  const bool edited =
      std::any_of(boneRotations_.begin(), boneRotations_.end(), [](const auto& r) { return !r.isIdentity(); });
  if (source.startsWith("example:") && !edited) {
    const int j = source.mid(8).toInt();
    if (j >= 0 && j < static_cast<int>(character_->examples.size())) {
      *name = "example " + QString::fromStdString(character_->examples[static_cast<std::size_t>(j)].name);
      return &character_->examples[static_cast<std::size_t>(j)].V;
    }
  }
  if (truthV_.rows() > 0) {
    *name = QFileInfo(settings_.truthMesh).fileName();
    return &truthV_;
  }
  return nullptr;
}

void MainWindow::recolor() {
  // Colors depend on the frame for the deformation measures; refreshFrame does all.
  refreshFrame();
}

// ---------------------------------------------------------------------------
// The frame

void MainWindow::refreshFrame() {
  if (!character_) return;
  const Character& c = *character_;
  const int n = viewCount();
  const bool ready = pipeline_ != nullptr;
  // The state of the widgets, for the composer.
  FrameInput input;
  input.character = &c;
  input.registry = &plugins_.registry();
  for (int i = 0; i < n; ++i) {
    ViewResult* result = ready && i < static_cast<int>(pipeline_->views.size())
                             ? pipeline_->views[static_cast<std::size_t>(i)].get()
                             : nullptr;
    input.views.push_back({result ? result->session.get() : nullptr, viewSpec(i),
                           result ? result->frameError : QString(),
                           viewControls_[static_cast<std::size_t>(i)]->reference->currentData().toString()});
  }
  input.ready = ready;
  input.busy = busy_;
  input.setupError = lastError_;
  input.pose = ready ? currentPose() : PoseParameters::rest(c.skeleton.boneCount());
  input.time = time_;
  input.duration = duration();
  input.atRest = poseCombo_->currentData().toString() == "rest";
  input.mode = parseColorMode(colorCombo_->currentText()).value_or(ColorMode::Shading);
  input.bone = boneSpin_->value();
  input.range = {fixedRangeCheck_->isChecked(), rangeLoSpin_->value(), rangeHiSpin_->value()};
  QString truthName;
  if (const Eigen::MatrixXd* truth = referenceCombo_->currentText() == "truth" ? groundTruth(&truthName) : nullptr) {
    input.reference = truth;
    input.referenceName = truthName;
  }
  input.truth = groundTruth(&input.truthName);
  if (!truthSequence_.empty()) {
    input.truthSequence = &truthSequence_;
    input.truthSequenceName = displayName(settings_.truthSequence);
  }
  input.staticMesh = &staticV_;
  input.staticMeshName = QFileInfo(settings_.staticMesh).fileName();
  input.showSkeleton = skeletonCheck_->isChecked();
  input.skeletonStyle = skeletonStyleCombo_->currentText();
  for (int i = 0; i < n; ++i)
    input.viewSkeletonStyles.push_back(viewControls_[static_cast<std::size_t>(i)]->skeleton->currentText());
  input.boneLabels = boneLabelsCombo_->currentText();
  // Self-intersections (tens of ms) only for still frames: pictures and paused playback.
  input.checkSelfIntersections = rendering_ || !timer_.isActive();
  input.showMesh = meshCheck_->isChecked();
  input.overlay = overlayCheck_->isChecked();
  input.slice = sliceSettings();
  ComposedFrame frame = composer_.compose(input);

  // Failures on this frame are reported once: the view is not deformed again.
  for (int i = 0; i < n; ++i)
    if (const QString& error = frame.views[static_cast<std::size_t>(i)].newFrameError; !error.isEmpty()) {
      pipeline_->views[static_cast<std::size_t>(i)]->frameError = error;
      reportFrameError(error);
    }
  for (int i = 0; i < n; ++i) {
    ComposedView& v = frame.views[static_cast<std::size_t>(i)];
    frameV_[static_cast<std::size_t>(i)] = std::move(v.V);
    colorings_[static_cast<std::size_t>(i)] = std::move(v.coloring);
  }
  timing_ = frame.timing;

  // Hand everything to the views.
  const auto uploadStart = std::chrono::steady_clock::now();
  RenderOptions render{wireframeCheck_->isChecked(), flatCheck_->isChecked(), onTopCheck_->isChecked(),
                       frame.skeletonAlpha};
  render.surface = input.mode == ColorMode::Texture   ? SurfaceStyle::Texture
                   : input.mode == ColorMode::Checker ? SurfaceStyle::Checker
                                                      : SurfaceStyle::VertexColors;
  render.checkerScale = static_cast<float>(checkerSpin_->value());
  const Eigen::MatrixXd noV(0, 3);
  const Eigen::MatrixXi noF(0, 3);
  const GizmoRings gizmo = gizmoFor(input.bone, input.pose);
  for (int i = 0; i < n; ++i) {
    const ComposedView& v = frame.views[static_cast<std::size_t>(i)];
    if (!v.shown) continue;
    MeshView* view = views_[static_cast<std::size_t>(i)];
    RenderOptions own = render;
    if (v.ownSkeleton) own.skeletonAlpha = v.skeletonAlpha;
    view->setRenderOptions(own);
    const ViewColoring& coloring = colorings_[static_cast<std::size_t>(i)];
    if (v.ownSkeleton)
      view->setSkeleton(v.skeleton.V, v.skeleton.F, v.skeletonColors);
    else if (v.deformed)
      view->setSkeleton(frame.skeleton.V, frame.skeleton.F, frame.skeletonColors);
    else
      view->setSkeleton(frame.restSkeleton.V, frame.restSkeleton.F, frame.restSkeletonColors);
    view->setLabels(v.deformed ? frame.boneLabels : frame.restBoneLabels);
    if (input.showMesh)
      view->setMesh(v.deformed ? frameV_[static_cast<std::size_t>(i)] : c.mesh.V, c.mesh.F,
                    v.deformed ? coloring.colors : uniformColors(c.mesh.vertexCount()));
    else
      view->setMesh(noV, noF, noV);
    view->setLegend(v.deformed ? coloring.legend : Legend{});
    if (frame.overlay && i == 0 && frame.views[1].deformed)
      view->setOverlay(frameV_[1], c.mesh.F, QColor(230, 120, 30));
    else
      view->setOverlay(noV, noF, QColor());
    view->setCaption(v.caption, v.captionColor);
    // The slice plane: the square and the view's outline; the inset in the last view on screen.
    const Mesh& square = v.deformed ? frame.slice.square : frame.slice.restSquare;
    view->setSlice(square.V.rows() ? square.V : noV, square.V.rows() ? square.F : noF,
                   v.section.outline.V.rows() ? v.section.outline.V : noV,
                   v.section.outline.V.rows() ? v.section.outline.F : noF, viewColor(i));
    const bool lastShown = i == (frame.overlay ? 0 : n - 1);
    view->setInset(lastShown ? frame.slice.inset : SectionInset{});
    view->setGizmo(v.deformed ? gizmo : GizmoRings{});  // a view showing the rest mesh cannot be posed
  }
  timing_.upload = millisecondsSince(uploadStart);
  double draw = 0;
  for (int i = 0; i < n; ++i) draw += views_[static_cast<std::size_t>(i)]->drawMilliseconds();
  timing_.draw = draw;
  QStringList perView;
  for (int i = 0; i < n; ++i)
    perView << QString::number(frame.views[static_cast<std::size_t>(i)].deformMilliseconds, 'f', 2);
  timingLabel_->setText(QString("deform %1 ms (%2), colors %3 ms, upload %4 ms, draw %5 ms")
                            .arg(timing_.deform, 0, 'f', 2)
                            .arg(perView.join(" + "))
                            .arg(timing_.color, 0, 'f', 2)
                            .arg(timing_.upload, 0, 'f', 2)
                            .arg(timing_.draw, 0, 'f', 2) +
                        (frame.slice.on ? QString(", slice %1 ms").arg(timing_.slice, 0, 'f', 2) : QString()));
  if (inspectedVertex_ >= 0) inspectorLabel_->setText(inspectorText());
  updateMetrics();
}
void MainWindow::reportFrameError(const QString& message) {
  // Called once per view and pipeline: the view is not deformed again.
  lastError_ = message;
  appendLog("error: " + message + " (the view shows the rest pose until the methods are set up again)");
  setStatus("error: " + message + "\nChange a method or a parameter to retry.");
}

// ---------------------------------------------------------------------------
// Picking and inspection

int MainWindow::pickBone(int viewIndex, const QPoint& position) {
  if (!character_ || viewIndex < 0 || viewIndex >= kMaxViews) return -1;
  const Character& c = *character_;
  Eigen::MatrixXd heads, tails;
  posedBones(c.skeleton,
             forwardKinematics(c.skeleton, pipeline_ ? currentPose() : PoseParameters::rest(c.skeleton.boneCount())),
             heads, tails);
  const MeshView* view = views_[static_cast<std::size_t>(viewIndex)];
  const Eigen::Vector2d p(position.x(), position.y());
  int best = -1;
  double bestDistance = 15.0;  // pixels
  for (int b = 0; b < heads.rows(); ++b) {
    const QVector3D a3 = view->project(heads.row(b).transpose()), b3 = view->project(tails.row(b).transpose());
    const Eigen::Vector2d a(a3.x(), a3.y()), d = Eigen::Vector2d(b3.x(), b3.y()) - a;
    const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    const double distance = (p - (a + t * d)).norm();
    if (distance < bestDistance) bestDistance = distance, best = b;
  }
  if (best >= 0) {
    selectBone(best);
    appendLog(QString("selected bone %1").arg(best));
  }
  return best;
}

int MainWindow::pickVertex(int viewIndex, const QPoint& position) {
  if (!character_ || viewIndex < 0 || viewIndex >= kMaxViews) return -1;
  const Eigen::MatrixXd& V = frameV_[static_cast<std::size_t>(viewIndex)].rows() == character_->mesh.V.rows()
                                 ? frameV_[static_cast<std::size_t>(viewIndex)]
                                 : character_->mesh.V;
  const MeshView* view = views_[static_cast<std::size_t>(viewIndex)];
  int best = -1;
  double bestDepth = 2.0;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const QVector3D s = view->project(V.row(i).transpose());
    if (std::hypot(s.x() - position.x(), s.y() - position.y()) <= 8.0 && s.z() < bestDepth)
      bestDepth = s.z(), best = static_cast<int>(i);
  }
  inspectedVertex_ = best;
  inspectorLabel_->setText(best >= 0 ? inspectorText() : QString("no vertex under the cursor"));
  return best;
}

QString MainWindow::inspectorText() const {
  if (!character_ || inspectedVertex_ < 0 || inspectedVertex_ >= character_->mesh.vertexCount()) return {};
  const int v = inspectedVertex_;
  const Eigen::RowVector3d rest = character_->mesh.V.row(v);
  QStringList lines;
  lines << QString("vertex %1, rest (%2, %3, %4)")
               .arg(v)
               .arg(rest(0), 0, 'g', 5)
               .arg(rest(1), 0, 'g', 5)
               .arg(rest(2), 0, 'g', 5);
  for (int i = 0; pipeline_ && i < viewCount() && i < static_cast<int>(pipeline_->views.size()); ++i) {
    const Session* s = pipeline_->views[static_cast<std::size_t>(i)]->session.get();
    QString line = QString("view %1:").arg(i + 1);
    if (s && s->hasHandles()) {
      const int h = s->handles()(v);
      line += h >= 0 ? QString(" handle of bone %1;").arg(h) : QString(" free vertex;");
    }
    if (s && s->hasWeights()) {
      std::vector<std::pair<double, int>> w;
      for (Eigen::Index k = 0; k < s->weights().cols(); ++k)
        if (s->weights()(v, k) > 1e-6) w.emplace_back(s->weights()(v, k), static_cast<int>(k));
      std::sort(w.rbegin(), w.rend());
      QStringList top;
      for (std::size_t k = 0; k < w.size() && k < 4; ++k)
        top << QString("%1: %2").arg(w[k].second).arg(w[k].first, 0, 'f', 3);
      line += QString(" weights %1%2;")
                  .arg(top.join(", "))
                  .arg(w.size() > 4 ? QString(" (+%1)").arg(w.size() - 4) : QString());
    }
    const Eigen::MatrixXd& V = frameV_[static_cast<std::size_t>(i)];
    if (V.rows() > v) {
      line += QString(" moved %1").arg((V.row(v) - rest).norm(), 0, 'g', 4);
      if (i > 0 && frameV_[0].rows() > v)
        line += QString(", %1 from view 1").arg((V.row(v) - frameV_[0].row(v)).norm(), 0, 'g', 4);
    }
    lines << line;
  }
  return lines.join("\n");
}

// The log and the status line name files, never the machine's folders.
void MainWindow::appendLog(const QString& line) { log_->appendPlainText(withoutPaths(line)); }

void MainWindow::setStatus(const QString& text) { statusLabel_->setText(withoutPaths(text)); }

}  // namespace skinning::gui
