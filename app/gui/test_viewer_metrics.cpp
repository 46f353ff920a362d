// ViewerMetrics.*: the metrics panel of the real window (under Xvfb, part of
// test_viewer): the curves of every view, the time marker's pixel column
// against time / duration, seeking by a click, recomputation when the pose
// source, the methods or the hand-set pose change, and the chosen metrics in
// the experiment file. The numbers themselves are checked without a display in
// test_metrics_timeline.cpp.
#include <gtest/gtest.h>

#include <QApplication>
#include <QComboBox>
#include <QMouseEvent>
#include <cmath>
#include <fstream>

#include "experiment.h"
#include "main_window.h"
#include "metrics_panel.h"
#include "scratch_folder.h"
#include "skinning/error.h"
#include "test_viewer_support.h"

using namespace skinning;

namespace {

PluginManager& metricsPlugins() { return loadedPlugins(); }

// LBS and DQS on the default character, bone 1's stress test, two metrics.
gui::ViewerSettings stressSettings() {
  gui::ViewerSettings s;
  s.dataset = SKINNING_SOURCE_DATA_DIR "/default";
  s.views = {gui::ViewSpec{}, gui::ViewSpec{}};
  s.views[0].deformer = {"lbs", {}};
  s.views[1].deformer = {"dqs", {}};
  s.poseSource = "stress";
  s.bone = 1;
  s.metrics = {"volume", "twist"};
  return s;
}

bool near(const QColor& a, const QColor& b, int tolerance) {
  return std::abs(a.red() - b.red()) + std::abs(a.green() - b.green()) + std::abs(a.blue() - b.blue()) <= tolerance;
}

// The column of the plot's picture with the most pixels of the marker's color (-1: none).
int markerColumn(const QImage& image) {
  int best = -1, bestCount = 0;
  for (int x = 0; x < image.width(); ++x) {
    int count = 0;
    for (int y = 0; y < image.height(); ++y)
      if (image.pixelColor(x, y) == gui::kTimeMarkerColor) ++count;
    if (count > bestCount) best = x, bestCount = count;
  }
  return best;
}

}  // namespace

TEST(ViewerMetrics, ThePanelPlotsEveryViewAndTheMarkerFollowsTheTime) {
  gui::MainWindow window(metricsPlugins(), stressSettings());
  window.resize(1400, 950);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  ASSERT_TRUE(window.waitForMetrics()) << window.lastMetricsError().toStdString();
  const auto timeline = window.metricsTimeline();
  ASSERT_TRUE(timeline);
  EXPECT_EQ(timeline->times.size(), 60u) << "the stress test: 60 samples";
  EXPECT_DOUBLE_EQ(timeline->times.back(), window.duration());
  ASSERT_EQ(timeline->values.size(), 2u);
  // LBS's twist collapses, DQS's does not: the curves differ.
  double lbsLowest = 1, dqsLowest = 1;
  for (std::size_t s = 0; s < timeline->times.size() / 2; ++s) {
    lbsLowest = std::min(lbsLowest, timeline->values[0][s].twistCollapse);
    dqsLowest = std::min(dqsLowest, timeline->values[1][s].twistCollapse);
  }
  EXPECT_LT(lbsLowest, dqsLowest - 0.1);

  gui::MetricsPlot* plot = window.metricsPanel()->plot();
  ASSERT_TRUE(plot->isVisible());
  for (double fraction : {0.0, 0.25, 0.6, 1.0}) {
    const double t = fraction * window.duration();
    window.seek(t);
    QApplication::processEvents();
    const QImage image = plot->grab().toImage();
    const int expected = plot->plotLeft() + static_cast<int>(std::lround(t / window.duration() * plot->plotWidth()));
    EXPECT_NEAR(markerColumn(image), expected, 1) << "t = " << t;
    if (fraction == 0.25) {
      // One curve per view, in the view's color.
      int blue = 0, orange = 0;
      for (int y = 0; y < image.height(); ++y)
        for (int x = plot->plotLeft(); x < image.width(); ++x) {
          blue += near(image.pixelColor(x, y), gui::viewColor(0), 60);
          orange += near(image.pixelColor(x, y), gui::viewColor(1), 60);
        }
      EXPECT_GT(blue, 100);
      EXPECT_GT(orange, 100);
    }
  }
}

TEST(ViewerMetrics, ClickingThePlotSeeks) {
  gui::MainWindow window(metricsPlugins(), stressSettings());
  window.resize(1400, 950);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  ASSERT_TRUE(window.waitForMetrics());
  gui::MetricsPlot* plot = window.metricsPanel()->plot();
  const QPointF at(plot->plotLeft() + 0.7 * plot->plotWidth(), plot->height() / 2.0);
  QMouseEvent press(QEvent::MouseButtonPress, at, plot->mapToGlobal(at), Qt::LeftButton, Qt::LeftButton,
                    Qt::NoModifier);
  QApplication::sendEvent(plot, &press);
  QApplication::processEvents();
  EXPECT_NEAR(window.time(), 0.7 * window.duration(), window.duration() / plot->plotWidth());
  // The marker moved there too.
  const QImage image = plot->grab().toImage();
  EXPECT_NEAR(markerColumn(image), at.x(), 1.5);
}

TEST(ViewerMetrics, RecomputedWhenThePoseSourceTheMethodsOrTheHandSetPoseChange) {
  gui::MainWindow window(metricsPlugins(), stressSettings());
  window.resize(1400, 950);
  window.show();
  ASSERT_TRUE(window.waitUntilReady());
  ASSERT_TRUE(window.waitForMetrics());
  EXPECT_EQ(window.metricsTimeline()->times.size(), 60u);
  // The animation: every reference frame (the default character has 9).
  auto* pose = window.findChild<QComboBox*>("pose");
  ASSERT_TRUE(pose);
  pose->setCurrentIndex(pose->findData("animation"));
  ASSERT_TRUE(window.waitForMetrics());
  EXPECT_EQ(window.metricsTimeline()->times.size(), 9u);
  // The rest pose: constant, volume 1; then a hand-set twist of 150 degrees.
  pose->setCurrentIndex(pose->findData("rest"));
  ASSERT_TRUE(window.waitForMetrics());
  EXPECT_EQ(window.metricsTimeline()->times.size(), 2u);
  EXPECT_NEAR(window.metricsTimeline()->values[0][1].volumeRatio, 1.0, 1e-12);
  window.setBoneRotation(1, BoneRotation{150, 0, 0});
  ASSERT_TRUE(window.waitForMetrics());
  EXPECT_LT(window.metricsTimeline()->values[0][1].twistCollapse, 0.9) << "LBS pinches the twisted joint";
  EXPECT_GT(window.metricsTimeline()->values[1][1].twistCollapse, 0.97);
  // Another deformer in view 2.
  auto* deformer = window.findChild<QComboBox*>("view2DeformerCombo");
  ASSERT_TRUE(deformer);
  deformer->setCurrentText("rigid");
  ASSERT_TRUE(window.waitUntilReady());
  ASSERT_TRUE(window.waitForMetrics());
  EXPECT_NE(window.metricsTimeline()->views[1].label.find("rigid"), std::string::npos);
  // No metric chosen: nothing to compute.
  window.metricsPanel()->setChosenMetrics({});
  EXPECT_FALSE(window.waitForMetrics());
  EXPECT_FALSE(window.metricsPanel()->plot()->isVisible());
}

TEST(ViewerMetrics, TheChosenMetricsAreSavedInTheExperiment) {
  test::ScratchFolder folder("viewer_metrics");
  gui::ViewerSettings settings = stressSettings();
  settings.metrics = {"rms", "edges"};
  settings.metricsSamples = 12;
  gui::MainWindow window(metricsPlugins(), settings);
  const gui::ViewerSettings current = window.currentSettings();
  EXPECT_EQ(current.metrics, (QStringList{"rms", "edges"}));
  EXPECT_EQ(current.metricsSamples, 12);
  const std::string path = (folder.path() / "metrics.json").string();
  window.saveExperiment(QString::fromStdString(path));
  const gui::ViewerSettings read = gui::readExperiment(QString::fromStdString(path));
  EXPECT_EQ(read.metrics, (QStringList{"rms", "edges"}));
  EXPECT_EQ(read.metricsSamples, 12);
  const std::string bad = (folder.path() / "bad.json").string();
  std::ofstream(bad) << R"({"metrics": {"shown": ["volume", "nope"]}})";
  try {
    gui::readExperiment(QString::fromStdString(bad));
    ADD_FAILURE() << "an unknown metric is an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("\"metrics.shown\""), std::string::npos) << e.what();
  }
}
