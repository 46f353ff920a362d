#pragma once
// What the MainWindow's source files share and its header does not show: the
// window's private structs and constants. The files: main_window.cpp
// (construction, character, time, pose, the frame, picking),
// main_window_controls.cpp (the panels and menus), main_window_pipeline.cpp
// (setting the views up off the GUI thread) and main_window_export.cpp
// (pictures, experiment files, exports).
#include <QStringList>
#include <memory>
#include <string>
#include <vector>

#include "main_window.h"

namespace skinning::gui {

// Steps of the time slider over the duration.
inline constexpr int kSliderSteps = 1000;

// The controls of one view's methods.
struct MainWindow::ViewControls {
  QComboBox *handles, *solver, *deformer;
  ParameterForm *handlesForm, *solverForm, *deformerForm;
  QComboBox *reference = nullptr;  // what the view is compared with (references.h; item data: the choice's text)
  QComboBox *skeleton = nullptr;   // the view's skeleton style (kViewSkeletonStyles)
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

}  // namespace skinning::gui
