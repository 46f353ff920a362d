#include "main_window.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QScrollArea>
#include <QSlider>
#include <QSpinBox>
#include <QSplitter>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>
#include <algorithm>

#include "colors.h"
#include "skinning/error.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"

namespace skinning::gui {

// Everything computed off the GUI thread for one method setup.
struct MainWindow::Pipeline {
  std::shared_ptr<Character> character;  // the one it was set up for
  std::unique_ptr<Session> a, b;         // b: the comparison deformer (same handles and weights)
  QString error;
  QStringList report;
  // First error of each view's deformer on a frame; that view is not deformed
  // again for the lifetime of this pipeline.
  QString frameErrorA, frameErrorB;
};

namespace {
constexpr int kSliderSteps = 1000;

QString summary(const Statistics& stats) {
  QStringList parts;
  for (const auto& [name, value] : stats)
    parts << QString("%1 %2").arg(QString::fromStdString(name)).arg(value, 0, 'g', 4);
  return parts.join(", ");
}
}  // namespace

MainWindow::MainWindow(PluginManager& plugins, const ViewerSettings& settings)
    : plugins_(plugins), settings_(settings) {
  setWindowTitle("skinning viewer");
  viewA_ = new MeshView(&camera_);
  viewB_ = new MeshView(&camera_);
  viewA_->setObjectName("viewA");
  viewB_->setObjectName("viewB");
  auto* views = new QSplitter;
  views->addWidget(viewA_);
  views->addWidget(viewB_);
  log_ = new QPlainTextEdit;
  log_->setObjectName("log");
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(500);
  log_->setMaximumHeight(150);
  auto* right = new QSplitter(Qt::Vertical);
  auto* viewer = new QWidget;
  auto* viewerLayout = new QVBoxLayout(viewer);
  viewerLayout->setContentsMargins(0, 0, 0, 0);
  viewerLayout->addWidget(views, 1);
  viewerLayout->addWidget(buildAnimationBar());
  right->addWidget(viewer);
  right->addWidget(log_);
  right->setStretchFactor(0, 5);
  right->setStretchFactor(1, 1);
  auto* main = new QSplitter;
  main->addWidget(buildControls());
  main->addWidget(right);
  main->setStretchFactor(1, 1);
  setCentralWidget(main);
  resize(1280, 800);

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
  populateMethods();
  time_ = settings_.time;
  if (settings_.character)
    setCharacter(settings_.dataset, std::move(settings_.character));
  else
    loadDataset(settings_.dataset);
  const QSignalBlocker block(timeSlider_);
  timeSlider_->setValue(static_cast<int>(kSliderSteps * std::clamp(time_ / duration(), 0.0, 1.0)));
}

MainWindow::~MainWindow() {
  setWarningSink({});
  watcher_.waitForFinished();
  // A set-up still running when the window closes: its result was never taken.
  if (busy_ && watcher_.future().resultCount() > 0) delete watcher_.result();
}

QWidget* MainWindow::buildControls() {
  auto* panel = new QWidget;
  auto* layout = new QVBoxLayout(panel);

  auto* data = new QGroupBox("Character");
  auto* dataLayout = new QVBoxLayout(data);
  datasetLabel_ = new QLabel;
  datasetLabel_->setWordWrap(true);
  auto* open = new QPushButton("Open folder...");
  connect(open, &QPushButton::clicked, this, &MainWindow::chooseDataset);
  auto* openFile = new QPushButton("Open file...");
  openFile->setToolTip("A character file that a loaded reader plugin takes (glTF, ...); every clip plays together");
  connect(openFile, &QPushButton::clicked, this, &MainWindow::chooseFile);
  dataLayout->addWidget(datasetLabel_);
  clipCombo_ = new QComboBox;
  clipCombo_->setObjectName("clip");
  clipCombo_->setToolTip("Animation clip of the file: every clip on one timeline, or one of them");
  clipCombo_->setVisible(false);
  connect(clipCombo_, &QComboBox::activated, this, [this](int index) {
    settings_.animation = clipCombo_->itemData(index).toString().toStdString();
    loadDataset(settings_.dataset);
  });
  dataLayout->addWidget(clipCombo_);
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(open);
  buttons->addWidget(openFile);
  dataLayout->addLayout(buttons);
  layout->addWidget(data);

  // name: the object name prefix of the combo box and the form (for tests and scripts).
  auto methodBox = [&](const QString& title, const QString& name, QComboBox*& combo, ParameterForm*& form,
                       QCheckBox** enable = nullptr) {
    auto* box = new QGroupBox(title);
    auto* l = new QVBoxLayout(box);
    if (enable) {
      *enable = new QCheckBox("show beside the first");
      (*enable)->setObjectName(name + "Check");
      l->addWidget(*enable);
    }
    combo = new QComboBox;
    form = new ParameterForm;
    combo->setObjectName(name + "Combo");
    form->setObjectName(name + "Form");
    l->addWidget(combo);
    l->addWidget(form);
    layout->addWidget(box);
    connect(form, &ParameterForm::edited, this, &MainWindow::rebuild);
  };
  methodBox("Handle selection", "handles", handlesCombo_, handlesForm_);
  methodBox("Skinning weights", "solver", solverCombo_, solverForm_);
  methodBox("Deformer", "deformer", deformerCombo_, deformerForm_);
  methodBox("Compare with", "compare", compareCombo_, compareForm_, &compareCheck_);
  connect(compareCheck_, &QCheckBox::toggled, this, &MainWindow::rebuild);

  auto* display = new QGroupBox("Display");
  auto* displayLayout = new QFormLayout(display);
  colorCombo_ = new QComboBox;
  colorCombo_->addItems({"shading", "handles", "handle", "weights", "bones"});
  colorCombo_->setToolTip(
      "shading: plain; handles: handle vertices colored by bone; handle: the chosen bone's "
      "handle only; weights: w_k of the chosen bone; bones: bone colors blended by the weights");
  boneSpin_ = new QSpinBox;
  skeletonCheck_ = new QCheckBox("skeleton");
  meshCheck_ = new QCheckBox("mesh");
  displayLayout->addRow("color", colorCombo_);
  displayLayout->addRow("bone", boneSpin_);
  displayLayout->addRow(skeletonCheck_);
  displayLayout->addRow(meshCheck_);
  connect(colorCombo_, &QComboBox::currentIndexChanged, this, &MainWindow::recolor);
  connect(boneSpin_, &QSpinBox::valueChanged, this, &MainWindow::recolor);
  connect(skeletonCheck_, &QCheckBox::toggled, this, &MainWindow::refreshFrame);
  connect(meshCheck_, &QCheckBox::toggled, this, &MainWindow::refreshFrame);
  layout->addWidget(display);

  statusLabel_ = new QLabel;
  statusLabel_->setObjectName("status");
  statusLabel_->setWordWrap(true);
  layout->addWidget(statusLabel_);
  layout->addStretch();

  auto* scroll = new QScrollArea;
  scroll->setWidget(panel);
  scroll->setWidgetResizable(true);
  scroll->setMinimumWidth(330);
  return scroll;
}

QWidget* MainWindow::buildAnimationBar() {
  // Under the views, like a video player: play, time, duration, loop.
  auto* bar = new QWidget;
  auto* layout = new QHBoxLayout(bar);
  layout->setContentsMargins(6, 2, 6, 2);
  playButton_ = new QPushButton("Play");
  playButton_->setCheckable(true);
  timeSlider_ = new QSlider(Qt::Horizontal);
  timeSlider_->setObjectName("timeSlider");
  timeSlider_->setRange(0, kSliderSteps);
  durationSpin_ = new QDoubleSpinBox;
  durationSpin_->setRange(kMinDuration, kMaxDuration);
  durationSpin_->setPrefix("duration ");
  durationSpin_->setSuffix(" s");
  durationSpin_->setToolTip("Total duration D: reference frame l is shown at l * D / (L - 1), SLERP in between");
  loopCheck_ = new QCheckBox("loop");
  loopCheck_->setChecked(true);
  layout->addWidget(playButton_);
  layout->addWidget(timeSlider_, 1);
  layout->addWidget(durationSpin_);
  layout->addWidget(loopCheck_);
  connect(playButton_, &QPushButton::toggled, this, [this](bool on) {
    playButton_->setText(on ? "Pause" : "Play");
    if (on)
      timer_.start(33);
    else
      timer_.stop();
  });
  connect(timeSlider_, &QSlider::valueChanged, this, [this](int v) {
    time_ = duration() * v / kSliderSteps;
    refreshFrame();
  });
  connect(durationSpin_, &QDoubleSpinBox::valueChanged, this, &MainWindow::refreshFrame);
  return bar;
}

void MainWindow::populateMethods() {
  const Registry& r = plugins_.registry();
  auto fill = [this](QComboBox* combo, ParameterForm* form, const auto& list, const MethodChoice& initial,
                     const char* kind) {
    for (const auto& p : list.all()) {
      combo->addItem(QString::fromStdString(p.name));
      combo->setItemData(combo->count() - 1, QString::fromStdString(p.description), Qt::ToolTipRole);
    }
    auto showParams = [combo, form, &list] {
      const auto* info = list.find(combo->currentText().toStdString());
      form->setSpecs(info ? info->parameters : std::vector<ParameterSpec>{});
    };
    // The first configuration error is the one reported by lastError().
    auto configurationError = [this](const QString& message) {
      if (configurationError_.isEmpty()) configurationError_ = message;
      appendLog("error: " + message);
    };
    const bool known = list.find(initial.name) != nullptr;
    if (!known) {
      // Same message as the CLI: names the kind and the loaded plugins.
      try {
        list.get(initial.name, kind);
      } catch (...) {
        configurationError(QString::fromStdString(currentExceptionMessage()));
      }
    }
    combo->setCurrentText(QString::fromStdString(initial.name));
    showParams();
    // The parameters of an unknown plugin cannot be checked (nor given to the one shown instead).
    for (const auto& a : known ? initial.parameters : std::vector<std::string>{}) {
      try {
        const auto eq = a.find('=');
        if (eq == std::string::npos) throw Error("parameter '" + a + "' must be written key=value");
        form->setValue(a.substr(0, eq), a.substr(eq + 1));
      } catch (...) {
        configurationError(QString::fromStdString(initial.name + ": " + currentExceptionMessage()));
      }
    }
    connect(combo, &QComboBox::currentIndexChanged, this, [this, showParams] {
      showParams();
      rebuild();
    });
  };
  fill(handlesCombo_, handlesForm_, r.handleSelectors, settings_.handles, "handle selector");
  fill(solverCombo_, solverForm_, r.weightSolvers, settings_.solver, "weight solver");
  fill(deformerCombo_, deformerForm_, r.deformers, settings_.deformer, "deformer");
  fill(compareCombo_, compareForm_, r.deformers,
       settings_.compare.value_or(
           MethodChoice{r.deformers.find("dqs") ? "dqs" : deformerCombo_->currentText().toStdString(), {}}),
       "deformer");
  compareCheck_->setChecked(settings_.compare.has_value());
  colorCombo_->setCurrentText(settings_.colorMode);
  skeletonCheck_->setChecked(settings_.showSkeleton);
  meshCheck_->setChecked(settings_.showMesh);
}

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
    statusLabel_->setText("error: " + lastError_);
    return;
  }
  setCharacter(dir, std::move(loaded));
}

void MainWindow::setCharacter(const QString& dir, std::shared_ptr<Character> character) {
  // The results of the previous character do not fit this one (vertex count, bones).
  character_ = std::move(character);
  pipeline_.reset();
  colors_.resize(0, 3);
  viewB_->setVisible(false);
  settings_.dataset = dir;
  const Character& c = *character_;
  {
    const QSignalBlocker block(clipCombo_);
    clipCombo_->clear();
    if (c.clips.size() > 1) clipCombo_->addItem("all clips together", QString("all"));
    for (std::size_t i = 0; i < c.clips.size(); ++i)
      clipCombo_->addItem(QString("%1: %2 (%3 s)")
                              .arg(i)
                              .arg(QString::fromStdString(c.clips[i].name))
                              .arg(c.clips[i].clip->duration(), 0, 'g', 4),
                          QString::number(i));
    const int current = clipCombo_->findData(QString::fromStdString(settings_.animation));
    clipCombo_->setCurrentIndex(current >= 0 ? current : 0);
    clipCombo_->setVisible(!c.clips.empty());
  }
  staticV_.resize(0, 3);
  if (!settings_.staticMesh.isEmpty()) {
    try {
      staticV_ = io::readObj(settings_.staticMesh.toStdString()).mesh.V;
      io::expectShape(settings_.staticMesh.toStdString(), staticV_.rows(), staticV_.cols(), c.mesh.vertexCount(), 3);
    } catch (...) {
      const QString message = QString::fromStdString(currentExceptionMessage());
      if (configurationError_.isEmpty()) configurationError_ = message;
      appendLog("error: " + message);
      staticV_.resize(0, 3);
    }
  }
  datasetLabel_->setText(QString("%1\n%2 vertices, %3 faces, %4 bones, %5 reference frames, %6 examples")
                             .arg(dir)
                             .arg(c.mesh.vertexCount())
                             .arg(c.mesh.faceCount())
                             .arg(c.skeleton.boneCount())
                             .arg(c.animation ? c.animation->frameCount() : 0)
                             .arg(c.examples.size()));
  boneSpin_->setRange(0, c.skeleton.boneCount() - 1);
  boneSpin_->setValue(std::min(settings_.bone, c.skeleton.boneCount() - 1));
  durationSpin_->setValue(initialDuration(c, settings_.duration));
  // Frame what the animation sweeps: the rest mesh and the posed joints of every
  // reference frame, so the character stays in view while it plays.
  Eigen::Vector3d lo = c.mesh.V.colwise().minCoeff(), hi = c.mesh.V.colwise().maxCoeff();
  const double margin = 0.1 * (hi - lo).minCoeff();
  for (int l = 0; c.animation && l < c.animation->frameCount(); ++l) {
    Eigen::MatrixXd heads, tails;
    posedBones(c.skeleton, forwardKinematics(c.skeleton, c.animation->frame(l)), heads, tails);
    for (const Eigen::MatrixXd* J : {&heads, &tails}) {
      lo = lo.cwiseMin(J->colwise().minCoeff().transpose() - Eigen::Vector3d::Constant(margin));
      hi = hi.cwiseMax(J->colwise().maxCoeff().transpose() + Eigen::Vector3d::Constant(margin));
    }
  }
  camera_.frame(0.5 * (lo + hi), 0.5 * (hi - lo).norm());
  appendLog("loaded " + dir);
  rebuild();
}

QString MainWindow::methodLabel(QComboBox* combo, ParameterForm* form) const {
  // The plugin name and the parameters that differ from its declared defaults.
  const auto* info = plugins_.registry().deformers.find(combo->currentText().toStdString());
  QStringList changed;
  if (info) {
    const ParameterSet defaults = info->defaults();
    for (const auto& a : form->assignments()) {
      const auto eq = a.find('=');
      ParameterSet current = defaults;
      current.set(a.substr(0, eq), a.substr(eq + 1));
      if (current.toText(a.substr(0, eq)) != defaults.toText(a.substr(0, eq))) changed << QString::fromStdString(a);
    }
  }
  return changed.isEmpty() ? combo->currentText() : combo->currentText() + " (" + changed.join(", ") + ")";
}

MethodChoice MainWindow::choice(QComboBox* combo, ParameterForm* form) const {
  return {combo->currentText().toStdString(), form->assignments()};
}

void MainWindow::rebuild() {
  if (!character_) return;
  if (busy_) {
    rebuildPending_ = true;
    return;
  }
  busy_ = true;
  lastError_.clear();
  statusLabel_->setText("computing handles, weights and binding...");
  const MethodChoice handles = choice(handlesCombo_, handlesForm_), solver = choice(solverCombo_, solverForm_),
                     deformer = choice(deformerCombo_, deformerForm_);
  std::optional<MethodChoice> compare;
  if (compareCheck_->isChecked()) compare = choice(compareCombo_, compareForm_);
  const Registry& registry = plugins_.registry();
  std::shared_ptr<Character> character = character_;
  watcher_.setFuture(QtConcurrent::run([=, &registry]() -> Pipeline* {
    auto p = std::make_unique<Pipeline>();
    p->character = character;
    try {
      p->a = std::make_unique<Session>(registry, *character);
      const auto* solverInfo = registry.weightSolvers.find(solver.name);
      if (solverInfo && solverInfo->capabilities.usesCharacterWeights) {
        p->report << QString("handles: not needed by %1").arg(QString::fromStdString(solver.name));
      } else {
        p->a->selectHandles(handles);
        p->report << QString("handles %1: %2 vertices, %3 ms")
                         .arg(QString::fromStdString(handles.name))
                         .arg((p->a->handles().array() >= 0).count())
                         .arg(p->a->handlesMilliseconds(), 0, 'f', 2);
      }
      p->a->solveWeights(solver);
      p->report << QString("weights %1: %2 ms; %3")
                       .arg(QString::fromStdString(solver.name))
                       .arg(p->a->weightsMilliseconds(), 0, 'f', 2)
                       .arg(summary(p->a->weightSolver()->statistics()));
      p->a->bindDeformer(deformer);
      p->report << QString("bind %1: %2 ms; %3")
                       .arg(QString::fromStdString(deformer.name))
                       .arg(p->a->bindMilliseconds(), 0, 'f', 2)
                       .arg(summary(p->a->deformer().statistics()));
      if (compare) {
        p->b = std::make_unique<Session>(registry, *character);
        p->b->setHandles(p->a->handles());
        p->b->setWeights(p->a->weights());
        p->b->bindDeformer(*compare);
        p->report << QString("bind %1: %2 ms; %3")
                         .arg(QString::fromStdString(compare->name))
                         .arg(p->b->bindMilliseconds(), 0, 'f', 2)
                         .arg(summary(p->b->deformer().statistics()));
      }
    } catch (...) {
      // Session turns whatever a plugin throws into an Error naming it; anything
      // else (statistics(), Qt) is caught here too: no exception leaves the thread.
      p->error = QString::fromStdString(currentExceptionMessage());
    }
    return p.release();
  }));
  if (!pipeline_) refreshFrame();  // "computing..." over the rest mesh
}

void MainWindow::pipelineFinished() {
  std::unique_ptr<Pipeline> result(watcher_.result());
  busy_ = false;
  // A result for a character replaced in the meantime is dropped (a rebuild is pending).
  if (result->character == character_) {
    for (const auto& line : result->report) appendLog(line);
    if (!result->error.isEmpty()) {
      // The methods on screen are not the ones chosen any more: show the rest mesh
      // and the error until the user changes a method or a parameter.
      pipeline_.reset();
      lastError_ = result->error;
      appendLog("error: " + result->error);
      statusLabel_->setText("error: " + result->error + "\nChange a method or a parameter to retry.");
    } else {
      pipeline_ = std::move(result);
      statusLabel_->setText("ready");
    }
  }
  if (rebuildPending_) {
    rebuildPending_ = false;
    rebuild();
    return;
  }
  viewB_->setVisible(pipeline_ && pipeline_->b);
  recolor();
}

bool MainWindow::waitUntilReady() {
  while (busy_ || rebuildPending_) QApplication::processEvents(QEventLoop::WaitForMoreEvents, 50);
  QApplication::processEvents();
  return pipeline_ && lastError_.isEmpty() && configurationError_.isEmpty();
}

double MainWindow::duration() const { return durationSpin_->value(); }

bool MainWindow::frameFailed() const {
  return pipeline_ && (!pipeline_->frameErrorA.isEmpty() || !pipeline_->frameErrorB.isEmpty());
}

void MainWindow::tick() {
  time_ += 0.033;
  if (time_ > duration()) time_ = loopCheck_->isChecked() ? 0.0 : duration();
  const QSignalBlocker block(timeSlider_);
  timeSlider_->setValue(static_cast<int>(kSliderSteps * time_ / duration()));
  refreshFrame();
}

void MainWindow::recolor() {
  // Colors depend on the display mode and the weights, not on the frame.
  if (!character_) return;
  const Character& c = *character_;
  if (!pipeline_) {
    colors_ = uniformColors(c.mesh.vertexCount());
    refreshFrame();
    return;
  }
  const QString mode = colorCombo_->currentText();
  const Session& a = *pipeline_->a;
  if (mode == "handles")
    colors_ = handleColors(a.handles());
  else if (mode == "handle")
    colors_ = handleColors(a.handles(), boneSpin_->value());
  else if (mode == "weights")
    colors_ = weightColors(a.weights().col(boneSpin_->value()));
  else if (mode == "bones")
    colors_ = blendedBoneColors(a.weights());
  else
    colors_ = uniformColors(c.mesh.vertexCount());
  refreshFrame();
}

void MainWindow::refreshFrame() {
  if (!character_) return;
  const Character& c = *character_;
  const bool staticMesh = staticV_.rows() > 0;
  // A static mesh (--obj) has no known pose: the animation's skeleton would not match it.
  const bool showSkeleton = skeletonCheck_->isChecked() && !staticMesh;
  const PoseParameters rest = PoseParameters::rest(c.skeleton.boneCount());
  auto skeleton = [&](const PoseParameters& parameters) {
    Mesh bones;
    if (showSkeleton) {
      Eigen::MatrixXd heads, tails;
      posedBones(c.skeleton, forwardKinematics(c.skeleton, parameters), heads, tails);
      bones = skeletonMesh(heads, tails, 0.006 * boundingBoxDiagonal(c.mesh.V));
    }
    return bones;
  };
  auto showRest = [&](MeshView* view, const Eigen::MatrixXd& colors) {
    if (meshCheck_->isChecked())
      view->setMesh(c.mesh.V, c.mesh.F, colors);
    else
      view->setMesh(Eigen::MatrixXd(0, 3), Eigen::MatrixXi(0, 3), Eigen::MatrixXd(0, 3));
    const Mesh bones = skeleton(rest);
    view->setSkeleton(bones.V, bones.F);
  };

  if (!pipeline_) {
    // Being set up, or the set-up failed: the rest mesh and what is going on.
    showRest(viewA_, uniformColors(c.mesh.vertexCount()));
    if (busy_)
      viewA_->setCaption("computing handles, weights and binding...");
    else if (!lastError_.isEmpty())
      viewA_->setCaption("set-up failed: " + lastError_ + "\nChange a method or a parameter to retry.", Qt::red);
    else
      viewA_->setCaption({});
    return;
  }

  // tick() wraps time_ itself when looping, so t = D shows the last frame here.
  const PoseParameters parameters = c.animation ? c.animation->sample(time_, duration()) : rest;
  const SkeletonPose pose = forwardKinematics(c.skeleton, parameters);
  const Mesh bones = skeleton(parameters);
  auto show = [&](Session& s, MeshView* view, QString& failure) {
    const bool isA = view == viewA_;
    const QString name = methodLabel(isA ? deformerCombo_ : compareCombo_, isA ? deformerForm_ : compareForm_);
    Eigen::MatrixXd V;
    double ms = 0;
    if (staticMesh) {
      V = staticV_;
    } else if (failure.isEmpty()) {
      const auto start = std::chrono::steady_clock::now();
      try {
        s.deform(pose, V);  // checks the shape and that every coordinate is finite
        ms = millisecondsSince(start);
      } catch (...) {
        failure = QString::fromStdString(currentExceptionMessage());
        reportFrameError(failure);
      }
    }
    if (!staticMesh && !failure.isEmpty()) {
      // Stopped: the rest pose, and the error, until the pipeline is rebuilt.
      showRest(view, colors_);
      view->setCaption(QString("%1\ndeformation failed: %2\nShowing the rest pose; change a method or a parameter "
                               "to retry.")
                           .arg(name, failure),
                       Qt::red);
      return;
    }
    if (meshCheck_->isChecked())
      view->setMesh(V, c.mesh.F, colors_);
    else
      view->setMesh(Eigen::MatrixXd(0, 3), Eigen::MatrixXi(0, 3), Eigen::MatrixXd(0, 3));
    view->setSkeleton(bones.V, bones.F);
    if (staticMesh)
      view->setCaption(QFileInfo(settings_.staticMesh).fileName());
    else if (!meshCheck_->isChecked())
      view->setCaption(QString("skeleton   t = %1 s of %2 s").arg(time_, 0, 'f', 2).arg(duration(), 0, 'g', 3));
    else
      view->setCaption(QString("%1\n%2 ms/frame   t = %3 s").arg(name).arg(ms, 0, 'f', 2).arg(time_, 0, 'f', 2));
  };
  show(*pipeline_->a, viewA_, pipeline_->frameErrorA);
  if (pipeline_->b) show(*pipeline_->b, viewB_, pipeline_->frameErrorB);
}

void MainWindow::reportFrameError(const QString& message) {
  // Called once per view and pipeline: the view is not deformed again.
  lastError_ = message;
  appendLog("error: " + message + " (the view shows the rest pose until the methods are set up again)");
  statusLabel_->setText("error: " + message + "\nChange a method or a parameter to retry.");
}

QImage MainWindow::renderAt(double t) {
  time_ = t;
  refreshFrame();
  QApplication::processEvents();
  QImage a = viewA_->grabFramebuffer();
  if (!pipeline_ || !pipeline_->b) return a;
  QImage b = viewB_->grabFramebuffer();
  QImage both(a.width() + b.width(), std::max(a.height(), b.height()), QImage::Format_RGB32);
  both.fill(Qt::white);
  QPainter painter(&both);
  painter.drawImage(0, 0, a);
  painter.drawImage(a.width(), 0, b);
  return both;
}

void MainWindow::appendLog(const QString& line) { log_->appendPlainText(line); }

}  // namespace skinning::gui
