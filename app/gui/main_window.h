#pragma once
// The viewer's window: a comparison instrument for skinning methods.
//
// - Up to four views, each with its own handles -> weights -> deformer (controls
//   built from each plugin's declared parameters), a shared camera, and an
//   overlay mode (view 2 translucent over view 1).
// - Color modes (color_modes.h) with a legend in every view and screenshot:
//   weights, bones, handles, difference to view 1 or to the ground truth (an
//   example pose, a --truth mesh), area change, edge distortion, influences.
// - Posing: a bone tree and bone picking by click, twist/bend/side sliders on
//   the selected bone on top of any pose, a stress animation (twist 0..180°,
//   then bend 0..150°), example poses, pose files; a per-vertex inspector
//   (Ctrl+click).
// - Playback on a real clock with speed, frame stepping and reference-frame
//   ticks; timings that separate deform, color and draw time.
// - Menus and shortcuts; export of screenshots, GIF, MP4 (ffmpeg), OBJ frames
//   and glTF; experiment files (experiment.h) that reproduce the whole state.
//
// Setting up a method (handles -> weights -> bind) runs off the GUI thread with
// a progress bar and Cancel; results of unchanged steps are kept (changing a
// deformer parameter does not solve the weights again). The per-frame work (FK
// + deform + colors) runs on the GUI thread, since it takes milliseconds.
//
// No fault of a plugin stops the window. A failed set-up (select, solve, bind)
// is reported in the log and the status line, and the views show the rest mesh
// with the error until a method or a parameter changes (which rebuilds). A
// deformer that fails on a frame (throws, or returns NaN or the wrong shape,
// checked by Session::deform) is reported once; its view then shows the rest
// mesh with the error in its caption and is not deformed again until the
// pipeline is rebuilt. The other views keep playing.
#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QMainWindow>
#include <QTimer>
#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include "character_surface.h"
#include "color_modes.h"
#include "experiment.h"
#include "frame_composer.h"
#include "mesh_view.h"
#include "metrics_panel.h"
#include "metrics_timeline.h"
#include "parameter_form.h"
#include "skinning/keyed_clip.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/workbench.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QGridLayout;
class QLabel;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QSlider;
class QSpinBox;
class QTabWidget;
class QTreeWidget;

namespace skinning::gui {

// Range of the animation duration (seconds) the window accepts.
inline constexpr double kMinDuration = 0.1, kMaxDuration = 600.0;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  MainWindow(PluginManager& plugins, const ViewerSettings& settings);
  ~MainWindow() override;

  // Blocks (processing events) until the pipeline is set up; false on error.
  bool waitUntilReady();
  // The first configuration error (unknown plugin, bad parameter), else the last
  // error of the pipeline: set-up, or a deformer that failed on a frame.
  QString lastError() const { return configurationError_.isEmpty() ? lastError_ : configurationError_; }
  // Shows time t (seconds) and returns the visible views side by side, each at
  // its widget size, or (size given) the whole picture at exactly `size` pixels.
  // A deformer that fails makes lastError() non-empty (hosts that write images check it).
  QImage renderAt(double t, const QSize& size = {});
  // Fits the framing to the meshes of the frame on screen (each shown view's
  // deformed mesh, else the rest mesh) instead of everything the animation
  // sweeps, keeping angles and zoom: for still pictures (--screenshot). A camera
  // given with a target or a distance (command line, experiment) is left alone.
  void frameShownMeshes();
  // The whole window as it is on screen (controls, views with their captions and
  // legends, log), e.g. for documentation.
  QImage grabWindow();
  // True once a view's deformer failed on a frame (until the pipeline is rebuilt).
  bool frameFailed() const;
  double duration() const;
  double time() const { return time_; }
  // The duration the window starts with for character c: `requested` if positive,
  // else the animation's default; within [kMinDuration, kMaxDuration].
  static double initialDuration(const Character& c, double requested);

  // The state as an experiment (what saveExperiment writes).
  ViewerSettings currentSettings() const;
  // Writes currentSettings() as JSON, atomically. Throws Error.
  void saveExperiment(const QString& path) const;
  // Writes the per-vertex values of the current color mode for every view of
  // the last frame (value_export.h: FILE.csv, or FILE_view<i>.ply); returns the
  // files written. Throws Error.
  std::vector<std::filesystem::path> exportValues(const QString& path) const;

  // For tests and scripts: the views, their last coloring, selection and posing.
  int viewCount() const;
  MeshView* view(int i) const { return views_[static_cast<std::size_t>(i)]; }
  const ViewColoring& coloring(int i) const { return colorings_[static_cast<std::size_t>(i)]; }
  int selectedBone() const;
  void selectBone(int bone);
  void setBoneRotation(int bone, const BoneRotation& rotation);
  // Picks what is under pixel `position` of view i: a bone (plain click) or a
  // vertex for the inspector (Ctrl+click). Returns the bone or vertex, or -1.
  int pickBone(int view, const QPoint& position);
  int pickVertex(int view, const QPoint& position);
  QString inspectorText() const;
  const FrameTiming& frameTiming() const { return timing_; }
  // Advances playback by `seconds` of wall-clock time (what the timer does).
  void advance(double seconds);
  // Shows time t (seconds, clamped to the duration), as a click in the metrics panel does.
  void seek(double t);

  // The metrics panel (main_window_metrics.cpp): the chosen metrics of every
  // view over the whole pose source, computed off the GUI thread whenever the
  // methods, the pose source, the reference, the selected bone or the hand-set
  // pose change (a running computation is cancelled and redone).
  MetricsPanel* metricsPanel() const { return metricsPanel_; }
  // Blocks (processing events) until the metrics of the current state are
  // computed; false when no metric is chosen, the methods are not set up, or it
  // failed (lastMetricsError()).
  bool waitForMetrics();
  // The last finished computation (null before the first).
  std::shared_ptr<const MetricsTimeline> metricsTimeline() const { return metricsTimeline_; }
  QString lastMetricsError() const { return metricsError_; }
  // The panel as an image at `size` (its widget size when invalid), e.g. for --metrics-plot.
  QImage renderMetricsPanel(const QSize& size = {});
  // Writes timelineCsv of the current metrics, atomically. Throws Error when
  // there are none (waitForMetrics first).
  void writeMetricsCsv(const QString& path) const;

  // ---- Posing by hand and keyed clips (main_window_posing.cpp) ----
  const std::vector<BoneRotation>& boneRotations() const { return boneRotations_; }
  // The vertices view i shows (#V x 3; empty where it failed), as the last frame deformed them.
  const Eigen::MatrixXd& frameVertices(int i) const { return frameV_[static_cast<std::size_t>(i)]; }
  void resetAllBones();
  // The rotation gizmo of `bone` under `pose` (FK): rings about the axes that
  // changing only its twist, bend or side angle turns the bone about, at its posed head.
  GizmoRings gizmoFor(int bone, const PoseParameters& pose) const;
  const KeyedClip& keys() const { return keys_; }
  // Key: the hand pose of every bone at time(), replacing a key at that time; returns its index.
  int addKey();
  void removeKey(int i);
  void moveKeyToCurrentTime(int i);
  // Writes the keys: a character file (.glb, .gltf: view 1's rig with the clip as
  // its animation, key times from 0) or a course clip (DIR/pose.dmat or DIR:
  // pose.dmat and times.dmat, all at once). Throws Error.
  void saveClip(const QString& path);
  // Replaces the keys by a clip file's (readKeyedClip) and plays it (pose source "clip"). Throws Error.
  void loadClip(const QString& path);

 private slots:
  void chooseDataset();
  void chooseFile();
  void rebuild();
  void pipelineFinished();
  void tick();
  void recolor();
  void refreshFrame();

 private:
  struct ViewControls;
  struct ViewResult;
  struct Pipeline;
  QWidget* buildControls();
  QWidget* buildViewControls(int i);
  QWidget* buildPosingControls();
  QWidget* buildAnimationBar();
  void buildMenus();
  QWidget* buildKeyControls();
  void setKeys(KeyedClip keys);  // the keyed clip, its list and the "clip" pose source
  void updateKeyList();
  void markPosedBones();                     // the bone tree's marks of the hand-posed bones
  void dragGizmo(int ring, double degrees);  // a view's gizmo drag on the selected bone
  void loadDataset(const QString& dir);
  void setCharacter(const QString& dir, std::shared_ptr<Character> character);
  void reportFrameError(const QString& message);
  void populateMethods();
  void appendLog(const QString& line);
  void layoutViews();
  // The texture and checker modes for the character on screen: each view's texture coordinates and texture, the
  // color list's entries enabled (or disabled with the reason as their tooltip).
  void updateSurfaceModes();
  // Points the camera at what the character's animation sweeps.
  void frameCharacter();
  void updateBoneTree();
  void updatePoseSources();
  void syncTimeSlider();
  void syncBoneSliders();
  void loadPoseFile(const QString& path);
  PoseParameters currentPose() const;     // at time()
  PoseParameters poseAt(double t) const;  // the pose source at time t, with the hand-set rotations
  const Eigen::MatrixXd* groundTruth(QString* name) const;
  ViewSpec viewSpec(int i) const;
  void setStatus(const QString& text);
  // Exports, each asking for a file (interactive) and reporting in the log.
  void exportScreenshot();
  void exportAnimation(const QString& format);  // "gif" | "mp4"
  void exportObjFrames();
  void exportGltf();
  void exportValuesAs(const QString& format);  // "csv" | "ply"
  void fillReferenceCombos();
  void openExperiment();
  void saveExperimentAs();
  std::vector<QImage> renderFrames(int frames, const QSize& size);
  // The metrics panel (main_window_metrics.cpp).
  QWidget* buildMetricsPanel();
  void updateMetrics();  // the marker; a new computation when the state changed
  void metricsFinished();
  std::string metricsStateKey() const;
  int metricsSampleCount() const;
  void exportMetricsCsv();
  void applyMetricsSettings();  // settings_.metrics and metricsSamples to the panel

  PluginManager& plugins_;
  ViewerSettings settings_;
  std::shared_ptr<Character> character_;
  std::unique_ptr<Pipeline> pipeline_;
  std::shared_ptr<Workbench> workbench_;  // the character's; shared with a running set-up
  QFutureWatcher<Pipeline*> watcher_;
  std::shared_ptr<std::atomic<bool>> cancel_;
  bool busy_ = false, rebuildPending_ = false;
  QString lastError_, configurationError_;
  double time_ = 0;
  bool rendering_ = false;                        // renderAt: a still frame for a picture (full checks)
  bool explicitCamera_ = false;                   // the settings gave the camera's target or distance
  Eigen::MatrixXd staticV_;                       // from ViewerSettings::staticMesh
  Eigen::MatrixXd truthV_;                        // from ViewerSettings::truthMesh
  std::vector<Eigen::MatrixXd> truthSequence_;    // from ViewerSettings::truthSequence
  std::unique_ptr<Animation> poseFileAnimation_;  // a loaded pose .dmat, played instead of the animation
  QString poseFilePath_;
  std::vector<BoneRotation> boneRotations_;
  CharacterSurface surface_;  // the character's texture coordinates and decoded texture
  KeyedClip keys_;
  std::shared_ptr<const KeyframeClip> keyedClip_;  // keys_ as a clip (null: no keys)
  QTreeWidget* keyList_;
  QComboBox* gizmoCombo_;
  std::vector<ViewColoring> colorings_;
  std::vector<Eigen::MatrixXd> frameV_;  // the last frame of each view (empty where it failed)
  int inspectedVertex_ = -1;
  FrameComposer composer_;  // the per-frame work, without widgets
  FrameTiming timing_;
  QTimer timer_;
  QElapsedTimer clock_;

  OrbitCamera camera_;
  std::vector<MeshView*> views_;
  QGridLayout* viewGrid_;
  std::vector<std::unique_ptr<ViewControls>> viewControls_;
  QTabWidget* viewTabs_;
  QSpinBox* viewCountSpin_;
  QSpinBox* threadsSpin_;  // the process-wide thread count (parallel.h); 0: every core
  QCheckBox* overlayCheck_;
  QLabel* datasetLabel_;
  QComboBox* clipCombo_;  // the clip of an imported file: all, or one
  QComboBox *colorCombo_, *referenceCombo_, *poseCombo_, *skeletonStyleCombo_, *boneLabelsCombo_;
  QCheckBox *fixedRangeCheck_, *skeletonCheck_, *meshCheck_, *loopCheck_, *wireframeCheck_, *flatCheck_, *onTopCheck_,
      *orthoCheck_;
  QDoubleSpinBox *rangeLoSpin_, *rangeHiSpin_, *durationSpin_, *speedSpin_;
  // The slice plane (slice_plane.h): on/off, position along the selected bone, two tilts.
  QCheckBox* sliceCheck_;
  QDoubleSpinBox *sliceAtSpin_, *sliceTiltASpin_, *sliceTiltBSpin_;
  SliceSettings sliceSettings() const;
  QSpinBox* boneSpin_;
  QSpinBox* checkerSpin_;  // the checker mode's squares per UV unit
  QTreeWidget* boneTree_;
  QSlider *twistSlider_, *bendSlider_, *sideSlider_;
  QLabel* inspectorLabel_;
  QSlider* timeSlider_;
  QLabel* timeLabel_;
  QPushButton* playButton_;
  QLabel *statusLabel_, *timingLabel_;
  QProgressBar* progress_;
  QPushButton* cancelButton_;
  QPlainTextEdit* log_;

  // The metrics panel's computation.
  MetricsPanel* metricsPanel_ = nullptr;
  int metricsSamples_ = 0;  // ViewerSettings::metricsSamples
  QFutureWatcher<MetricsTimeline*> metricsWatcher_;
  std::shared_ptr<std::atomic<bool>> metricsCancel_;
  bool metricsBusy_ = false;
  std::string metricsRunningKey_, metricsDoneKey_;  // the state of the running and of the last finished computation
  std::shared_ptr<const MetricsTimeline> metricsTimeline_;
  QString metricsError_;
};

}  // namespace skinning::gui
