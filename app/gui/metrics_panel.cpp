#include "metrics_panel.h"

#include <QCheckBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QProgressBar>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

namespace skinning::gui {

namespace {
// Margins of the plots: y labels on the left, the legend above, time labels below.
constexpr int kLeft = 64, kRight = 12, kLegend = 18, kAxis = 16, kRowHeight = 64;

QString tickText(double value) { return QString::number(value, 'g', 4); }
}  // namespace

MetricsPlot::MetricsPlot() {
  setObjectName("metricsPlot");
  setMouseTracking(false);
  setCursor(Qt::PointingHandCursor);
  setToolTip("Click or drag to seek");
}

void MetricsPlot::setTimeline(std::shared_ptr<const MetricsTimeline> timeline) {
  timeline_ = std::move(timeline);
  if (timeline_) duration_ = timeline_->duration;
  cacheStale_ = true;
  update();
}

void MetricsPlot::setMetrics(const std::vector<TimelineMetric>& metrics) {
  metrics_ = metrics;
  cacheStale_ = true;
  updateGeometry();
  update();
}

void MetricsPlot::setTime(double seconds) {
  if (seconds == time_) return;
  time_ = seconds;
  update();
}

void MetricsPlot::setDuration(double seconds) {
  if (!(seconds > 0) || seconds == duration_) return;
  duration_ = seconds;
  cacheStale_ = true;
  update();
}

int MetricsPlot::plotLeft() const { return kLeft; }
int MetricsPlot::plotWidth() const { return std::max(1, width() - kLeft - kRight); }

double MetricsPlot::timeAt(int x) const {
  return std::clamp(static_cast<double>(x - plotLeft()) / plotWidth(), 0.0, 1.0) * duration_;
}

QSize MetricsPlot::sizeHint() const {
  return {600, kLegend + kAxis + kRowHeight * std::max<int>(1, static_cast<int>(metrics_.size()))};
}
QSize MetricsPlot::minimumSizeHint() const {
  return {200, kLegend + kAxis + 40 * std::max<int>(1, static_cast<int>(metrics_.size()))};
}

void MetricsPlot::mousePressEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton) emit seekRequested(timeAt(static_cast<int>(event->position().x())));
}

void MetricsPlot::mouseMoveEvent(QMouseEvent* event) {
  if (event->buttons() & Qt::LeftButton) emit seekRequested(timeAt(static_cast<int>(event->position().x())));
}

void MetricsPlot::paintEvent(QPaintEvent*) {
  // The curves change with the timeline, not with the time: drawn once into a
  // picture, then only the marker per frame.
  const qreal ratio = devicePixelRatioF();
  const QSize pixels = size() * ratio;
  if (cacheStale_ || cache_.size() != pixels) {
    cache_ = QImage(pixels, QImage::Format_RGB32);
    cache_.setDevicePixelRatio(ratio);
    QPainter c(&cache_);
    drawCurves(c);
    cacheStale_ = false;
  }
  QPainter p(this);
  p.drawImage(0, 0, cache_);
  const int rows = static_cast<int>(metrics_.size());
  if (rows == 0) return;
  const int left = plotLeft(), width = plotWidth();
  const int rowHeight = std::max(20, (height() - kLegend - kAxis) / rows);
  const int axisTop = kLegend + rows * rowHeight - 2;
  QFont small = font();
  small.setPointSizeF(std::max(6.0, small.pointSizeF() * 0.85));
  p.setFont(small);
  const int x = left + static_cast<int>(std::lround(std::clamp(time_ / duration_, 0.0, 1.0) * width));
  p.setPen(QPen(kTimeMarkerColor, 1));
  p.drawLine(x, kLegend, x, kLegend + rows * rowHeight - 4);
  p.setPen(QColor(90, 90, 90));
  p.drawText(QRect(left, axisTop, width, kAxis), Qt::AlignHCenter | Qt::AlignVCenter,
             QString("t = %1 s").arg(time_, 0, 'f', 3));
}

void MetricsPlot::drawCurves(QPainter& p) const {
  p.fillRect(rect(), Qt::white);
  const int rows = static_cast<int>(metrics_.size());
  if (rows == 0) return;
  const int left = plotLeft(), width = plotWidth();
  const int rowHeight = std::max(20, (height() - kLegend - kAxis) / rows);
  const MetricsTimeline* t = timeline_.get();
  QFont small = font();
  small.setPointSizeF(std::max(6.0, small.pointSizeF() * 0.85));
  p.setFont(small);
  const QFontMetrics fm(small);

  // The legend: one swatch and label per view.
  if (t) {
    int x = left;
    for (std::size_t i = 0; i < t->views.size(); ++i) {
      const QString label = QString("view %1: %2").arg(i + 1).arg(QString::fromStdString(t->views[i].label));
      p.fillRect(x, 5, 14, 8, viewColor(static_cast<int>(i)));
      p.setPen(Qt::black);
      p.drawText(x + 18, 4 + fm.ascent(), label);
      x += 18 + fm.horizontalAdvance(label) + 16;
    }
  }

  auto xOf = [&](double time) { return left + time / duration_ * width; };
  for (int r = 0; r < rows; ++r) {
    const TimelineMetric metric = metrics_[static_cast<std::size_t>(r)];
    const TimelineMetricInfo& info = timelineMetricInfo(metric);
    const QRect box(left, kLegend + r * rowHeight, width, rowHeight - 4);
    p.setPen(QColor(200, 200, 200));
    p.drawRect(box.adjusted(0, 0, -1, -1));
    // The range over every view's finite values.
    double lo = INFINITY, hi = -INFINITY;
    bool any = false;
    for (int i = 0; t && i < static_cast<int>(t->views.size()); ++i) {
      if (!hasValues(*t, i, metric)) continue;
      for (const PoseMetrics& m : t->values[static_cast<std::size_t>(i)]) {
        const double v = timelineValue(m, metric);
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v), any = true;
      }
    }
    QString note;
    if (!t) {
      note = "computing...";
    } else if (!any) {
      note = metric == TimelineMetric::Volume && !t->closedSurface ? "open surface: no volume"
             : needsReference(metric)                              ? "no view has a reference to compare with"
                                                                   : "no values";
    }
    if (any) {
      const double span = hi - lo, pad = span > 0 ? 0.08 * span : hi != 0 ? 1e-3 * std::abs(hi) : 1.0;
      // Values that are never negative (ratios, distances, counts) keep 0 as the floor.
      lo = lo >= 0 ? std::max(0.0, lo - pad) : lo - pad;
      hi += pad;
      auto yOf = [&](double v) { return box.bottom() - (v - lo) / (hi - lo) * (box.height() - 1); };
      p.setPen(QColor(90, 90, 90));
      p.drawText(QRect(0, box.top(), left - 4, fm.height()), Qt::AlignRight | Qt::AlignTop, tickText(hi));
      p.drawText(QRect(0, box.bottom() - fm.height(), left - 4, fm.height()), Qt::AlignRight | Qt::AlignBottom,
                 tickText(lo));
      p.setRenderHint(QPainter::Antialiasing, true);
      for (int i = 0; i < static_cast<int>(t->views.size()); ++i) {
        if (!hasValues(*t, i, metric)) continue;
        QPainterPath path;
        bool drawing = false;
        for (std::size_t s = 0; s < t->times.size(); ++s) {
          const double v = timelineValue(t->values[static_cast<std::size_t>(i)][s], metric);
          if (!std::isfinite(v)) {
            drawing = false;  // a gap where the metric does not apply
            continue;
          }
          const QPointF point(xOf(t->times[s]), yOf(v));
          if (drawing)
            path.lineTo(point);
          else
            path.moveTo(point);
          drawing = true;
        }
        p.setPen(QPen(viewColor(i), 1.6));
        p.drawPath(path);
      }
      p.setRenderHint(QPainter::Antialiasing, false);
    }
    p.setPen(Qt::black);
    p.drawText(box.adjusted(6, 2, -6, -2), Qt::AlignLeft | Qt::AlignTop,
               QString("%1 [%2]").arg(info.title, info.unit) + (note.isEmpty() ? QString() : "   " + note));
  }
  // The time axis.
  const int axisTop = kLegend + rows * rowHeight - 2;
  p.setPen(QColor(90, 90, 90));
  p.drawText(QRect(left, axisTop, width, kAxis), Qt::AlignLeft | Qt::AlignVCenter, "0 s");
  p.drawText(QRect(left, axisTop, width, kAxis), Qt::AlignRight | Qt::AlignVCenter, tickText(duration_) + " s");
}

MetricsPanel::MetricsPanel() {
  setObjectName("metricsPanel");
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  layout->setSpacing(2);
  auto* row = new QHBoxLayout;
  auto* title = new QLabel("<b>Metrics over time:</b>");
  title->setToolTip("Every view's metrics over the whole animation, computed in the background");
  row->addWidget(title);
  for (const auto& info : timelineMetrics()) {
    auto* check = new QCheckBox(info.key);
    check->setObjectName(QString("metric_%1").arg(info.key));
    check->setToolTip(QString("%1 [%2]").arg(info.title, info.unit));
    connect(check, &QCheckBox::toggled, this, [this] {
      plot_->setMetrics(chosenMetrics());
      plot_->setVisible(!chosenMetrics().empty());
      emit metricsChanged();
    });
    row->addWidget(check);
    checks_.push_back(check);
  }
  progress_ = new QProgressBar;
  progress_->setRange(0, 1000);
  progress_->setMaximumWidth(220);
  progress_->setVisible(false);
  message_ = new QLabel;
  row->addWidget(progress_);
  row->addWidget(message_, 1);
  layout->addLayout(row);
  plot_ = new MetricsPlot;
  plot_->setVisible(false);
  connect(plot_, &MetricsPlot::seekRequested, this, &MetricsPanel::seekRequested);
  layout->addWidget(plot_, 1);
}

std::vector<TimelineMetric> MetricsPanel::chosenMetrics() const {
  std::vector<TimelineMetric> chosen;
  for (std::size_t i = 0; i < checks_.size(); ++i)
    if (checks_[i]->isChecked()) chosen.push_back(timelineMetrics()[i].metric);
  return chosen;
}

void MetricsPanel::setChosenMetrics(const std::vector<TimelineMetric>& metrics) {
  for (std::size_t i = 0; i < checks_.size(); ++i) {
    const QSignalBlocker block(checks_[i]);
    checks_[i]->setChecked(std::find(metrics.begin(), metrics.end(), timelineMetrics()[i].metric) != metrics.end());
  }
  plot_->setMetrics(chosenMetrics());
  plot_->setVisible(!metrics.empty());
}

void MetricsPanel::showProgress(double fraction, const QString& text) {
  progress_->setVisible(true);
  progress_->setValue(static_cast<int>(std::lround(1000 * std::clamp(fraction, 0.0, 1.0))));
  message_->setText(text);
}

void MetricsPanel::showMessage(const QString& text) {
  progress_->setVisible(false);
  message_->setText(text);
}

}  // namespace skinning::gui
