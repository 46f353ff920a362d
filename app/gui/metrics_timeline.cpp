#include "metrics_timeline.h"

#include <algorithm>
#include <cmath>

#include "skinning/error.h"
#include "skinning/io/number_parsing.h"

namespace skinning::gui {

const std::vector<TimelineMetricInfo>& timelineMetrics() {
  static const std::vector<TimelineMetricInfo> metrics = {
      {TimelineMetric::Volume, "volume", "volume ratio to rest", "ratio, 1 = rest", &PoseMetrics::volumeRatio},
      {TimelineMetric::RmsDistance, "rms", "RMS distance", "% of the rest diagonal", &PoseMetrics::rmsPercent},
      {TimelineMetric::MaxDistance, "max", "max distance", "% of the rest diagonal", &PoseMetrics::maxPercent},
      {TimelineMetric::TwistCollapse, "twist", "twist collapse of the selected bone", "ratio, 1 = none",
       &PoseMetrics::twistCollapse},
      {TimelineMetric::SelfIntersections, "self-intersections", "self-intersecting faces", "faces",
       &PoseMetrics::selfIntersectingFaces},
      {TimelineMetric::AreaChange, "area", "area change p95 |one-ring area ratio - 1|", "fraction",
       &PoseMetrics::areaChangeP95},
      {TimelineMetric::EdgeDistortion, "edges", "edge distortion max |l/l0 - 1|", "fraction",
       &PoseMetrics::edgeDistortionMax},
  };
  return metrics;
}

const TimelineMetricInfo& timelineMetricInfo(TimelineMetric metric) {
  for (const auto& info : timelineMetrics())
    if (info.metric == metric) return info;
  throw Error("timelineMetricInfo: unknown metric");
}

std::optional<TimelineMetric> parseTimelineMetric(const std::string& key) {
  for (const auto& info : timelineMetrics())
    if (key == info.key) return info.metric;
  return std::nullopt;
}

double timelineValue(const PoseMetrics& m, TimelineMetric metric) { return m.*timelineMetricInfo(metric).field; }

bool needsReference(TimelineMetric metric) {
  return metric == TimelineMetric::RmsDistance || metric == TimelineMetric::MaxDistance;
}

std::vector<double> sampleTimes(int n, double duration) {
  if (n < 2) throw Error("sampleTimes: at least 2 samples, got " + std::to_string(n));
  std::vector<double> times(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) times[static_cast<std::size_t>(i)] = duration * i / (n - 1);
  times.back() = duration;
  return times;
}

MetricsTimeline computeTimeline(const TimelineRequest& request, const std::function<bool(double)>& progress) {
  if (!request.workbench) throw Error("computeTimeline: no workbench");
  if (request.times.size() != request.poses.size())
    throw Error("computeTimeline: " + std::to_string(request.times.size()) + " times but " +
                std::to_string(request.poses.size()) + " poses");
  const Character& c = request.workbench->character();
  const int n = static_cast<int>(request.views.size());
  for (const TimelineView& v : request.views) {
    if (v.referenceView >= n)
      throw Error("computeTimeline: reference view " + std::to_string(v.referenceView + 1) + " does not exist (" +
                  std::to_string(n) + " views)");
    if (v.referenceMesh && v.referenceMesh->rows() != c.mesh.V.rows())
      throw Error("computeTimeline: the reference mesh " + v.referenceName + " has " +
                  std::to_string(v.referenceMesh->rows()) + " vertices, the character " +
                  std::to_string(c.mesh.V.rows()));
  }
  auto wants = [&](TimelineMetric m) {
    return std::find(request.metrics.begin(), request.metrics.end(), m) != request.metrics.end();
  };
  MetricsTimeline out;
  out.times = request.times;
  out.duration = request.duration;
  out.metrics = request.metrics;
  out.views = request.views;
  const std::size_t samples = request.times.size();
  out.values.assign(static_cast<std::size_t>(n), std::vector<PoseMetrics>(samples));
  out.errors.assign(static_cast<std::size_t>(n), std::string());
  const PoseMeter meter(c.mesh, wants(TimelineMetric::SelfIntersections));
  out.closedSurface = meter.closed();
  const double steps = static_cast<double>(n) + static_cast<double>(samples);
  auto proceed = [&](double done) {
    if (progress && !progress(std::clamp(done / steps, 0.0, 1.0))) out.cancelled = true;
    return !out.cancelled;
  };

  std::vector<std::unique_ptr<Session>> sessions(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    try {
      sessions[static_cast<std::size_t>(i)] =
          request.workbench->session(request.views[static_cast<std::size_t>(i)].setup);
    } catch (...) {
      out.errors[static_cast<std::size_t>(i)] = currentExceptionMessage();
    }
    if (!proceed(i + 1)) return out;
  }
  const bool twist = wants(TimelineMetric::TwistCollapse) && request.bone >= 0 && request.bone < c.skeleton.boneCount();
  std::vector<Eigen::MatrixXd> V(static_cast<std::size_t>(n));
  for (std::size_t s = 0; s < samples; ++s) {
    const SkeletonPose pose = forwardKinematics(c.skeleton, request.poses[s]);
    for (int i = 0; i < n; ++i) {
      Session* session = sessions[static_cast<std::size_t>(i)].get();
      Eigen::MatrixXd& Vi = V[static_cast<std::size_t>(i)];
      if (!session || !out.errors[static_cast<std::size_t>(i)].empty()) {
        Vi.resize(0, 3);
        continue;
      }
      try {
        session->deform(pose, Vi);
      } catch (...) {
        out.errors[static_cast<std::size_t>(i)] = currentExceptionMessage();
        Vi.resize(0, 3);
      }
    }
    for (int i = 0; i < n; ++i) {
      const Eigen::MatrixXd& Vi = V[static_cast<std::size_t>(i)];
      if (Vi.rows() != c.mesh.V.rows()) continue;
      const TimelineView& view = request.views[static_cast<std::size_t>(i)];
      const Eigen::MatrixXd* reference = nullptr;
      if (view.referenceView >= 0 && view.referenceView != i) {
        const Eigen::MatrixXd& R = V[static_cast<std::size_t>(view.referenceView)];
        if (R.rows() == Vi.rows()) reference = &R;
      } else if (view.referenceView < 0 && view.referenceMesh) {
        reference = view.referenceMesh.get();
      }
      PoseMetrics m = meter(Vi, reference);
      if (twist) m.twistCollapse = boneTwistCollapse(c.skeleton, c.mesh.V, Vi, pose, request.bone);
      out.values[static_cast<std::size_t>(i)][s] = m;
    }
    if (!proceed(static_cast<double>(n) + static_cast<double>(s + 1))) return out;
  }
  // A view that failed on some sample has no values at all (as the window's view stops deforming).
  for (int i = 0; i < n; ++i)
    if (!out.errors[static_cast<std::size_t>(i)].empty())
      out.values[static_cast<std::size_t>(i)].assign(samples, PoseMetrics{});
  return out;
}

bool hasValues(const MetricsTimeline& timeline, int view, TimelineMetric metric) {
  if (view < 0 || view >= static_cast<int>(timeline.views.size())) return false;
  if (!timeline.errors[static_cast<std::size_t>(view)].empty()) return false;
  if (std::find(timeline.metrics.begin(), timeline.metrics.end(), metric) == timeline.metrics.end()) return false;
  const TimelineView& v = timeline.views[static_cast<std::size_t>(view)];
  if (needsReference(metric))
    return (v.referenceView >= 0 && v.referenceView != view) || (v.referenceView < 0 && v.referenceMesh);
  if (metric == TimelineMetric::Volume) return timeline.closedSurface;
  return true;
}

namespace {

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

std::string number(double x) { return std::isfinite(x) ? io::exactText(x) : std::string(); }

}  // namespace

std::string timelineCsv(const MetricsTimeline& timeline) {
  struct Column {
    int view;
    TimelineMetric metric;
  };
  std::vector<Column> columns;
  std::string out = quoted("time [s]");
  for (int i = 0; i < static_cast<int>(timeline.views.size()); ++i)
    for (TimelineMetric metric : timeline.metrics) {
      if (!hasValues(timeline, i, metric)) continue;
      const TimelineMetricInfo& info = timelineMetricInfo(metric);
      const TimelineView& v = timeline.views[static_cast<std::size_t>(i)];
      std::string title = info.title;
      if (needsReference(metric)) title += " to " + v.referenceName;
      out += ',';
      out += quoted("view " + std::to_string(i + 1) + " (" + v.label + "): " + title + " [" + info.unit + "]");
      columns.push_back({i, metric});
    }
  out += "\n";
  for (std::size_t s = 0; s < timeline.times.size(); ++s) {
    out += number(timeline.times[s]);
    for (const Column& column : columns) {
      out += ',';
      out += number(timelineValue(timeline.values[static_cast<std::size_t>(column.view)][s], column.metric));
    }
    out += "\n";
  }
  return out;
}

}  // namespace skinning::gui
