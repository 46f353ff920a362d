// MainWindow: the metrics panel. updateMetrics() runs after every frame: it
// moves the time marker and, when the state the metrics depend on changed (the
// methods set up, the pose source, the duration, the hand-set pose, the
// selected bone, the reference, the chosen metrics, the samples), cancels a
// running computation and starts a new one off the GUI thread
// (computeTimeline, metrics_timeline.h, with sessions of its own from the
// Workbench); metricsFinished() takes the result on the GUI thread. Playback
// never waits for it.
#include <QApplication>
#include <QComboBox>
#include <QFileDialog>
#include <QPointer>
#include <QSpinBox>
#include <QtConcurrent/QtConcurrent>
#include <algorithm>

#include "main_window_parts.h"
#include "skinning/error.h"
#include "skinning/io/number_parsing.h"
#include "skinning/io/output_file.h"
#include "skinning/parallel.h"

namespace skinning::gui {

namespace {
// Samples of imported clips and of the stress test (no reference frames of their own).
constexpr int kDefaultMetricsSamples = 60;
}  // namespace

QWidget* MainWindow::buildMetricsPanel() {
  metricsPanel_ = new MetricsPanel;
  connect(metricsPanel_, &MetricsPanel::metricsChanged, this, [this] { updateMetrics(); });
  connect(metricsPanel_, &MetricsPanel::seekRequested, this, &MainWindow::seek);
  connect(&metricsWatcher_, &QFutureWatcher<MetricsTimeline*>::finished, this, &MainWindow::metricsFinished);
  return metricsPanel_;
}

void MainWindow::applyMetricsSettings() {
  std::vector<TimelineMetric> chosen;
  for (const QString& key : settings_.metrics)
    if (const auto metric = parseTimelineMetric(key.toStdString())) chosen.push_back(*metric);
  metricsPanel_->setChosenMetrics(chosen);
  metricsSamples_ = settings_.metricsSamples;
}

void MainWindow::seek(double t) {
  time_ = std::clamp(t, 0.0, duration());
  syncTimeSlider();
  refreshFrame();
}

int MainWindow::metricsSampleCount() const {
  if (metricsSamples_ >= 2) return metricsSamples_;
  const QString source = poseCombo_->currentData().toString();
  if (source == "stress") return kDefaultMetricsSamples;
  if (source == "animation") {
    const Animation* animation = poseFileAnimation_      ? poseFileAnimation_.get()
                                 : character_->animation ? &*character_->animation
                                                         : nullptr;
    if (animation && animation->clip()) return kDefaultMetricsSamples;
    if (animation) return std::clamp(animation->frameCount(), 2, kMaxMetricsSamples);  // every reference frame
  }
  return 2;  // the rest pose, an example pose: the same at every time
}

std::string MainWindow::metricsStateKey() const {
  if (!character_ || !pipeline_ || busy_ || rebuildPending_ || metricsPanel_->chosenMetrics().empty()) return {};
  std::string key = std::to_string(reinterpret_cast<std::uintptr_t>(character_.get()));
  for (const auto& v : pipeline_->views) key += "|" + v->key;
  key += "|" + poseCombo_->currentData().toString().toStdString();
  key += "|" + poseFilePath_.toStdString() + std::to_string(reinterpret_cast<std::uintptr_t>(poseFileAnimation_.get()));
  key += "|" + io::exactText(duration()) + "|" + std::to_string(boneSpin_->value());
  for (const BoneRotation& r : boneRotations_)
    if (!r.isIdentity())
      key += "|" + io::exactText(r.twist) + "," + io::exactText(r.bend) + "," + io::exactText(r.side);
  QString truthName;
  const bool truth = referenceCombo_->currentText() == "truth" && groundTruth(&truthName);
  key += "|" + (truth ? truthName.toStdString() : std::string("view 1"));
  key += "|" + std::to_string(metricsSampleCount());
  for (TimelineMetric m : metricsPanel_->chosenMetrics()) key += std::string("|") + timelineMetricInfo(m).key;
  return key;
}

void MainWindow::updateMetrics() {
  if (!metricsPanel_ || !character_) return;
  MetricsPlot* plot = metricsPanel_->plot();
  plot->setDuration(duration());
  plot->setTime(time_);
  const std::vector<TimelineMetric> chosen = metricsPanel_->chosenMetrics();
  const std::string key = metricsStateKey();
  if (key.empty() || key != metricsRunningKey_) {
    if (metricsBusy_ && metricsCancel_) *metricsCancel_ = true;  // out of date; metricsFinished comes back here
  }
  if (chosen.empty()) {
    metricsPanel_->showMessage(QString());
    return;
  }
  if (key.empty()) {
    if (!metricsBusy_) metricsPanel_->showMessage(pipeline_ ? "waiting for the set-up" : "no methods set up");
    return;
  }
  if (key == metricsDoneKey_ || metricsBusy_) return;

  TimelineRequest request;
  request.workbench = workbench_;
  request.duration = duration();
  request.times = sampleTimes(metricsSampleCount(), request.duration);
  for (double t : request.times) request.poses.push_back(poseAt(t));
  request.bone = boneSpin_->value();
  request.metrics = chosen;
  QString truthName;
  const Eigen::MatrixXd* truth = referenceCombo_->currentText() == "truth" ? groundTruth(&truthName) : nullptr;
  // A copy: the window's truth may be replaced while the computation runs.
  const auto truthCopy = truth ? std::make_shared<const Eigen::MatrixXd>(*truth) : nullptr;
  const Registry& registry = plugins_.registry();
  try {
    for (int i = 0; i < viewCount(); ++i) {
      TimelineView view;
      view.setup = workbench_->resolve(viewSpec(i));
      QStringList label;
      if (!view.setup.handles.name.empty()) label << methodLabel(registry, "handles", view.setup.handles);
      label << methodLabel(registry, "solver", view.setup.solver)
            << methodLabel(registry, "deformer", view.setup.deformer);
      view.label = label.join(" / ").toStdString();
      // The reference of the difference mode, the same for every view: the truth
      // when there is one, else view 1. A reference chosen per view plugs in
      // here (referenceView or referenceMesh of this view).
      if (truthCopy) {
        view.referenceMesh = truthCopy;
        view.referenceName = "truth (" + truthName.toStdString() + ")";
      } else {
        view.referenceView = 0;
        view.referenceName = "view 1";
      }
      request.views.push_back(std::move(view));
    }
  } catch (...) {
    metricsError_ = QString::fromStdString(currentExceptionMessage());
    metricsPanel_->showMessage("error: " + withoutPaths(metricsError_));
    metricsDoneKey_ = key;
    return;
  }

  metricsBusy_ = true;
  metricsError_.clear();
  metricsRunningKey_ = key;
  metricsCancel_ = std::make_shared<std::atomic<bool>>(false);
  std::shared_ptr<std::atomic<bool>> cancel = metricsCancel_;
  metricsPanel_->plot()->setTimeline(nullptr);
  metricsPanel_->showProgress(0, QString("computing %1 samples...").arg(request.times.size()));
  QPointer<MainWindow> self(this);
  const int samples = static_cast<int>(request.times.size());
  metricsWatcher_.setFuture(
      QtConcurrent::run([request = std::move(request), cancel, self, samples]() -> MetricsTimeline* {
        auto out = std::make_unique<MetricsTimeline>();
        const auto progress = [&](double fraction) {
          QMetaObject::invokeMethod(
              self.data(),
              [self, fraction, samples] {
                if (self && self->metricsBusy_)
                  self->metricsPanel_->showProgress(fraction, QString("computing %1 samples...").arg(samples));
              },
              Qt::QueuedConnection);
          return !cancel->load();
        };
        try {
          // One thread of its own (a task arena of one): the GUI thread's per-frame
          // loops never run this computation's chunks while they wait.
          withThreadLimit(1, [&] { *out = computeTimeline(request, progress); });
        } catch (...) {
          out->failure = currentExceptionMessage();
        }
        return out.release();
      }));
}

void MainWindow::metricsFinished() {
  std::unique_ptr<MetricsTimeline> result(metricsWatcher_.result());
  metricsBusy_ = false;
  const std::string key = std::move(metricsRunningKey_);
  metricsRunningKey_.clear();
  if (!result->cancelled && key == metricsStateKey()) {
    metricsDoneKey_ = key;
    metricsError_ = QString::fromStdString(result->failure);
    for (std::size_t i = 0; i < result->errors.size() && metricsError_.isEmpty(); ++i)
      if (!result->errors[i].empty())
        metricsError_ = QString("view %1: %2").arg(i + 1).arg(QString::fromStdString(result->errors[i]));
    if (!metricsError_.isEmpty()) appendLog("metrics: error: " + metricsError_);
    metricsPanel_->showMessage(
        metricsError_.isEmpty()
            ? QString("%1 samples over %2 s").arg(result->times.size()).arg(result->duration, 0, 'g', 4)
            : "error: " + withoutPaths(metricsError_));
    metricsTimeline_ = std::move(result);
    metricsPanel_->plot()->setTimeline(metricsTimeline_);
  }
  updateMetrics();  // the state may have changed meanwhile
}

bool MainWindow::waitForMetrics() {
  waitUntilReady();
  for (;;) {
    updateMetrics();
    const std::string key = metricsStateKey();
    if (key.empty()) return false;
    if (!metricsBusy_ && key == metricsDoneKey_) return metricsError_.isEmpty() && metricsTimeline_;
    QApplication::processEvents(QEventLoop::WaitForMoreEvents, 50);
  }
}

QImage MainWindow::renderMetricsPanel(const QSize& size) {
  if (!size.isValid()) return metricsPanel_->grab().toImage();
  // A plot of its own at exactly `size`, drawn as the panel's.
  MetricsPlot plot;
  plot.setMetrics(metricsPanel_->chosenMetrics());
  plot.setDuration(duration());
  plot.setTimeline(metricsTimeline_);
  plot.setTime(time_);
  plot.resize(size);
  QImage image(size, QImage::Format_RGB32);
  image.fill(Qt::white);
  plot.render(&image);
  return image;
}

void MainWindow::writeMetricsCsv(const QString& path) const {
  if (!metricsTimeline_) throw Error("no metrics computed yet (choose a metric in the metrics panel)");
  io::writeFileAtomically(path.toStdString(), timelineCsv(*metricsTimeline_));
}

void MainWindow::exportMetricsCsv() {
  if (!metricsTimeline_) {
    appendLog("error: no metrics computed yet: choose a metric in the metrics panel under the views");
    return;
  }
  const QString file = QFileDialog::getSaveFileName(this, "Export the metrics over time", "metrics.csv", "CSV (*.csv)");
  if (file.isEmpty()) return;
  try {
    writeMetricsCsv(file);
    appendLog("wrote " + file);
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

}  // namespace skinning::gui
