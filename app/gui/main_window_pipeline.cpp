// MainWindow: setting the views up. rebuild() runs handles -> weights -> bind
// for every view off the GUI thread (skinning::Workbench, which caches handles
// and weights by method), keeps the bound sessions of unchanged views, reports
// progress and honours Cancel; pipelineFinished() takes the result on the GUI
// thread.
#include <QApplication>
#include <QComboBox>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QtConcurrent/QtConcurrent>
#include <algorithm>

#include "main_window_parts.h"
#include "skinning/error.h"

namespace skinning::gui {

namespace {

QString summary(const Statistics& stats) {
  QStringList parts;
  for (const auto& [name, value] : stats)
    parts << QString("%1 %2").arg(QString::fromStdString(name)).arg(value, 0, 'g', 4);
  return parts.join(", ");
}

}  // namespace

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
            [self, overall,
             label = QString("view %1: %2").arg(view + 1).arg(QString::fromUtf8(stage.data(), int(stage.size())))] {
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
        const MethodSet setup = workbench->resolve(specs[static_cast<std::size_t>(i)]);
        const std::string fullKey =
            (setup.handles.name.empty() ? "-" : methodKey(workbench->registry(), "handle selector", setup.handles)) +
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

bool MainWindow::frameFailed() const {
  if (!pipeline_) return false;
  return std::any_of(pipeline_->views.begin(), pipeline_->views.end(),
                     [](const auto& v) { return !v->frameError.isEmpty(); });
}

}  // namespace skinning::gui
