#include "main_window.h"

#include <QAbstractSpinBox>
#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QKeyEvent>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QStatusBar>
#include <QPainter>
#include <QPointer>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSlider>
#include <QSpinBox>
#include <QSplitter>
#include <QTabWidget>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "colors.h"
#include "gif_writer.h"
#include "image_output.h"
#include "skinning/frame_export.h"
#include "skinning/error.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"
#include "skinning/io/output_file.h"
#include "skinning/metrics.h"
#include "skinning/parallel.h"

namespace skinning::gui {

namespace {
constexpr int kSliderSteps = 1000;
constexpr double kStepSeconds = 1.0 / 30.0;
const char* kViewNames[kMaxViews] = {"viewA", "viewB", "viewC", "viewD"};

QString summary(const Statistics& stats) {
  QStringList parts;
  for (const auto& [name, value] : stats)
    parts << QString("%1 %2").arg(QString::fromStdString(name)).arg(value, 0, 'g', 4);
  return parts.join(", ");
}

// Space plays and pauses wherever the focus is, except in text fields.
class SpaceFilter : public QObject {
 public:
  SpaceFilter(QWidget* window, std::function<void()> toggle) : QObject(window), window_(window), toggle_(std::move(toggle)) {}
  bool eventFilter(QObject* object, QEvent* event) override {
    if ((event->type() == QEvent::KeyPress || event->type() == QEvent::ShortcutOverride) &&
        static_cast<QKeyEvent*>(event)->key() == Qt::Key_Space && window_->isActiveWindow()) {
      QWidget* focus = QApplication::focusWidget();
      const bool textField = focus && qobject_cast<QLineEdit*>(focus) &&
                             !qobject_cast<QAbstractSpinBox*>(focus->parentWidget());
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

}  // namespace

// The controls of one view's methods.
struct MainWindow::ViewControls {
  QComboBox *handles, *solver, *deformer;
  ParameterForm *handlesForm, *solverForm, *deformerForm;
};

// One view's bound session; kept across rebuilds while its methods are unchanged.
struct MainWindow::ViewResult {
  std::string key;  // handles, solver and deformer with their parameters
  std::unique_ptr<Session> session;
  QString label;
  QString frameError;  // first failure on a frame; the view is not deformed again
};

// Everything computed off the GUI thread for one set-up.
struct MainWindow::Pipeline {
  std::shared_ptr<Character> character;  // the one it was set up for
  std::vector<std::shared_ptr<ViewResult>> views;
  QString error;
  bool cancelled = false;
  QStringList report;
};

MainWindow::MainWindow(PluginManager& plugins, const ViewerSettings& settings)
    : plugins_(plugins), settings_(settings) {
  setWindowTitle("skinning viewer");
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
  right->addWidget(log_);
  right->setStretchFactor(0, 5);
  right->setStretchFactor(1, 1);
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
}

// ---------------------------------------------------------------------------
// Controls

QWidget* MainWindow::buildViewControls(int i) {
  auto controls = std::make_unique<ViewControls>();
  auto* page = new QWidget;
  auto* layout = new QVBoxLayout(page);
  layout->setContentsMargins(4, 4, 4, 4);
  // View 1 keeps the short object names (handlesCombo, ...), the others are viewN*.
  const QString prefix = i == 0 ? QString() : QString("view%1").arg(i + 1);
  auto methodBox = [&](const QString& title, const QString& name, QComboBox*& combo, ParameterForm*& form) {
    auto* box = new QGroupBox(title);
    auto* l = new QVBoxLayout(box);
    combo = new QComboBox;
    form = new ParameterForm;
    combo->setObjectName(prefix.isEmpty() ? name + "Combo" : prefix + name.left(1).toUpper() + name.mid(1) + "Combo");
    form->setObjectName(prefix.isEmpty() ? name + "Form" : prefix + name.left(1).toUpper() + name.mid(1) + "Form");
    l->addWidget(combo);
    l->addWidget(form);
    layout->addWidget(box);
    connect(form, &ParameterForm::edited, this, &MainWindow::rebuild);
  };
  methodBox("Handle selection", "handles", controls->handles, controls->handlesForm);
  methodBox("Skinning weights", "solver", controls->solver, controls->solverForm);
  methodBox("Deformer", "deformer", controls->deformer, controls->deformerForm);
  viewControls_.push_back(std::move(controls));
  return page;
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

  auto* viewsBox = new QGroupBox("Views");
  auto* viewsLayout = new QVBoxLayout(viewsBox);
  auto* countRow = new QHBoxLayout;
  viewCountSpin_ = new QSpinBox;
  viewCountSpin_->setObjectName("viewCount");
  viewCountSpin_->setRange(1, kMaxViews);
  viewCountSpin_->setToolTip("Views side by side, each with its own handles, weights and deformer");
  overlayCheck_ = new QCheckBox("overlay 2 on 1");
  overlayCheck_->setObjectName("overlay");
  overlayCheck_->setToolTip("Draw view 2's result translucent over view 1, in one view");
  countRow->addWidget(new QLabel("views"));
  countRow->addWidget(viewCountSpin_);
  countRow->addWidget(overlayCheck_);
  threadsSpin_ = new QSpinBox;
  threadsSpin_->setObjectName("threads");
  threadsSpin_->setRange(0, 1024);
  threadsSpin_->setSpecialValueText("all");
  threadsSpin_->setToolTip(QString("Threads for the deformers, weight solvers and binds (0: all %1 hardware threads); "
                                   "results are the same for any number, only the speed changes")
                               .arg(hardwareThreads()));
  threadsSpin_->setValue(threadCount() == hardwareThreads() ? 0 : threadCount());  // --threads N, or all
  countRow->addStretch(1);
  countRow->addWidget(new QLabel("threads"));
  countRow->addWidget(threadsSpin_);
  viewsLayout->addLayout(countRow);
  connect(threadsSpin_, &QSpinBox::valueChanged, this, [this](int n) {
    setThreadCount(n);
    appendLog(QString("threads: %1").arg(n == 0 ? QString("all (%1)").arg(hardwareThreads()) : QString::number(n)));
    refreshFrame();
  });
  viewTabs_ = new QTabWidget;
  for (int i = 0; i < kMaxViews; ++i) viewTabs_->addTab(buildViewControls(i), QString("View %1").arg(i + 1));
  viewsLayout->addWidget(viewTabs_);
  layout->addWidget(viewsBox);
  connect(viewCountSpin_, &QSpinBox::valueChanged, this, [this] {
    layoutViews();
    rebuild();
  });
  connect(overlayCheck_, &QCheckBox::toggled, this, [this] {
    layoutViews();
    refreshFrame();
  });

  auto* display = new QGroupBox("Display");
  auto* displayLayout = new QFormLayout(display);
  colorCombo_ = new QComboBox;
  colorCombo_->setObjectName("color");
  colorCombo_->addItems(colorModeNames());
  colorCombo_->setToolTip(colorModeHelp());
  referenceCombo_ = new QComboBox;
  referenceCombo_->setObjectName("reference");
  referenceCombo_->addItems({"view 1", "truth"});
  referenceCombo_->setToolTip(
      "difference mode: compare every view with view 1, or with the ground truth (the example shape at an example "
      "pose, or the --truth mesh)");
  auto* rangeRow = new QHBoxLayout;
  fixedRangeCheck_ = new QCheckBox("fixed");
  fixedRangeCheck_->setObjectName("fixedRange");
  fixedRangeCheck_->setToolTip("Keep this range for every view and frame (else: 0 to the largest value shown)");
  rangeLoSpin_ = new QDoubleSpinBox;
  rangeHiSpin_ = new QDoubleSpinBox;
  for (QDoubleSpinBox* spin : {rangeLoSpin_, rangeHiSpin_}) {
    spin->setDecimals(6);
    spin->setRange(-1e6, 1e6);
    spin->setSingleStep(0.01);
    rangeRow->addWidget(spin);
  }
  rangeRow->addWidget(fixedRangeCheck_);
  boneSpin_ = new QSpinBox;
  boneSpin_->setObjectName("bone");
  skeletonCheck_ = new QCheckBox("skeleton");
  onTopCheck_ = new QCheckBox("skeleton on top");
  meshCheck_ = new QCheckBox("mesh");
  wireframeCheck_ = new QCheckBox("wireframe");
  flatCheck_ = new QCheckBox("flat shading");
  orthoCheck_ = new QCheckBox("orthographic");
  auto* checks = new QGridLayout;
  checks->addWidget(meshCheck_, 0, 0);
  checks->addWidget(skeletonCheck_, 0, 1);
  checks->addWidget(onTopCheck_, 0, 2);
  checks->addWidget(wireframeCheck_, 1, 0);
  checks->addWidget(flatCheck_, 1, 1);
  checks->addWidget(orthoCheck_, 1, 2);
  displayLayout->addRow("color", colorCombo_);
  displayLayout->addRow("compare with", referenceCombo_);
  displayLayout->addRow("range", rangeRow);
  displayLayout->addRow("bone", boneSpin_);
  displayLayout->addRow(checks);
  connect(colorCombo_, &QComboBox::currentIndexChanged, this, &MainWindow::recolor);
  connect(referenceCombo_, &QComboBox::currentIndexChanged, this, &MainWindow::recolor);
  connect(fixedRangeCheck_, &QCheckBox::toggled, this, &MainWindow::recolor);
  connect(rangeLoSpin_, &QDoubleSpinBox::valueChanged, this, &MainWindow::recolor);
  connect(rangeHiSpin_, &QDoubleSpinBox::valueChanged, this, &MainWindow::recolor);
  connect(boneSpin_, &QSpinBox::valueChanged, this, [this](int bone) { selectBone(bone); });
  for (QCheckBox* check : {skeletonCheck_, meshCheck_, wireframeCheck_, flatCheck_, onTopCheck_})
    connect(check, &QCheckBox::toggled, this, &MainWindow::refreshFrame);
  connect(orthoCheck_, &QCheckBox::toggled, this, [this](bool on) { camera_.setOrthographic(on); });
  layout->addWidget(display);
  layout->addWidget(buildPosingControls());

  inspectorLabel_ = new QLabel("Ctrl+click a vertex to inspect it; click a bone to select it.");
  inspectorLabel_->setObjectName("inspector");
  inspectorLabel_->setWordWrap(true);
  inspectorLabel_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  auto* inspector = new QGroupBox("Inspector");
  auto* inspectorLayout = new QVBoxLayout(inspector);
  inspectorLayout->addWidget(inspectorLabel_);
  layout->addWidget(inspector);

  statusLabel_ = new QLabel;
  statusLabel_->setObjectName("status");
  statusLabel_->setWordWrap(true);
  progress_ = new QProgressBar;
  progress_->setObjectName("progress");
  progress_->setRange(0, 1000);
  progress_->setVisible(false);
  cancelButton_ = new QPushButton("Cancel");
  cancelButton_->setObjectName("cancel");
  cancelButton_->setVisible(false);
  connect(cancelButton_, &QPushButton::clicked, this, [this] {
    if (cancel_) *cancel_ = true;
  });
  auto* progressRow = new QHBoxLayout;
  progressRow->addWidget(progress_, 1);
  progressRow->addWidget(cancelButton_);
  layout->addLayout(progressRow);
  layout->addWidget(statusLabel_);
  layout->addStretch();

  auto* scroll = new QScrollArea;
  scroll->setWidget(panel);
  scroll->setWidgetResizable(true);
  scroll->setMinimumWidth(430);
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  return scroll;
}

QWidget* MainWindow::buildPosingControls() {
  auto* box = new QGroupBox("Pose");
  auto* layout = new QVBoxLayout(box);
  poseCombo_ = new QComboBox;
  poseCombo_->setObjectName("pose");
  poseCombo_->setToolTip(
      "animation: the character's (or a loaded pose file's) reference frames; rest; an example pose (its shape is "
      "the ground truth); stress: the selected bone twisted 0..180 degrees, then bent 0..150, over the timeline");
  connect(poseCombo_, &QComboBox::currentIndexChanged, this, &MainWindow::refreshFrame);
  auto* loadPose = new QPushButton("Load pose .dmat...");
  connect(loadPose, &QPushButton::clicked, this, [this] {
    const QString file = QFileDialog::getOpenFileName(this, "Load reference frames (pose.dmat)",
                                                      QFileInfo(settings_.dataset).path(), "DMAT (*.dmat)");
    if (!file.isEmpty()) loadPoseFile(file);
  });
  auto* row = new QHBoxLayout;
  row->addWidget(poseCombo_, 1);
  row->addWidget(loadPose);
  layout->addLayout(row);

  boneTree_ = new QTreeWidget;
  boneTree_->setObjectName("boneTree");
  boneTree_->setHeaderLabels({"bone", "name"});
  boneTree_->setMinimumHeight(140);
  boneTree_->header()->setStretchLastSection(true);
  connect(boneTree_, &QTreeWidget::currentItemChanged, this, [this](QTreeWidgetItem* item) {
    if (item) selectBone(item->data(0, Qt::UserRole).toInt());
  });
  layout->addWidget(boneTree_);

  auto* sliders = new QFormLayout;
  auto slider = [&](const QString& name, const QString& tip) {
    auto* s = new QSlider(Qt::Horizontal);
    s->setObjectName(name);
    s->setRange(-180, 180);
    s->setToolTip(tip);
    connect(s, &QSlider::valueChanged, this, [this] {
      const int bone = selectedBone();
      if (bone < 0) return;
      setBoneRotation(bone, BoneRotation{double(twistSlider_->value()), double(bendSlider_->value()),
                                         double(sideSlider_->value())});
    });
    sliders->addRow(name, s);
    return s;
  };
  twistSlider_ = slider("twist", "Rotation of the selected bone about its own axis (degrees)");
  bendSlider_ = slider("bend", "Rotation about the bone's first perpendicular axis (degrees)");
  sideSlider_ = slider("side", "Rotation about the bone's second perpendicular axis (degrees)");
  layout->addLayout(sliders);
  auto* resets = new QHBoxLayout;
  auto* resetBone = new QPushButton("Reset bone");
  auto* resetAll = new QPushButton("Reset all");
  auto* stress = new QPushButton("Stress animation");
  stress->setObjectName("stress");
  stress->setToolTip("Play the selected joint's stress test: twist 0..180 degrees, then bend 0..150");
  connect(resetBone, &QPushButton::clicked, this, [this] {
    if (selectedBone() >= 0) setBoneRotation(selectedBone(), {});
  });
  connect(resetAll, &QPushButton::clicked, this, [this] {
    boneRotations_.assign(boneRotations_.size(), BoneRotation{});
    syncBoneSliders();
    refreshFrame();
  });
  connect(stress, &QPushButton::clicked, this, [this] {
    poseCombo_->setCurrentIndex(poseCombo_->findData("stress"));
    time_ = 0;
    playButton_->setChecked(true);
  });
  resets->addWidget(resetBone);
  resets->addWidget(resetAll);
  resets->addWidget(stress);
  layout->addLayout(resets);
  return box;
}

QWidget* MainWindow::buildAnimationBar() {
  // Under the views, like a video player: play, step, time, speed, duration, loop.
  auto* bar = new QWidget;
  auto* layout = new QHBoxLayout(bar);
  layout->setContentsMargins(6, 2, 6, 2);
  playButton_ = new QPushButton("Play");
  playButton_->setObjectName("play");
  playButton_->setCheckable(true);
  playButton_->setToolTip("Play / pause (Space)");
  auto* back = new QPushButton("<");
  auto* forward = new QPushButton(">");
  back->setToolTip("Previous reference frame (Left)");
  forward->setToolTip("Next reference frame (Right)");
  back->setMaximumWidth(30);
  forward->setMaximumWidth(30);
  timeSlider_ = new QSlider(Qt::Horizontal);
  timeSlider_->setObjectName("timeSlider");
  timeSlider_->setRange(0, kSliderSteps);
  timeSlider_->setTickPosition(QSlider::TicksBelow);
  timeLabel_ = new QLabel;
  timeLabel_->setObjectName("timeLabel");
  timeLabel_->setMinimumWidth(120);
  speedSpin_ = new QDoubleSpinBox;
  speedSpin_->setRange(0.05, 8.0);
  speedSpin_->setValue(1.0);
  speedSpin_->setSingleStep(0.25);
  speedSpin_->setPrefix("speed ");
  speedSpin_->setSuffix("x");
  durationSpin_ = new QDoubleSpinBox;
  durationSpin_->setObjectName("duration");
  durationSpin_->setRange(kMinDuration, kMaxDuration);
  durationSpin_->setPrefix("duration ");
  durationSpin_->setSuffix(" s");
  durationSpin_->setToolTip("Total duration D: reference frame l is shown at l * D / (L - 1), SLERP in between");
  loopCheck_ = new QCheckBox("loop");
  loopCheck_->setChecked(true);
  timingLabel_ = new QLabel;
  timingLabel_->setObjectName("timing");
  layout->addWidget(playButton_);
  layout->addWidget(back);
  layout->addWidget(forward);
  layout->addWidget(timeSlider_, 1);
  layout->addWidget(timeLabel_);
  layout->addWidget(speedSpin_);
  layout->addWidget(durationSpin_);
  layout->addWidget(loopCheck_);
  connect(playButton_, &QPushButton::toggled, this, [this](bool on) {
    playButton_->setText(on ? "Pause" : "Play");
    if (on) {
      if (time_ >= duration() && !loopCheck_->isChecked()) time_ = 0;
      clock_.start();
      timer_.start(15);
    } else {
      timer_.stop();
    }
  });
  auto step = [this](int direction) {
    // To the neighbouring reference frame when the animation has them, else by 1/30 s.
    const Character* c = character_.get();
    const int L = poseFileAnimation_ ? poseFileAnimation_->frameCount()
                                     : (c && c->animation && !c->animation->clip() ? c->animation->frameCount() : 0);
    double t = time_ + direction * kStepSeconds;
    if (L > 1 && poseCombo_->currentData().toString() == "animation") {
      const double dt = duration() / (L - 1);
      const double frame = time_ / dt;
      t = dt * (direction > 0 ? std::floor(frame + 1e-6) + 1 : std::ceil(frame - 1e-6) - 1);
    }
    time_ = std::clamp(t, 0.0, duration());
    syncTimeSlider();
    refreshFrame();
  };
  connect(back, &QPushButton::clicked, this, [step] { step(-1); });
  connect(forward, &QPushButton::clicked, this, [step] { step(1); });
  auto* left = new QAction(this);
  left->setShortcut(Qt::Key_Left);
  connect(left, &QAction::triggered, this, [step] { step(-1); });
  auto* right = new QAction(this);
  right->setShortcut(Qt::Key_Right);
  connect(right, &QAction::triggered, this, [step] { step(1); });
  addAction(left);
  addAction(right);
  connect(timeSlider_, &QSlider::valueChanged, this, [this](int v) {
    time_ = duration() * v / kSliderSteps;
    syncTimeSlider();
    refreshFrame();
  });
  connect(durationSpin_, &QDoubleSpinBox::valueChanged, this, [this] {
    time_ = std::clamp(time_, 0.0, duration());
    syncTimeSlider();
    refreshFrame();
  });
  return bar;
}

void MainWindow::buildMenus() {
  auto action = [this](QMenu* menu, const QString& text, const QKeySequence& shortcut, auto slot) {
    QAction* a = menu->addAction(text);
    if (!shortcut.isEmpty()) a->setShortcut(shortcut);
    connect(a, &QAction::triggered, this, slot);
    return a;
  };
  QMenu* file = menuBar()->addMenu("&File");
  action(file, "Open folder...", QKeySequence::Open, [this] { chooseDataset(); });
  action(file, "Open file...", QKeySequence("Ctrl+Shift+O"), [this] { chooseFile(); });
  action(file, "Open experiment...", QKeySequence("Ctrl+E"), [this] { openExperiment(); });
  action(file, "Save experiment...", QKeySequence::Save, [this] { saveExperimentAs(); });
  file->addSeparator();
  action(file, "Quit", QKeySequence::Quit, [this] { close(); });
  QMenu* exports = menuBar()->addMenu("&Export");
  action(exports, "Screenshot (PNG)...", QKeySequence("Ctrl+P"), [this] { exportScreenshot(); });
  action(exports, "Animation (GIF)...", QKeySequence("Ctrl+G"), [this] { exportAnimation("gif"); });
  action(exports, "Animation (MP4, ffmpeg)...", QKeySequence("Ctrl+M"), [this] { exportAnimation("mp4"); });
  action(exports, "OBJ frames of view 1...", QKeySequence(), [this] { exportObjFrames(); });
  action(exports, "glTF of view 1...", QKeySequence(), [this] { exportGltf(); });
  QMenu* view = menuBar()->addMenu("&View");
  action(view, "Frame all", QKeySequence("F"), [this] { frameCharacter(); });
  // The camera only: the pose, the methods and the time stay.
  action(view, "Reset camera", QKeySequence("Home"), [this] {
    camera_.setAngles(settings_.yaw, settings_.pitch);
    camera_.setOrthographic(orthoCheck_->isChecked());
    frameCharacter();
  });
  action(view, "Front", QKeySequence("1"), [this] { camera_.setAngles(0, 0); });
  action(view, "Side", QKeySequence("3"), [this] { camera_.setAngles(-90, 0); });
  action(view, "Top", QKeySequence("7"), [this] { camera_.setAngles(0, 89); });
  action(view, "Orthographic", QKeySequence("5"), [this] { orthoCheck_->toggle(); });
  action(view, "Wireframe", QKeySequence("W"), [this] { wireframeCheck_->toggle(); });
  action(view, "Flat shading", QKeySequence("Shift+F"), [this] { flatCheck_->toggle(); });
  QMenu* playback = menuBar()->addMenu("&Playback");
  action(playback, "Play / pause (Space)", QKeySequence(), [this] { playButton_->toggle(); });
  action(playback, "Rest pose", QKeySequence("R"), [this] { poseCombo_->setCurrentIndex(poseCombo_->findData("rest")); });
  action(playback, "Animation", QKeySequence("A"), [this] {
    poseCombo_->setCurrentIndex(poseCombo_->findData("animation"));
  });
}

void MainWindow::populateMethods() {
  const Registry& r = plugins_.registry();
  // The first configuration error is the one reported by lastError().
  auto configurationError = [this](const QString& message) {
    if (configurationError_.isEmpty()) configurationError_ = message;
    appendLog("error: " + message);
  };
  auto fill = [&](QComboBox* combo, ParameterForm* form, const auto& list, const MethodChoice& initial,
                  const char* kind, bool report) {
    const QSignalBlocker blockCombo(combo);
    if (combo->count() == 0)
      for (const auto& p : list.all()) {
        combo->addItem(QString::fromStdString(p.name));
        combo->setItemData(combo->count() - 1, QString::fromStdString(p.description), Qt::ToolTipRole);
      }
    auto showParams = [combo, form, &list] {
      const auto* info = list.find(combo->currentText().toStdString());
      form->setSpecs(info ? info->parameters : std::vector<ParameterSpec>{});
    };
    const bool known = list.find(initial.name) != nullptr;
    if (!known && report && !initial.name.empty()) {
      // Same message as the CLI: names the kind and the loaded plugins.
      try {
        list.get(initial.name, kind);
      } catch (...) {
        configurationError(QString::fromStdString(currentExceptionMessage()));
      }
    }
    // An empty name is the step's default: the character's handle selector
    // (set when the character is shown, see showDefaultMethods), the default
    // solver and deformer.
    std::string name = initial.name;
    if (name.empty() && std::string(kind) == "weight solver") name = kDefaultWeightSolver;
    if (name.empty() && std::string(kind) == "deformer") name = kDefaultDeformer;
    combo->setProperty("followsDefault", name.empty());
    if (!name.empty()) combo->setCurrentText(QString::fromStdString(name));
    showParams();
    // The parameters of an unknown plugin cannot be checked (nor given to the one shown instead).
    for (const auto& a : known ? initial.parameters : std::vector<std::string>{}) {
      try {
        const auto eq = a.find('=');
        if (eq == std::string::npos) throw Error("parameter '" + a + "' must be written key=value");
        form->setValue(a.substr(0, eq), a.substr(eq + 1));
      } catch (...) {
        if (report) configurationError(QString::fromStdString(initial.name + ": " + currentExceptionMessage()));
      }
    }
    if (!combo->property("connected").toBool()) {
      combo->setProperty("connected", true);
      connect(combo, &QComboBox::currentIndexChanged, this, [this, combo, showParams] {
        combo->setProperty("followsDefault", false);  // chosen by the user
        showParams();
        rebuild();
      });
    }
  };
  const int count = static_cast<int>(settings_.views.size());
  for (int i = 0; i < kMaxViews; ++i) {
    // Views beyond the requested ones start as copies of the last one, deformer dqs when there is one.
    ViewSpec spec = settings_.views[static_cast<std::size_t>(std::min(i, count - 1))];
    if (i >= count && r.deformers.find("dqs")) spec.deformer = {"dqs", {}};
    const bool report = i < count;
    ViewControls& v = *viewControls_[static_cast<std::size_t>(i)];
    const QSignalBlocker b1(v.handlesForm), b2(v.solverForm), b3(v.deformerForm);
    fill(v.handles, v.handlesForm, r.handleSelectors, spec.handles, "handle selector", report);
    fill(v.solver, v.solverForm, r.weightSolvers, spec.solver, "weight solver", report);
    fill(v.deformer, v.deformerForm, r.deformers, spec.deformer, "deformer", report);
  }
  const QSignalBlocker blocks[] = {QSignalBlocker(viewCountSpin_), QSignalBlocker(colorCombo_),
                                   QSignalBlocker(referenceCombo_), QSignalBlocker(fixedRangeCheck_),
                                   QSignalBlocker(rangeLoSpin_), QSignalBlocker(rangeHiSpin_),
                                   QSignalBlocker(overlayCheck_)};
  viewCountSpin_->setValue(count);
  if (!parseColorMode(settings_.colorMode)) configurationError("unknown color mode '" + settings_.colorMode + "'");
  colorCombo_->setCurrentText(settings_.colorMode);
  referenceCombo_->setCurrentText(settings_.reference);
  fixedRangeCheck_->setChecked(settings_.fixedRange);
  rangeLoSpin_->setValue(settings_.rangeLo);
  rangeHiSpin_->setValue(settings_.rangeHi);
  overlayCheck_->setChecked(settings_.overlay);
  skeletonCheck_->setChecked(settings_.showSkeleton);
  meshCheck_->setChecked(settings_.showMesh);
  wireframeCheck_->setChecked(settings_.render.wireframe);
  flatCheck_->setChecked(settings_.render.flat);
  onTopCheck_->setChecked(settings_.render.skeletonOnTop);
  orthoCheck_->setChecked(settings_.camera ? settings_.camera->orthographic : settings_.orthographic);
  layoutViews();
}

int MainWindow::viewCount() const { return viewCountSpin_->value(); }

void MainWindow::layoutViews() {
  // 1-3 views side by side, 4 in a 2 x 2 grid; overlay shows view 1 only.
  const int n = overlayCheck_->isChecked() ? 1 : viewCount();
  for (MeshView* v : views_) viewGrid_->removeWidget(v);
  for (int i = 0; i < kMaxViews; ++i) {
    MeshView* v = views_[static_cast<std::size_t>(i)];
    const bool shown = i < n;
    if (shown) viewGrid_->addWidget(v, n <= 3 ? 0 : i / 2, n <= 3 ? i : i % 2);
    v->setVisible(shown);
    viewTabs_->setTabEnabled(i, i < viewCount());
  }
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
        v->handlesForm->setSpecs(plugins_.registry().handleSelectors.get(v->handles->currentText().toStdString(),
                                                                         "handle selector").parameters);
      }
    poseFileAnimation_.reset();
    inspectedVertex_ = -1;
    composer_.reset();
  }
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
  datasetLabel_->setText(QString("%1\n%2 vertices, %3 faces, %4 bones, %5 reference frames, %6 examples")
                             .arg(dir)
                             .arg(c.mesh.vertexCount())
                             .arg(c.mesh.faceCount())
                             .arg(c.skeleton.boneCount())
                             .arg(c.animation ? c.animation->frameCount() : 0)
                             .arg(c.examples.size()));
  const int K = c.skeleton.boneCount();
  boneRotations_.assign(static_cast<std::size_t>(K), BoneRotation{});
  for (std::size_t b = 0; b < settings_.boneRotations.size() && b < boneRotations_.size(); ++b)
    boneRotations_[b] = settings_.boneRotations[b];
  settings_.boneRotations.clear();  // applied once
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
  frameCharacter();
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
  appendLog("loaded " + dir);
  rebuild();
}

void MainWindow::frameCharacter() {
  if (!character_) return;
  const Character& c = *character_;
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
    appendLog(QString("pose file %1: %2 reference frames").arg(path).arg(poseFileAnimation_->frameCount()));
    poseCombo_->setCurrentIndex(poseCombo_->findData("animation"));
    refreshFrame();
  } catch (...) {
    const QString message = QString::fromStdString(currentExceptionMessage());
    if (configurationError_.isEmpty() && !isVisible()) configurationError_ = message;
    appendLog("error: " + message);
  }
}

// ---------------------------------------------------------------------------
// Set-up

ViewSpec MainWindow::viewSpec(int i) const {
  const ViewControls& v = *viewControls_[static_cast<std::size_t>(i)];
  ViewSpec spec{{v.handles->currentText().toStdString(), v.handlesForm->assignments()},
                {v.solver->currentText().toStdString(), v.solverForm->assignments()},
                {v.deformer->currentText().toStdString(), v.deformerForm->assignments()}};
  // A solver that uses the character's own weights uses no handles: the view
  // has none (and its captions name none).
  const auto* solver = plugins_.registry().weightSolvers.find(spec.solver.name);
  if (solver && solver->capabilities.usesCharacterWeights) spec.handles = {};
  return spec;
}

void MainWindow::setStatus(const QString& text) { statusLabel_->setText(text); }

void MainWindow::rebuild() {
  if (!character_) return;
  if (busy_) {
    rebuildPending_ = true;
    if (cancel_) *cancel_ = true;  // the running set-up is out of date
    return;
  }
  busy_ = true;
  lastError_.clear();
  const int n = viewCount();
  std::vector<ViewSpec> specs;
  for (int i = 0; i < n; ++i) specs.push_back(viewSpec(i));
  // Unchanged views keep their bound session.
  std::map<std::string, std::shared_ptr<ViewResult>> previous;
  if (pipeline_ && pipeline_->character == character_)
    for (const auto& v : pipeline_->views)
      if (v && v->session) previous[v->key] = v;
  std::shared_ptr<Character> character = character_;
  std::shared_ptr<Workbench> workbench = workbench_;
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  std::shared_ptr<std::atomic<bool>> cancel = cancel_;
  progress_->setValue(0);
  progress_->setVisible(true);
  cancelButton_->setVisible(true);
  setStatus("setting up the views (handles, weights, bind)...");
  QPointer<MainWindow> self(this);
  watcher_.setFuture(QtConcurrent::run([=]() -> Pipeline* {
    auto p = std::make_unique<Pipeline>();
    p->character = character;
    auto progressOf = [&](int view, int step) -> ProgressCallback {
      return [=](double fraction, std::string_view stage) {
        const double overall = (view * 3 + step + std::clamp(fraction, 0.0, 1.0)) / (3.0 * n);
        QMetaObject::invokeMethod(
            self.data(),
            [self, overall, label = QString("view %1: %2").arg(view + 1).arg(QString::fromUtf8(stage.data(), int(stage.size())))] {
              if (!self) return;
              self->progress_->setValue(static_cast<int>(1000 * overall));
              self->progress_->setFormat(label + " %p%");
            },
            Qt::QueuedConnection);
        return !cancel->load();
      };
    };
    try {
      for (int i = 0; i < n; ++i) {
        const Setup setup = workbench->resolve(specs[static_cast<std::size_t>(i)]);
        const std::string fullKey = (setup.handles.name.empty() ? "-" : methodKey(workbench->registry(), "handle selector", setup.handles)) +
                                    "/" + methodKey(workbench->registry(), "weight solver", setup.solver) + "/" +
                                    methodKey(workbench->registry(), "deformer", setup.deformer);
        auto result = std::make_shared<ViewResult>();
        result->key = fullKey;
        result->label = QString::fromStdString(setup.deformer.name);
        if (auto found = previous.find(fullKey); found != previous.end()) {
          p->views.push_back(found->second);
          continue;
        }
        if (cancel->load()) throw Cancelled();
        const QString tag = QString("view %1: ").arg(i + 1);
        result->session = workbench->weightedSession(setup, progressOf(i, 1));
        Session& s = *result->session;
        if (s.hasHandles() && !setup.handles.name.empty()) {
          const HandlesResult& h = s.handlesResult();
          if (!h.reused)
            p->report << tag + QString("handles %1: %2 vertices, %3 ms")
                                   .arg(QString::fromStdString(setup.handles.name))
                                   .arg((h.value->array() >= 0).count())
                                   .arg(h.milliseconds, 0, 'f', 2);
        }
        const WeightsResult& w = s.weightsResult();
        if (w.reused)
          p->report << tag + QString("weights %1 reused").arg(QString::fromStdString(setup.solver.name));
        else
          p->report << tag + QString("weights %1: %2 ms; %3")
                                 .arg(QString::fromStdString(setup.solver.name))
                                 .arg(w.milliseconds, 0, 'f', 2)
                                 .arg(summary(w.statistics));
        s.bindDeformer(setup.deformer, progressOf(i, 2));
        p->report << tag + QString("bind %1: %2 ms; %3")
                               .arg(QString::fromStdString(setup.deformer.name))
                               .arg(s.bindMilliseconds(), 0, 'f', 2)
                               .arg(summary(s.deformer().statistics()));
        p->views.push_back(result);
      }
    } catch (const Cancelled&) {
      p->cancelled = true;
      p->error = "cancelled";
    } catch (...) {
      // Session turns whatever a plugin throws into an Error naming it; anything
      // else (statistics(), Qt) is caught here too: no exception leaves the thread.
      p->error = QString::fromStdString(currentExceptionMessage());
    }
    return p.release();
  }));
  refreshFrame();  // marks the views as being updated
}

void MainWindow::pipelineFinished() {
  std::unique_ptr<Pipeline> result(watcher_.result());
  busy_ = false;
  progress_->setVisible(false);
  cancelButton_->setVisible(false);
  // A result for a character replaced in the meantime is dropped (a rebuild is pending).
  if (result->character == character_) {
    for (const auto& line : result->report) appendLog(line);
    if (result->cancelled) {
      if (!rebuildPending_) {
        appendLog("set-up cancelled; the views keep the previous result");
        setStatus("cancelled: showing the previous result (marked stale)");
      }
    } else if (!result->error.isEmpty()) {
      // The methods on screen are not the ones chosen any more: show the rest mesh
      // and the error until the user changes a method or a parameter.
      pipeline_.reset();
      lastError_ = result->error;
      appendLog("error: " + result->error);
      setStatus("error: " + result->error + "\nChange a method or a parameter to retry.");
    } else {
      pipeline_ = std::move(result);
      for (auto& v : pipeline_->views) v->frameError.clear();
      setStatus("ready");
    }
  }
  if (rebuildPending_) {
    rebuildPending_ = false;
    rebuild();
    return;
  }
  recolor();
}

bool MainWindow::waitUntilReady() {
  while (busy_ || rebuildPending_) QApplication::processEvents(QEventLoop::WaitForMoreEvents, 50);
  QApplication::processEvents();
  return pipeline_ && lastError_.isEmpty() && configurationError_.isEmpty();
}

double MainWindow::duration() const { return durationSpin_->value(); }

bool MainWindow::frameFailed() const {
  if (!pipeline_) return false;
  return std::any_of(pipeline_->views.begin(), pipeline_->views.end(),
                     [](const auto& v) { return !v->frameError.isEmpty(); });
}

// ---------------------------------------------------------------------------
// Time, pose, selection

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
  refreshFrame();
}

PoseParameters MainWindow::currentPose() const {
  const Character& c = *character_;
  const int K = c.skeleton.boneCount();
  const QString source = poseCombo_->currentData().toString();
  PoseParameters p = PoseParameters::rest(K);
  if (source == "animation") {
    if (poseFileAnimation_)
      p = poseFileAnimation_->sample(time_, duration());
    else if (c.animation)
      p = c.animation->sample(time_, duration());
  } else if (source == "stress") {
    p = stressPose(c.skeleton, std::clamp(boneSpin_->value(), 0, K - 1), time_ / duration());
  } else if (source.startsWith("example:")) {
    const int j = source.mid(8).toInt();
    if (j >= 0 && j < static_cast<int>(c.examples.size())) p = c.examples[static_cast<std::size_t>(j)].pose;
  }
  applyBoneRotations(c.skeleton, boneRotations_, p);
  return p;
}

const Eigen::MatrixXd* MainWindow::groundTruth(QString* name) const {
  const QString source = poseCombo_->currentData().toString();
  const bool edited = std::any_of(boneRotations_.begin(), boneRotations_.end(), [](const auto& r) { return !r.isIdentity(); });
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
    ViewResult* result = ready && i < static_cast<int>(pipeline_->views.size()) ? pipeline_->views[static_cast<std::size_t>(i)].get() : nullptr;
    input.views.push_back({result ? result->session.get() : nullptr, viewSpec(i), result ? result->frameError : QString()});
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
  input.staticMesh = &staticV_;
  input.staticMeshName = QFileInfo(settings_.staticMesh).fileName();
  input.showSkeleton = skeletonCheck_->isChecked();
  input.showMesh = meshCheck_->isChecked();
  input.overlay = overlayCheck_->isChecked();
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
  const RenderOptions render{wireframeCheck_->isChecked(), flatCheck_->isChecked(), onTopCheck_->isChecked()};
  const Eigen::MatrixXd noV(0, 3);
  const Eigen::MatrixXi noF(0, 3);
  for (int i = 0; i < n; ++i) {
    const ComposedView& v = frame.views[static_cast<std::size_t>(i)];
    if (!v.shown) continue;
    MeshView* view = views_[static_cast<std::size_t>(i)];
    view->setRenderOptions(render);
    const ViewColoring& coloring = colorings_[static_cast<std::size_t>(i)];
    if (v.deformed)
      view->setSkeleton(frame.skeleton.V, frame.skeleton.F, frame.skeletonColors);
    else
      view->setSkeleton(frame.restSkeleton.V, frame.restSkeleton.F, frame.restSkeletonColors);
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
  }
  timing_.upload = millisecondsSince(uploadStart);
  double draw = 0;
  for (int i = 0; i < n; ++i) draw += views_[static_cast<std::size_t>(i)]->drawMilliseconds();
  timing_.draw = draw;
  QStringList perView;
  for (int i = 0; i < n; ++i) perView << QString::number(frame.views[static_cast<std::size_t>(i)].deformMilliseconds, 'f', 2);
  timingLabel_->setText(QString("deform %1 ms (%2), colors %3 ms, upload %4 ms, draw %5 ms")
                            .arg(timing_.deform, 0, 'f', 2)
                            .arg(perView.join(" + "))
                            .arg(timing_.color, 0, 'f', 2)
                            .arg(timing_.upload, 0, 'f', 2)
                            .arg(timing_.draw, 0, 'f', 2));
  if (inspectedVertex_ >= 0) inspectorLabel_->setText(inspectorText());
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
  posedBones(c.skeleton, forwardKinematics(c.skeleton, pipeline_ ? currentPose() : PoseParameters::rest(c.skeleton.boneCount())),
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
  lines << QString("vertex %1, rest (%2, %3, %4)").arg(v).arg(rest(0), 0, 'g', 5).arg(rest(1), 0, 'g', 5).arg(rest(2), 0, 'g', 5);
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
      for (std::size_t k = 0; k < w.size() && k < 4; ++k) top << QString("%1: %2").arg(w[k].second).arg(w[k].first, 0, 'f', 3);
      line += QString(" weights %1%2;").arg(top.join(", ")).arg(w.size() > 4 ? QString(" (+%1)").arg(w.size() - 4) : QString());
    }
    const Eigen::MatrixXd& V = frameV_[static_cast<std::size_t>(i)];
    if (V.rows() > v) {
      line += QString(" moved %1").arg((V.row(v) - rest).norm(), 0, 'g', 4);
      if (i > 0 && frameV_[0].rows() > v) line += QString(", %1 from view 1").arg((V.row(v) - frameV_[0].row(v)).norm(), 0, 'g', 4);
    }
    lines << line;
  }
  return lines.join("\n");
}

// ---------------------------------------------------------------------------
// Pictures and exports

QImage MainWindow::renderAt(double t, const QSize& size) {
  time_ = std::clamp(t, 0.0, duration());
  syncTimeSlider();
  refreshFrame();
  QApplication::processEvents();
  const int n = overlayCheck_->isChecked() ? 1 : viewCount();
  // 1-3 views side by side, 4 in a 2 x 2 grid (as on screen).
  const int columns = n <= 3 ? n : 2, rows = n <= 3 ? 1 : 2;
  std::vector<QImage> images;
  for (int i = 0; i < n; ++i) {
    MeshView* view = views_[static_cast<std::size_t>(i)];
    if (size.isValid()) {
      const int w = size.width() / columns + (i % columns == columns - 1 ? size.width() % columns : 0);
      const int h = size.height() / rows + (i / columns == rows - 1 ? size.height() % rows : 0);
      images.push_back(view->render(QSize(w, h)));
    } else {
      images.push_back(view->grabFramebuffer());
    }
  }
  if (n == 1) return images.front();
  int width = 0, height = 0;
  for (int i = 0; i < columns; ++i) width += images[static_cast<std::size_t>(i)].width();
  for (int r = 0; r < rows; ++r) height += images[static_cast<std::size_t>(r * columns)].height();
  QImage all(width, height, QImage::Format_RGB32);
  all.fill(Qt::white);
  QPainter painter(&all);
  int y = 0;
  for (int r = 0; r < rows; ++r) {
    int x = 0;
    for (int col = 0; col < columns; ++col) {
      const int i = r * columns + col;
      if (i >= n) break;
      painter.drawImage(x, y, images[static_cast<std::size_t>(i)]);
      x += images[static_cast<std::size_t>(i)].width();
    }
    y += images[static_cast<std::size_t>(r * columns)].height();
  }
  return all;
}

QImage MainWindow::grabWindow() {
  QApplication::processEvents();
  // QWidget::grab() leaves out what the views paint over OpenGL: draw their framebuffers over it.
  QImage image = grab().toImage();
  QPainter painter(&image);
  for (MeshView* view : views_)
    if (view->isVisible())
      painter.drawImage(QRectF(view->mapTo(this, QPoint(0, 0)), view->size()), view->grabFramebuffer());
  painter.end();
  return image;
}

std::vector<QImage> MainWindow::renderFrames(int frames, const QSize& size) {
  std::vector<QImage> images;
  const double D = duration();
  for (int i = 0; i < frames; ++i) {
    images.push_back(renderAt(D * i / std::max(1, frames - 1), size));
    if (frameFailed()) throw Error("rendering frame " + std::to_string(i) + " failed: " + lastError().toStdString());
  }
  return images;
}

ViewerSettings MainWindow::currentSettings() const {
  ViewerSettings s;
  s.dataset = settings_.dataset;
  s.animation = settings_.animation;
  s.views.clear();
  for (int i = 0; i < viewCount(); ++i) s.views.push_back(viewSpec(i));
  s.colorMode = colorCombo_->currentText();
  s.bone = boneSpin_->value();
  s.reference = referenceCombo_->currentText();
  s.fixedRange = fixedRangeCheck_->isChecked();
  s.rangeLo = rangeLoSpin_->value();
  s.rangeHi = rangeHiSpin_->value();
  s.overlay = overlayCheck_->isChecked();
  const QString source = poseCombo_->currentData().toString();
  s.poseSource = source.startsWith("example:") ? "example" : source;
  s.example = source.startsWith("example:") ? source.mid(8).toInt() : 0;
  s.duration = duration();
  s.time = time_;
  s.poseFile = poseFileAnimation_ ? poseFilePath_ : QString();
  s.boneRotations = boneRotations_;
  s.showSkeleton = skeletonCheck_->isChecked();
  s.showMesh = meshCheck_->isChecked();
  s.render = {wireframeCheck_->isChecked(), flatCheck_->isChecked(), onTopCheck_->isChecked()};
  s.camera = camera_.state();
  s.staticMesh = settings_.staticMesh;
  s.truthMesh = settings_.truthMesh;
  return s;
}

void MainWindow::saveExperiment(const QString& path) const {
  io::writeFileAtomically(path.toStdString(), experimentJson(currentSettings()));
}

void MainWindow::openExperiment() {
  const QString file = QFileDialog::getOpenFileName(this, "Open an experiment", QString(), "Experiments (*.json)");
  if (file.isEmpty()) return;
  try {
    ViewerSettings loaded = readExperiment(file);
    if (loaded.dataset.isEmpty()) loaded.dataset = settings_.dataset;
    settings_ = loaded;
    configurationError_.clear();
    populateMethods();
    time_ = settings_.time;
    loadDataset(settings_.dataset);
    appendLog("opened experiment " + file);
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

void MainWindow::saveExperimentAs() {
  const QString file = QFileDialog::getSaveFileName(this, "Save the experiment", "experiment.json", "Experiments (*.json)");
  if (file.isEmpty()) return;
  try {
    saveExperiment(file);
    appendLog("saved experiment " + file);
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

namespace {

// "WIDTHxHEIGHT" from the user, default `current`; an invalid size when cancelled.
QSize askSize(QWidget* parent, const QSize& current) {
  bool ok = false;
  const QString text = QInputDialog::getText(parent, "Image size", "width x height in pixels:", QLineEdit::Normal,
                                             QString("%1x%2").arg(current.width()).arg(current.height()), &ok);
  if (!ok) return {};
  const QStringList parts = text.toLower().split('x');
  const int w = parts.size() == 2 ? parts[0].trimmed().toInt() : 0, h = parts.size() == 2 ? parts[1].trimmed().toInt() : 0;
  if (w < 16 || h < 16 || w > 8192 || h > 8192) throw Error("image size '" + text.toStdString() + "': expected WxH, 16 to 8192 a side");
  return {w, h};
}

}  // namespace

void MainWindow::exportScreenshot() {
  try {
    const QString file = QFileDialog::getSaveFileName(this, "Save a screenshot", "screenshot.png", "PNG (*.png)");
    if (file.isEmpty()) return;
    const QSize size = askSize(this, views_[0]->size() * (overlayCheck_->isChecked() ? 1 : std::min(2, viewCount())));
    if (!size.isValid()) return;
    const QImage image = renderAt(time_, size);
    writePng(image, file.toStdString());
    appendLog(QString("wrote %1 (%2x%3)").arg(file).arg(image.width()).arg(image.height()));
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

void MainWindow::exportAnimation(const QString& format) {
  try {
    const QString file = QFileDialog::getSaveFileName(this, "Save the animation", "animation." + format,
                                                      format.toUpper() + " (*." + format + ")");
    if (file.isEmpty()) return;
    bool ok = false;
    const int frames = QInputDialog::getInt(this, "Frames", "frames over the duration:", 48, 2, 10000, 1, &ok);
    if (!ok) return;
    const QSize size = askSize(this, QSize(640, 400) * 1);
    if (!size.isValid()) return;
    playButton_->setChecked(false);
    const std::vector<QImage> images = renderFrames(frames, size);
    const double fps = frames / duration();  // N frames play the duration
    if (format == "mp4") {
      writeMp4(images, fps, file.toStdString());
    } else {
      GifWriter gif(file, images.front().width() / 2 * 2, images.front().height() / 2 * 2, duration(), frames);
      for (const QImage& image : images) gif.add(image);
      gif.close();
    }
    appendLog(QString("wrote %1 (%2 frames over %3 s)").arg(file).arg(frames).arg(duration()));
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

void MainWindow::exportObjFrames() {
  try {
    if (!pipeline_ || pipeline_->views.empty()) throw Error("nothing to export: the methods are not set up");
    const QString dir = QFileDialog::getExistingDirectory(this, "Folder for the OBJ frames of view 1");
    if (dir.isEmpty()) return;
    bool ok = false;
    const int frames = QInputDialog::getInt(this, "Frames", "frames over the duration:", 30, 1, 100000, 1, &ok);
    if (!ok) return;
    Session& s = *pipeline_->views[0]->session;
    std::vector<PoseParameters> poses;
    {
      const double D = duration();
      const struct Restore {
        double& time;
        double value;
        ~Restore() { time = value; }
      } restore{time_, time_};
      for (int i = 0; i < frames; ++i) {
        time_ = frames > 1 ? D * i / (frames - 1) : time_;
        poses.push_back(currentPose());
      }
    }
    writeObjFrames(s, dir.toStdString(), poses);  // the same files as `skinning deform --out-dir`
    appendLog(QString("wrote %1 OBJ frames of view 1 to %2").arg(frames).arg(dir));
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

void MainWindow::exportGltf() {
  try {
    if (!pipeline_ || pipeline_->views.empty()) throw Error("nothing to export: the methods are not set up");
    const QString file = QFileDialog::getSaveFileName(this, "Export view 1 as glTF", "animation.glb", "glTF (*.glb *.gltf)");
    if (file.isEmpty()) return;
    writerFor(plugins_.registry(), file.toStdString());  // an unknown extension fails before any work
    Session& s = *pipeline_->views[0]->session;
    // A rig plays the animation only: posed bones on top of it are baked.
    const bool skinned = s.deformerInfo()->capabilities.exportsAsSkinnedRig &&
                         std::all_of(boneRotations_.begin(), boneRotations_.end(), [](const auto& r) { return r.isIdentity(); });
    const int frames = 60;
    std::vector<double> times;
    std::vector<PoseParameters> poses;
    {
      const struct Restore {
        double& time;
        double value;
        ~Restore() { time = value; }
      } restore{time_, time_};
      for (int i = 0; i < frames; ++i) {
        time_ = duration() * i / (frames - 1);
        times.push_back(time_);
        poses.push_back(currentPose());
      }
    }
    // The same routine as `skinning export`.
    writeCharacterFile(plugins_.registry(), file.toStdString(), animationExport(s, std::move(times), std::move(poses), skinned));
    appendLog(QString("wrote %1: %2 frames %3").arg(file).arg(frames).arg(skinned ? "as a skinned rig" : "as morph targets"));
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

void MainWindow::appendLog(const QString& line) { log_->appendPlainText(line); }

}  // namespace skinning::gui
