// The metrics over time (metrics_timeline.h) without a display: the CSV's
// numbers at every sample equal the metrics computed here, independently, by
// deforming a Session of our own at the same pose with core's metric functions;
// rest gives volume 1 and distance 0; the stress test on the cylinder shows
// LBS's candy wrapper (twist collapse < 0.5 near 180 degrees) and not DQS's.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "metrics_timeline.h"
#include "skinning/bone_posing.h"
#include "skinning/metrics.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/self_intersections.h"
#include "test_viewer_support.h"

using namespace skinning;
using namespace skinning::gui;

namespace {

const std::string kCylinder = SKINNING_SHARED_DATA_DIR "/cylinder";
constexpr int kBone = 1;  // the cylinder's second bone: the twisted one

std::shared_ptr<Workbench> cylinderBench() {
  static std::shared_ptr<Workbench> bench =
      Workbench::create(loadedPlugins().registry(),
                        std::make_shared<const Character>(loadCharacter(loadedPlugins().registry(), kCylinder)));
  return bench;
}

// Two views, LBS and DQS, with the cylinder handle selector and harmonic weights
// (as docs/viewer.md's twist pictures); view 2 is compared with view 1.
TimelineRequest lbsAndDqs(const std::vector<double>& times, const std::vector<PoseParameters>& poses, double D) {
  TimelineRequest r;
  r.workbench = cylinderBench();
  for (const char* deformer : {"lbs", "dqs"}) {
    TimelineView v;
    v.setup = r.workbench->resolve({{"cylinder", {}}, {"harmonic", {}}, {deformer, {}}});
    v.label = deformer;
    v.referenceView = 0;
    v.referenceName = "view 1";
    r.views.push_back(v);
  }
  r.times = times;
  r.poses = poses;
  r.duration = D;
  r.bone = kBone;
  for (const auto& info : timelineMetrics()) r.metrics.push_back(info.metric);
  return r;
}

// The stress test of the bone over D seconds, as the viewer plays it.
TimelineRequest stressRequest(int samples, double D) {
  const Character& c = cylinderBench()->character();
  const std::vector<double> times = sampleTimes(samples, D);
  std::vector<PoseParameters> poses;
  for (double t : times) poses.push_back(stressPose(c.skeleton, kBone, t / D));
  return lbsAndDqs(times, poses, D);
}

// The CSV as a header and rows of numbers (empty fields as NaN).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& text) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == text) return static_cast<int>(i);
    return -1;
  }
};

Csv parse(const std::string& text) {
  Csv csv;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  // Header fields are quoted and contain no quotes here.
  for (std::size_t i = 0; i < line.size();) {
    const std::size_t open = line.find('"', i), close = line.find('"', open + 1);
    if (open == std::string::npos) break;
    csv.header.push_back(line.substr(open + 1, close - open - 1));
    i = close + 1;
  }
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) row.push_back(field.empty() ? NAN : std::stod(field));
    if (!line.empty() && line.back() == ',') row.push_back(NAN);
    csv.rows.push_back(row);
  }
  return csv;
}

}  // namespace

TEST(MetricsTimeline, CsvNumbersEqualTheMetricsOfASessionDeformedAtTheSamePose) {
  const Character& c = cylinderBench()->character();
  const double D = 2.0;
  const TimelineRequest request = stressRequest(9, D);
  const MetricsTimeline timeline = computeTimeline(request);
  ASSERT_FALSE(timeline.cancelled);
  for (const auto& e : timeline.errors) ASSERT_TRUE(e.empty()) << e;
  const Csv csv = parse(timelineCsv(timeline));
  ASSERT_EQ(csv.rows.size(), 9u);

  // Sessions of our own (not the workbench's), the metrics by hand.
  std::vector<std::unique_ptr<Session>> own;
  for (const char* deformer : {"lbs", "dqs"}) {
    auto s = std::make_unique<Session>(loadedPlugins().registry(), c);
    s->selectHandles({"cylinder", {}});
    s->solveWeights({"harmonic", {}});
    s->bindDeformer({deformer, {}});
    own.push_back(std::move(s));
  }
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  const SelfIntersectionMeter crossings(c.mesh.V, c.mesh.F);
  const std::string lbs = "view 1 (lbs): ", dqs = "view 2 (dqs): ";
  const int time = csv.column("time [s]");
  const int volume1 = csv.column(lbs + "volume ratio to rest [ratio, 1 = rest]");
  const int volume2 = csv.column(dqs + "volume ratio to rest [ratio, 1 = rest]");
  const int rms2 = csv.column(dqs + "RMS distance to view 1 [% of the rest diagonal]");
  const int max2 = csv.column(dqs + "max distance to view 1 [% of the rest diagonal]");
  const int twist1 = csv.column(lbs + "twist collapse of the selected bone [ratio, 1 = none]");
  const int twist2 = csv.column(dqs + "twist collapse of the selected bone [ratio, 1 = none]");
  const int faces1 = csv.column(lbs + "self-intersecting faces [faces]");
  ASSERT_EQ(time, 0);
  for (int column : {volume1, volume2, rms2, max2, twist1, twist2, faces1}) ASSERT_GT(column, 0);
  EXPECT_EQ(csv.column(lbs + "RMS distance to view 1 [% of the rest diagonal]"), -1)
      << "view 1 is its own reference: no distance column";
  for (std::size_t s = 0; s < csv.rows.size(); ++s) {
    const std::vector<double>& row = csv.rows[s];
    const double t = D * static_cast<double>(s) / 8.0;
    EXPECT_NEAR(row[static_cast<std::size_t>(time)], t, 1e-15);
    const PoseParameters pose = stressPose(c.skeleton, kBone, t / D);
    Eigen::MatrixXd V1, V2;
    own[0]->deform(pose, V1);
    own[1]->deform(pose, V2);
    const SkeletonPose fk = forwardKinematics(c.skeleton, pose);
    const Eigen::Matrix3d linear = fk.affine[kBone].leftCols<3>();
    const Eigen::Vector3d head = c.skeleton.heads().row(kBone).transpose(),
                          tail = c.skeleton.tails().row(kBone).transpose();
    const Eigen::VectorXd d = (V2 - V1).rowwise().norm();
    auto at = [&](int column) { return row[static_cast<std::size_t>(column)]; };
    EXPECT_NEAR(at(volume1), volumeRatio(c.mesh.V, V1, c.mesh.F), 1e-12) << "t = " << t;
    EXPECT_NEAR(at(volume2), volumeRatio(c.mesh.V, V2, c.mesh.F), 1e-12) << "t = " << t;
    EXPECT_NEAR(at(rms2), 100 * std::sqrt(d.squaredNorm() / static_cast<double>(d.size())) / diagonal, 1e-12);
    EXPECT_NEAR(at(max2), 100 * d.maxCoeff() / diagonal, 1e-12);
    EXPECT_NEAR(at(twist1), twistCollapse(c.mesh.V, V1, head, tail, linear), 1e-12) << "t = " << t;
    EXPECT_NEAR(at(twist2), twistCollapse(c.mesh.V, V2, head, tail, linear), 1e-12) << "t = " << t;
    EXPECT_EQ(at(faces1), crossings(V1)) << "t = " << t;
  }
  // At t = 0 the stress test is at rest: nothing changed, the views agree.
  EXPECT_NEAR(csv.rows[0][static_cast<std::size_t>(volume1)], 1.0, 1e-12);
  EXPECT_NEAR(csv.rows[0][static_cast<std::size_t>(volume2)], 1.0, 1e-12);
  EXPECT_NEAR(csv.rows[0][static_cast<std::size_t>(rms2)], 0.0, 1e-12);
  EXPECT_NEAR(csv.rows[0][static_cast<std::size_t>(max2)], 0.0, 1e-12);
}

TEST(MetricsTimeline, TheStressTestCollapsesLbsNear180DegreesButNotDqs) {
  const double D = 4.0;
  TimelineRequest request = stressRequest(60, D);
  request.metrics = {TimelineMetric::TwistCollapse, TimelineMetric::Volume};
  const MetricsTimeline timeline = computeTimeline(request);
  ASSERT_EQ(timeline.values.size(), 2u);
  // The twist half: twist 0 -> 180 degrees over [0, D/2]; 180 degrees at D/2.
  double lbsNear180 = INFINITY, dqsLowest = INFINITY;
  for (std::size_t s = 0; s < timeline.times.size(); ++s) {
    const double t = timeline.times[s];
    if (t > D / 2 + 1e-12) break;
    if (t >= 0.45 * D) lbsNear180 = std::min(lbsNear180, timeline.values[0][s].twistCollapse);
    dqsLowest = std::min(dqsLowest, timeline.values[1][s].twistCollapse);
  }
  EXPECT_LT(lbsNear180, 0.5) << "LBS's candy wrapper";
  EXPECT_GT(dqsLowest, 0.99);
  EXPECT_NEAR(timeline.values[0][0].twistCollapse, 1.0, 1e-9) << "at rest";
  EXPECT_TRUE(std::isnan(timeline.values[0][0].selfIntersectingFaces)) << "not asked for: not counted";
}

TEST(MetricsTimeline, ProgressCancelsAndFailuresStayInTheirView) {
  TimelineRequest request = stressRequest(20, 2.0);
  request.metrics = {TimelineMetric::Volume};
  int calls = 0;
  const MetricsTimeline cancelled = computeTimeline(request, [&](double) { return ++calls < 4; });
  EXPECT_TRUE(cancelled.cancelled);
  EXPECT_EQ(calls, 4) << "stopped at the first false";
  // An unknown deformer fails its view only.
  request.views[1].setup.deformer = {"no-such-deformer", {}};
  const MetricsTimeline failed = computeTimeline(request);
  EXPECT_TRUE(failed.errors[0].empty());
  EXPECT_FALSE(failed.errors[1].empty());
  EXPECT_TRUE(hasValues(failed, 0, TimelineMetric::Volume));
  EXPECT_FALSE(hasValues(failed, 1, TimelineMetric::Volume));
  EXPECT_TRUE(std::isfinite(failed.values[0][5].volumeRatio));
  EXPECT_EQ(parse(timelineCsv(failed)).header.size(), 2u) << "time and view 1's volume";
  // Inconsistent requests are errors.
  request.poses.pop_back();
  EXPECT_THROW(computeTimeline(request), Error);
}

TEST(MetricsTimeline, SampleTimesAndMetricNames) {
  const std::vector<double> t = sampleTimes(5, 2.0);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_EQ(t[2], 1.0);
  EXPECT_EQ(t.back(), 2.0);
  EXPECT_THROW(sampleTimes(1, 2.0), Error);
  for (const auto& info : timelineMetrics()) EXPECT_EQ(parseTimelineMetric(info.key), info.metric);
  EXPECT_FALSE(parseTimelineMetric("volumes"));
}
