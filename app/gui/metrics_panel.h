#pragma once
// The metrics panel under the views: the chosen metrics of every view plotted
// over the animation (metrics_timeline.h), drawn by hand with QPainter.
//
//   [x] volume  [ ] RMS  ...   (a check box per metric)   progress while computing
//   one plot per chosen metric, stacked: x = time over the pose source's whole
//   duration, y = the metric; one curve per view in the view's color
//   (viewColor), the current time as a vertical line (kTimeMarkerColor) that
//   follows playback. A click (or a drag) in a plot asks to seek there
//   (seekRequested).
// The panel only shows: the window computes the timeline off the GUI thread
// (main_window_metrics.cpp) and hands it over with setTimeline.
#include <QColor>
#include <QImage>
#include <QWidget>
#include <memory>
#include <vector>

#include "colors.h"
#include "metrics_timeline.h"

class QCheckBox;
class QPainter;
class QLabel;
class QProgressBar;

namespace skinning::gui {

// The time marker's color (no curve uses it).
inline const QColor kTimeMarkerColor(220, 0, 90);

// The stacked plots.
class MetricsPlot : public QWidget {
  Q_OBJECT
 public:
  MetricsPlot();
  // The values to draw (null: nothing yet), and the metrics to draw, one plot each.
  void setTimeline(std::shared_ptr<const MetricsTimeline> timeline);
  void setMetrics(const std::vector<TimelineMetric>& metrics);
  void setTime(double seconds);
  // The duration the x axis spans (the pose source's; the timeline's when it has one).
  void setDuration(double seconds);
  double duration() const { return duration_; }
  // The horizontal extent shared by the plots (pixels of this widget): time t
  // is drawn at x = plotLeft() + t / duration * plotWidth().
  int plotLeft() const;
  int plotWidth() const;
  // The time under pixel column x (clamped to [0, duration]).
  double timeAt(int x) const;
  QSize sizeHint() const override;
  QSize minimumSizeHint() const override;

 signals:
  void seekRequested(double seconds);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;

 private:
  void drawCurves(QPainter& painter) const;  // everything but the time marker

  QImage cache_;  // drawCurves at the widget's size
  bool cacheStale_ = true;
  std::shared_ptr<const MetricsTimeline> timeline_;
  std::vector<TimelineMetric> metrics_;
  double time_ = 0, duration_ = 1;
};

class MetricsPanel : public QWidget {
  Q_OBJECT
 public:
  MetricsPanel();
  std::vector<TimelineMetric> chosenMetrics() const;
  void setChosenMetrics(const std::vector<TimelineMetric>& metrics);  // without emitting metricsChanged
  MetricsPlot* plot() const { return plot_; }
  // The state line: progress of a computation (fraction in [0, 1]), or a message.
  void showProgress(double fraction, const QString& text);
  void showMessage(const QString& text);

 signals:
  void metricsChanged();
  void seekRequested(double seconds);

 private:
  std::vector<QCheckBox*> checks_;  // one per timelineMetrics(), in order
  QProgressBar* progress_;
  QLabel* message_;
  MetricsPlot* plot_;
};

}  // namespace skinning::gui
