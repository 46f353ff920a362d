#pragma once
// The viewer's window: method choice (handles, weights, one or two deformers
// side by side) with controls built from each plugin's declared parameters,
// display modes (shading, handles, one bone's weights, blended bone colors),
// skeleton overlay and animation playback.
//
// Setting up a method (handles -> weights -> bind) runs off the GUI thread; the
// per-frame work (FK + deform) runs on it, since it takes milliseconds.
//
// No fault of a plugin stops the window. A failed set-up (select, solve, bind)
// is reported in the log and the status line, and the view shows the rest mesh
// with the error until a method or a parameter changes (which rebuilds). A
// deformer that fails on a frame (throws, or returns NaN or the wrong shape,
// checked by Session::deform) is reported once; its view then shows the rest
// mesh with the error in its caption and is not deformed again until the
// pipeline is rebuilt. The other view keeps playing.
#include <QFutureWatcher>
#include <QMainWindow>
#include <QTimer>
#include <memory>
#include <optional>

#include "mesh_view.h"
#include "parameter_form.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/session.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPlainTextEdit;
class QPushButton;
class QSlider;
class QSpinBox;

namespace skinning::gui {

// Initial state, also used by the headless --screenshot/--record modes.
struct ViewerSettings {
  QString dataset;                  // a course folder or a file a character reader takes (glTF, ...)
  std::string animation = "all";    // clip of an imported file: "all", an index or a name
  MethodChoice handles{"file", {}};
  MethodChoice solver{"harmonic", {}};
  MethodChoice deformer{"lbs", {}};
  std::optional<MethodChoice> compare;  // second deformer, shown beside the first
  QString colorMode = "shading";        // shading | handles | handle | weights | bones
  int bone = 0;
  double duration = 0;  // 0: Animation::defaultDuration()
  double time = 0;
  bool showSkeleton = true;
  bool showMesh = true;
  double yaw = 0, pitch = 10;
  QString staticMesh;  // an OBJ (same vertex count) shown instead of the deformed mesh
  // The character of `dataset`, if the host loaded it already (to check its
  // options against it); otherwise the window loads `dataset`.
  std::shared_ptr<Character> character;
};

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
  // Shows time t (seconds) and returns the views as one image. A deformer that
  // fails makes lastError() non-empty (hosts that write images check it).
  QImage renderAt(double t);
  // True once a view's deformer failed on a frame (until the pipeline is rebuilt).
  bool frameFailed() const;
  double duration() const;
  // The duration the window starts with for character c: `requested` if positive,
  // else the animation's default; within [kMinDuration, kMaxDuration].
  static double initialDuration(const Character& c, double requested);

 private slots:
  void chooseDataset();
  void chooseFile();
  void rebuild();
  void pipelineFinished();
  void tick();
  void recolor();
  void refreshFrame();

 private:
  struct Pipeline;
  QWidget* buildControls();
  QWidget* buildAnimationBar();
  void loadDataset(const QString& dir);
  void setCharacter(const QString& dir, std::shared_ptr<Character> character);
  void reportFrameError(const QString& message);
  void populateMethods();
  void appendLog(const QString& line);
  MethodChoice choice(QComboBox* combo, ParameterForm* form) const;
  QString methodLabel(QComboBox* combo, ParameterForm* form) const;

  PluginManager& plugins_;
  ViewerSettings settings_;
  std::shared_ptr<Character> character_;
  std::unique_ptr<Pipeline> pipeline_;
  QFutureWatcher<Pipeline*> watcher_;
  bool busy_ = false, rebuildPending_ = false;
  QString lastError_, configurationError_;
  double time_ = 0;
  Eigen::MatrixXd staticV_;  // from ViewerSettings::staticMesh
  Eigen::MatrixXd colors_;   // #V x 3, for the current display mode
  QTimer timer_;

  OrbitCamera camera_;
  MeshView* viewA_;
  MeshView* viewB_;
  QLabel* datasetLabel_;
  QComboBox* clipCombo_;  // the clip of an imported file: all, or one
  QComboBox *handlesCombo_, *solverCombo_, *deformerCombo_, *compareCombo_, *colorCombo_;
  ParameterForm *handlesForm_, *solverForm_, *deformerForm_, *compareForm_;
  QCheckBox *compareCheck_, *skeletonCheck_, *meshCheck_, *loopCheck_;
  QSpinBox* boneSpin_;
  QDoubleSpinBox* durationSpin_;
  QSlider* timeSlider_;
  QPushButton* playButton_;
  QLabel* statusLabel_;
  QPlainTextEdit* log_;
};

}  // namespace skinning::gui
