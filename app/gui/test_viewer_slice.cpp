// The slice plane in the real window (under Xvfb), on the default character with
// LBS and DQS side by side and bone 1 twisted by 90 degrees: the inset is drawn where
// MeshView::insetRect says, in the last view, with each view's outline color and
// the dashed rest section; the plane and the outline change the 3-D picture of
// every view (view 1's outline in its own color); the captions carry the section
// readout; the experiment file keeps the slice; bad slice keys name the key.
#include <gtest/gtest.h>

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <filesystem>
#include <fstream>

#include "experiment.h"
#include "main_window.h"
#include "mesh_view.h"
#include "scratch_folder.h"
#include "section_inset.h"
#include "skinning/error.h"
#include "test_viewer_support.h"

using namespace skinning;
namespace fs = std::filesystem;

namespace {

// LBS | DQS on the default character at rest with bone 1 twisted by 90 degrees, sliced at its joint.
gui::ViewerSettings twistedJoint() {
  gui::ViewerSettings s;
  s.dataset = SKINNING_SOURCE_DATA_DIR "/default";
  s.views.front().deformer = MethodChoice{"lbs", {}};
  s.views.push_back(s.views.front());
  s.views.back().deformer = MethodChoice{"dqs", {}};
  s.poseSource = "rest";
  s.bone = 1;
  s.boneRotations.assign(4, BoneRotation{});
  s.boneRotations[1].twist = 90;
  s.slice.on = true;
  s.yaw = 50;  // the plane and the section's ring seen at an angle
  return s;
}

void showReady(gui::MainWindow& window) {
  window.resize(1300, 800);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
}

bool haveLbsAndDqs() {
  const Registry& r = plugins().registry();
  return r.deformers.find("lbs") && r.deformers.find("dqs");
}

// Pixels that differ (sum of channel differences > 30) between a and b inside `area`.
int changedPixels(const QImage& a, const QImage& b, const QRect& area) {
  int changed = 0;
  for (int y = area.top(); y <= area.bottom(); ++y)
    for (int x = area.left(); x <= area.right(); ++x) {
      const QColor p = a.pixelColor(x, y), q = b.pixelColor(x, y);
      if (std::abs(p.red() - q.red()) + std::abs(p.green() - q.green()) + std::abs(p.blue() - q.blue()) > 30) ++changed;
    }
  return changed;
}

}  // namespace

TEST(ViewerSlice, InsetOutlinesAndPlaneAreInThePicture) {
  if (!haveLbsAndDqs()) GTEST_SKIP() << "needs lbs and dqs";
  gui::MainWindow window(plugins(), twistedJoint());
  showReady(window);
  const QSize viewSize(600, 500);
  const QImage on = window.renderAt(0.0, QSize(1200, 500));
  ASSERT_EQ(on.size(), QSize(1200, 500));
  // The inset: in the last view (view 2, the right half), none in view 1.
  EXPECT_TRUE(window.view(0)->insetRect(viewSize).isEmpty());
  const QRect inset = window.view(1)->insetRect(viewSize).translated(600, 0);
  ASSERT_FALSE(inset.isEmpty());
  EXPECT_TRUE(QRect(600, 0, 600, 500).contains(inset));
  EXPECT_EQ(window.view(1)->inset().curves.size(), 3u) << "rest, view 1, view 2";
  // Each view's outline in its color inside the inset, and the dashed rest section.
  EXPECT_GT(pixelsNear(on, inset, gui::viewColor(0)), 40) << "view 1's outline (blue)";
  EXPECT_GT(pixelsNear(on, inset, gui::viewColor(1)), 40) << "view 2's outline (red)";
  EXPECT_GT(pixelsNear(on, inset, gui::kRestSectionColor, 20), 20) << "the rest section (dashed grey)";
  // The 3-D outlines: view 1's blue one in view 1 (and no red), view 2's red one outside the inset.
  const QRect left(0, 0, 600, 500);
  EXPECT_GT(pixelsNear(on, left, gui::viewColor(0)), 30);
  EXPECT_LT(pixelsNear(on, left, gui::viewColor(1)), 5);
  const QRect rightAboveInset(600, 0, 600, inset.top());
  EXPECT_GT(pixelsNear(on, rightAboveInset, gui::viewColor(1)) +
                pixelsNear(on, QRect(inset.right() + 1, inset.top(), 1200 - inset.right() - 1, inset.height()),
                           gui::viewColor(1)),
            30);
  // The captions carry the readout.
  for (int i = 0; i < 2; ++i)
    EXPECT_TRUE(
        window.view(i)->caption().contains(QRegularExpression("section [0-9.]+% of rest, twist collapse [0-9.]+")))
        << window.view(i)->caption().toStdString();

  // Off: no inset, no outline; the plane and the outline had changed view 1's scene.
  auto* check = window.findChild<QCheckBox*>("slice");
  ASSERT_NE(check, nullptr);
  check->setChecked(false);
  const QImage off = window.renderAt(0.0, QSize(1200, 500));
  EXPECT_TRUE(window.view(1)->insetRect(viewSize).isEmpty());
  EXPECT_LT(pixelsNear(off, left, gui::viewColor(0)), 5);
  EXPECT_GT(changedPixels(on, off, window.view(0)->sceneRect(viewSize)), 300);
  EXPECT_FALSE(window.view(0)->caption().contains("section"));
}

TEST(ViewerSlice, ExperimentFileKeepsTheSliceAndNamesBadKeys) {
  if (!haveLbsAndDqs()) GTEST_SKIP() << "needs lbs and dqs";
  gui::MainWindow window(plugins(), twistedJoint());
  showReady(window);
  window.findChild<QDoubleSpinBox*>("sliceAt")->setValue(0.25);
  window.findChild<QDoubleSpinBox*>("sliceTiltA")->setValue(20);
  window.findChild<QDoubleSpinBox*>("sliceTiltB")->setValue(-10);
  const skinning::test::ScratchFolder dir("viewer-slice");
  const fs::path file = dir / "experiment.json";
  window.saveExperiment(QString::fromStdString(file.string()));
  const gui::ViewerSettings loaded = gui::readExperiment(QString::fromStdString(file.string()));
  EXPECT_TRUE(loaded.slice.on);
  EXPECT_EQ(loaded.slice.at, 0.25);
  EXPECT_EQ(loaded.slice.tiltA, 20);
  EXPECT_EQ(loaded.slice.tiltB, -10);
  for (const auto& [text, key] :
       std::vector<std::pair<std::string, std::string>>{{R"({"slice": {"at": 2}})", "\"slice.at\""},
                                                        {R"({"slice": {"tilt": [100, 0]}})", "\"slice.tilt\""},
                                                        {R"({"slice": {"tilt": 5}})", "\"slice.tilt\""},
                                                        {R"({"slice": {"of": true}})", "\"slice.of\""}}) {
    std::ofstream(file) << text;
    try {
      gui::readExperiment(QString::fromStdString(file.string()));
      ADD_FAILURE() << "no error for " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}
