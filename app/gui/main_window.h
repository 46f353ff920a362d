#pragma once
// The viewer's window: method choice (handles, weights, one or two deformers
// side by side) with controls built from each plugin's declared parameters,
// display modes (shading, handles, one bone's weights, blended bone colors),
// skeleton overlay and animation playback.
//
// Setting up a method (handles -> weights -> bind) runs off the GUI thread; the
// per-frame work (FK + deform) runs on it, since it takes milliseconds.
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
  QString dataset;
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
};

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  MainWindow(PluginManager& plugins, const ViewerSettings& settings);
  ~MainWindow() override;

  // Blocks (processing events) until the pipeline is set up; false on error.
  bool waitUntilReady();
  // The first configuration error (unknown plugin, bad parameter), else the last pipeline error.
  QString lastError() const { return configurationError_.isEmpty() ? lastError_ : configurationError_; }
  // Shows time t (seconds) and returns the views as one image.
  QImage renderAt(double t);
  double duration() const;

 private slots:
  void chooseDataset();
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
