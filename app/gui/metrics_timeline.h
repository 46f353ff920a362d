#pragma once
// The metrics of every view over the animation: what the viewer's metrics panel
// plots (metrics_panel.h) and its CSV export writes. Qt-free, so it runs and is
// tested without a display (test_metrics_timeline.cpp).
//
// The window samples its pose source (the animation, a pose file, the stress
// test, with the hand-set rotations) at request.times and hands the poses and
// the views' methods to computeTimeline on a worker thread. computeTimeline
// makes sessions of its own from the Workbench (handles and weights are shared
// through its cache; each deformer is bound again, since a Session must not be
// deformed from two threads and the GUI thread deforms the window's), deforms
// every view at every sample and measures it with core's PoseMeter
// (skinning/pose_metrics.h), the same numbers `skinning evaluate` reports.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skinning/pose_metrics.h"
#include "skinning/workbench.h"

namespace skinning::gui {

// The metrics the panel plots, one plot each.
enum class TimelineMetric {
  Volume,
  RmsDistance,
  MaxDistance,
  TwistCollapse,
  SelfIntersections,
  AreaChange,
  EdgeDistortion
};

struct TimelineMetricInfo {
  TimelineMetric metric;
  const char* key;    // in experiment files and --metrics: volume, rms, max, twist, self-intersections, area, edges
  const char* title;  // for the plot and the CSV header
  const char* unit;   // "ratio", "% of the rest diagonal", "faces", ...
  double PoseMetrics::*field;  // where PoseMetrics holds it (timelineValue)
};
// Every metric, in the panel's order.
const std::vector<TimelineMetricInfo>& timelineMetrics();
const TimelineMetricInfo& timelineMetricInfo(TimelineMetric metric);
std::optional<TimelineMetric> parseTimelineMetric(const std::string& key);
// The metric's value in m (NaN where it does not apply):
//   Volume             volumeRatio (closed surfaces)
//   RmsDistance        rmsPercent; MaxDistance maxPercent (to the view's reference)
//   TwistCollapse      twistCollapse of the request's bone
//   SelfIntersections  selfIntersectingFaces (crossings the rest mesh does not have)
//   AreaChange         areaChangeP95 (p95 over the vertices of |one-ring area ratio - 1|)
//   EdgeDistortion     edgeDistortionMax (max over the vertices of max |l/l0 - 1|)
double timelineValue(const PoseMetrics& m, TimelineMetric metric);
// Whether the metric compares a view with a reference (the distances).
bool needsReference(TimelineMetric metric);

// n times evenly over [0, duration]: t_i = i * duration / (n - 1); n >= 2.
std::vector<double> sampleTimes(int n, double duration);

// One view of the request.
struct TimelineView {
  MethodSet setup;    // resolved (Workbench::resolve)
  std::string label;  // names the view's methods in the CSV header, e.g. "cylinder / harmonic / lbs"
  // What the view's distances are measured to: another view's deformation at the
  // same sample (referenceView >= 0, not the view itself), else a fixed mesh
  // (#V x 3, e.g. the ground truth), else nothing (no distance for this view).
  // This is where a reference per view plugs in: the window gives every view
  // the same one today (view 1, or the truth), one TimelineView at a time.
  int referenceView = -1;
  std::shared_ptr<const Eigen::MatrixXd> referenceMesh;
  std::string referenceName;  // "view 1", "truth (example eg1)"
};

struct TimelineRequest {
  std::shared_ptr<Workbench> workbench;  // the character and its cached handles and weights
  std::vector<TimelineView> views;
  std::vector<double> times;            // seconds, ascending, within [0, duration]
  std::vector<PoseParameters> poses;    // one per time (K bones)
  double duration = 1;                  // of the pose source, seconds (the plot's x range)
  int bone = 0;                         // twist collapse of this bone
  std::vector<TimelineMetric> metrics;  // what to compute (self-intersections are counted only when asked)
};

struct MetricsTimeline {
  std::vector<double> times;
  double duration = 1;
  std::vector<TimelineMetric> metrics;
  std::vector<TimelineView> views;               // the request's (labels, references)
  std::vector<std::vector<PoseMetrics>> values;  // [view][sample]; NaN fields where not computed
  std::vector<std::string> errors;               // per view: why it has no values (empty: none)
  bool closedSurface = false;                    // the volume ratio applies
  bool cancelled = false;
  std::string failure;  // set by a host whose computeTimeline threw (the request did not fit)
};

// Computes the request. progress(fraction in [0, 1]) is called after each bind
// and each sample; returning false cancels (the result is marked cancelled). A
// view whose set-up or deformer fails gets its error in errors[view] and NaN
// values; the others go on. Throws Error for a request of inconsistent shape.
MetricsTimeline computeTimeline(const TimelineRequest& request,
                                const std::function<bool(double fraction)>& progress = {});

// Whether a view has values for a metric (a distance needs a reference; none
// for a view that failed).
bool hasValues(const MetricsTimeline& timeline, int view, TimelineMetric metric);

// CSV: a header line, then one line per sample. Columns: "time [s]", then per
// view and metric (views outer) that has values, "view N (LABEL): TITLE [UNIT]"
// (distances name their reference: "RMS distance to view 1"). Numbers as the
// shortest text that reads back exactly; NaN as an empty field. Header fields
// are quoted.
std::string timelineCsv(const MetricsTimeline& timeline);

}  // namespace skinning::gui
