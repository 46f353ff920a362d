// MainWindow: the control panels (character, views, display, pose, inspector,
// progress), the animation bar, the menus, and filling the method boxes from the
// registry and the settings.
#include <QAction>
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
#include <QLabel>
#include <QMenuBar>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSlider>
#include <QSpinBox>
#include <QTabWidget>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "main_window_parts.h"
#include "skinning/error.h"
#include "skinning/parallel.h"

namespace skinning::gui {

namespace {
constexpr double kStepSeconds = 1.0 / 30.0;
}  // namespace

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
  {
    // What the comparing color modes (difference, signed, weight differences) compare this view with.
    auto* row = new QHBoxLayout;
    controls->reference = new QComboBox;
    controls->reference->setObjectName(QString("view%1Reference").arg(i + 1));
    controls->reference->setToolTip(
        "Reference of this view in the difference, signed and weight-difference modes: the default (the window's "
        "\"compare with\"), rest, another view, an example shape, the ground truth, the truth sequence's frame "
        "at this time, or the character's own skinning");
    row->addWidget(new QLabel("compare with"));
    row->addWidget(controls->reference, 1);
    layout->addLayout(row);
    connect(controls->reference, &QComboBox::currentIndexChanged, this, &MainWindow::recolor);
  }
  // This view's skeleton, over the Display box's style (experiment.h: kViewSkeletonStyles).
  auto* skeletonRow = new QHBoxLayout;
  skeletonRow->addWidget(new QLabel("skeleton"));
  controls->skeleton = new QComboBox;
  controls->skeleton->setObjectName(prefix.isEmpty() ? QString("viewSkeleton") : prefix + "Skeleton");
  controls->skeleton->addItems(kViewSkeletonStyles);
  controls->skeleton->setToolTip(
      "This view's skeleton: default (the Display box's style), full, thin, translucent or none (hidden), so the "
      "compared region stays visible");
  skeletonRow->addWidget(controls->skeleton, 1);
  layout->addLayout(skeletonRow);
  connect(controls->skeleton, &QComboBox::currentIndexChanged, this, &MainWindow::refreshFrame);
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
  clipCombo_->setToolTip(
      "Animation clip of the file: one of them, or every clip one after another (or at once, when they animate "
      "different joints)");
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
  checkerSpin_ = new QSpinBox;
  checkerSpin_->setObjectName("checkerScale");
  checkerSpin_->setRange(1, 1024);
  checkerSpin_->setValue(16);
  checkerSpin_->setSuffix(" squares per UV unit");
  checkerSpin_->setToolTip("checker mode: the number of squares per unit of u and of v");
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
  // The skeleton's style and the bone numbers (experiment.h: kSkeletonStyles, kBoneLabelChoices).
  skeletonStyleCombo_ = new QComboBox;
  skeletonStyleCombo_->setObjectName("skeletonStyle");
  skeletonStyleCombo_->addItems(kSkeletonStyles);
  skeletonStyleCombo_->setToolTip("auto: thin and translucent in comparisons (difference mode or several views)");
  boneLabelsCombo_ = new QComboBox;
  boneLabelsCombo_->setObjectName("boneLabels");
  boneLabelsCombo_->addItems(kBoneLabelChoices);
  boneLabelsCombo_->setToolTip("auto: bone numbers in the handles and bones modes");
  auto* styleRow = new QHBoxLayout;
  styleRow->addWidget(skeletonStyleCombo_);
  styleRow->addWidget(new QLabel("bone numbers"));
  styleRow->addWidget(boneLabelsCombo_);
  auto* checks = new QGridLayout;
  checks->addWidget(meshCheck_, 0, 0);
  checks->addWidget(skeletonCheck_, 0, 1);
  checks->addWidget(onTopCheck_, 0, 2);
  checks->addWidget(wireframeCheck_, 1, 0);
  checks->addWidget(flatCheck_, 1, 1);
  checks->addWidget(orthoCheck_, 1, 2);
  displayLayout->addRow("color", colorCombo_);
  displayLayout->addRow("default reference", referenceCombo_);
  displayLayout->addRow("checker", checkerSpin_);
  displayLayout->addRow("range", rangeRow);
  displayLayout->addRow("bone", boneSpin_);
  displayLayout->addRow("skeleton", styleRow);
  displayLayout->addRow(checks);
  // The slice plane through the selected bone (slice_plane.h).
  sliceCheck_ = new QCheckBox("slice");
  sliceCheck_->setObjectName("slice");
  sliceCheck_->setToolTip(
      "A plane across the selected bone: its section outline in every view, and an inset that overlays them with "
      "the section area as % of rest and the twist collapse");
  sliceAtSpin_ = new QDoubleSpinBox;
  sliceAtSpin_->setObjectName("sliceAt");
  sliceAtSpin_->setRange(0, 1);
  sliceAtSpin_->setSingleStep(0.05);
  sliceAtSpin_->setToolTip("where along the bone: 0 at the head (the joint), 1 at the tail");
  sliceTiltASpin_ = new QDoubleSpinBox;
  sliceTiltBSpin_ = new QDoubleSpinBox;
  for (QDoubleSpinBox* spin : {sliceTiltASpin_, sliceTiltBSpin_}) {
    spin->setRange(-kMaxSliceTilt, kMaxSliceTilt);
    spin->setSingleStep(5);
    spin->setSuffix(QString::fromUtf8("\u00b0"));
    spin->setToolTip("tilt of the plane from perpendicular to the bone (degrees about its two in-plane axes)");
  }
  sliceTiltASpin_->setObjectName("sliceTiltA");
  sliceTiltBSpin_->setObjectName("sliceTiltB");
  auto* sliceRow = new QHBoxLayout;
  sliceRow->addWidget(sliceCheck_);
  sliceRow->addWidget(new QLabel("at"));
  sliceRow->addWidget(sliceAtSpin_);
  sliceRow->addWidget(new QLabel("tilt"));
  sliceRow->addWidget(sliceTiltASpin_);
  sliceRow->addWidget(sliceTiltBSpin_);
  displayLayout->addRow("slice", sliceRow);
  connect(sliceCheck_, &QCheckBox::toggled, this, &MainWindow::refreshFrame);
  for (QDoubleSpinBox* spin : {sliceAtSpin_, sliceTiltASpin_, sliceTiltBSpin_})
    connect(spin, &QDoubleSpinBox::valueChanged, this, &MainWindow::refreshFrame);
  connect(colorCombo_, &QComboBox::currentIndexChanged, this, &MainWindow::recolor);
  connect(checkerSpin_, &QSpinBox::valueChanged, this, &MainWindow::refreshFrame);
  connect(referenceCombo_, &QComboBox::currentIndexChanged, this, &MainWindow::recolor);
  for (QComboBox* combo : {skeletonStyleCombo_, boneLabelsCombo_})
    connect(combo, &QComboBox::currentIndexChanged, this, &MainWindow::refreshFrame);
  connect(fixedRangeCheck_, &QCheckBox::toggled, this, &MainWindow::recolor);
  connect(rangeLoSpin_, &QDoubleSpinBox::valueChanged, this, &MainWindow::recolor);
  connect(rangeHiSpin_, &QDoubleSpinBox::valueChanged, this, &MainWindow::recolor);
  connect(boneSpin_, &QSpinBox::valueChanged, this, [this](int bone) { selectBone(bone); });
  for (QCheckBox* check : {skeletonCheck_, meshCheck_, wireframeCheck_, flatCheck_, onTopCheck_})
    connect(check, &QCheckBox::toggled, this, &MainWindow::refreshFrame);
  connect(orthoCheck_, &QCheckBox::toggled, this, [this](bool on) { camera_.setOrthographic(on); });
  layout->addWidget(display);
  layout->addWidget(buildPosingControls());
  layout->addWidget(buildKeyControls());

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
  boneTree_->setHeaderLabels({"bone", "name", "hand pose"});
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
    // A slider sets its own angle only (the others keep what the gizmo gave them).
    connect(s, &QSlider::valueChanged, this, [this, s] {
      const int bone = selectedBone();
      if (bone < 0 || bone >= static_cast<int>(boneRotations_.size())) return;
      BoneRotation r = boneRotations_[static_cast<std::size_t>(bone)];
      (s == twistSlider_ ? r.twist : s == bendSlider_ ? r.bend : r.side) = s->value();
      setBoneRotation(bone, r);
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
  connect(resetAll, &QPushButton::clicked, this, &MainWindow::resetAllBones);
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
      refreshFrame();  // the still frame: with the checks skipped during playback (self-intersections)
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
  action(exports, "Metrics over time (CSV)...", QKeySequence(), [this] { exportMetricsCsv(); });
  action(exports, "Per-vertex values (CSV)...", QKeySequence(), [this] { exportValuesAs("csv"); });
  action(exports, "Per-vertex values (PLY, one per view)...", QKeySequence(), [this] { exportValuesAs("ply"); });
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
  action(playback, "Rest pose", QKeySequence("R"),
         [this] { poseCombo_->setCurrentIndex(poseCombo_->findData("rest")); });
  action(playback, "Animation", QKeySequence("A"),
         [this] { poseCombo_->setCurrentIndex(poseCombo_->findData("animation")); });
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
    const QSignalBlocker b4(v.skeleton);
    const QString style = i < static_cast<int>(settings_.viewSkeletonStyles.size())
                              ? settings_.viewSkeletonStyles[static_cast<std::size_t>(i)]
                              : QString("default");
    if (!kViewSkeletonStyles.contains(style))
      configurationError("unknown skeleton style '" + style + "' of view " + QString::number(i + 1));
    v.skeleton->setCurrentText(kViewSkeletonStyles.contains(style) ? style : QString("default"));
  }
  fillReferenceCombos();
  const QSignalBlocker blocks[] = {
      QSignalBlocker(viewCountSpin_),   QSignalBlocker(colorCombo_),         QSignalBlocker(referenceCombo_),
      QSignalBlocker(fixedRangeCheck_), QSignalBlocker(rangeLoSpin_),        QSignalBlocker(rangeHiSpin_),
      QSignalBlocker(overlayCheck_),    QSignalBlocker(skeletonStyleCombo_), QSignalBlocker(boneLabelsCombo_)};
  viewCountSpin_->setValue(count);
  if (!parseColorMode(settings_.colorMode)) configurationError("unknown color mode '" + settings_.colorMode + "'");
  colorCombo_->setCurrentText(settings_.colorMode);
  {
    const QSignalBlocker block(checkerSpin_);
    checkerSpin_->setValue(settings_.checkerScale);
  }
  referenceCombo_->setCurrentText(settings_.reference);
  fixedRangeCheck_->setChecked(settings_.fixedRange);
  rangeLoSpin_->setValue(settings_.rangeLo);
  rangeHiSpin_->setValue(settings_.rangeHi);
  overlayCheck_->setChecked(settings_.overlay);
  skeletonCheck_->setChecked(settings_.showSkeleton);
  if (!kSkeletonStyles.contains(settings_.skeletonStyle))
    configurationError("unknown skeleton style '" + settings_.skeletonStyle + "'");
  skeletonStyleCombo_->setCurrentText(settings_.skeletonStyle);
  if (!kBoneLabelChoices.contains(settings_.boneLabels))
    configurationError("unknown bone-label choice '" + settings_.boneLabels + "'");
  boneLabelsCombo_->setCurrentText(settings_.boneLabels);
  meshCheck_->setChecked(settings_.showMesh);
  wireframeCheck_->setChecked(settings_.render.wireframe);
  flatCheck_->setChecked(settings_.render.flat);
  onTopCheck_->setChecked(settings_.render.skeletonOnTop);
  orthoCheck_->setChecked(settings_.camera ? settings_.camera->orthographic : settings_.orthographic);
  sliceAtSpin_->setValue(settings_.slice.at);
  sliceTiltASpin_->setValue(settings_.slice.tiltA);
  sliceTiltBSpin_->setValue(settings_.slice.tiltB);
  sliceCheck_->setChecked(settings_.slice.on);
  layoutViews();
}

void MainWindow::fillReferenceCombos() {
  // Every choice the character allows; those that do not apply on a frame (a view
  // beyond the view count, no truth loaded) are refused in the view's caption.
  QStringList choices{""};
  choices << "rest";
  for (int k = 0; k < kMaxViews; ++k) choices << QString("view %1").arg(k + 1);
  if (character_)
    for (std::size_t j = 0; j < character_->examples.size(); ++j) choices << QString("example %1").arg(j);
  choices << "truth"
          << "sequence"
          << "skin";
  for (int i = 0; i < kMaxViews; ++i) {
    QComboBox* combo = viewControls_[static_cast<std::size_t>(i)]->reference;
    const QSignalBlocker block(combo);
    const QString wanted = i < static_cast<int>(settings_.viewReferences.size())
                               ? settings_.viewReferences[static_cast<std::size_t>(i)]
                               : QString();
    combo->clear();
    for (const QString& c : choices)
      if (c != QString("view %1").arg(i + 1)) combo->addItem(c.isEmpty() ? QString("default") : c, c);
    const int at = combo->findData(wanted);
    if (at < 0 && character_ && i < static_cast<int>(settings_.viewReferences.size())) {
      const QString message = QString("view %1: reference '%2' is not available").arg(i + 1).arg(wanted);
      if (configurationError_.isEmpty()) configurationError_ = message;
      appendLog("error: " + message);
    }
    combo->setCurrentIndex(std::max(0, at));
  }
}

int MainWindow::viewCount() const { return viewCountSpin_->value(); }

SliceSettings MainWindow::sliceSettings() const {
  return {sliceCheck_->isChecked(), sliceAtSpin_->value(), sliceTiltASpin_->value(), sliceTiltBSpin_->value()};
}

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

}  // namespace skinning::gui
