// Drives the real viewer window on the default character under Xvfb: the
// pipeline sets up, frames render, side-by-side comparison shows two meshes, the
// parameter form follows the plugin's declaration, and bad input is reported.
// With the faulty test plugin (tests/support/faulty_plugin): no fault of a plugin
// crashes the window, each is reported once, and the window stays usable.
// ViewerCommandLine.* run the real skinning-viewer binary: option checking
// before the display is opened, headless errors, and checked, atomic writes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QLabel>
#include <QPainter>
#include <QPlainTextEdit>
#include <QSurfaceFormat>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "colors.h"
#include "experiment.h"
#include "main_window.h"
#include "mesh_view.h"
#include "parameter_form.h"
#include "scratch_folder.h"
#include "skinning/parallel.h"

extern char** environ;

using namespace skinning;
namespace fs = std::filesystem;
using skinning::test::ScratchFolder;  // readable by everyone, for unprivileged runs

namespace {

PluginManager& plugins() {
  static PluginManager manager;
  static bool loaded = false;
  if (!loaded) {
    manager.loadDefaultPaths();
    loaded = true;
  }
  return manager;
}

// Fraction of pixels that differ clearly from the background color.
double coverage(const QImage& image, int x0, int x1) {
  const QColor background = image.pixelColor(1, image.height() - 2);
  long covered = 0, total = 0;
  for (int y = 0; y < image.height(); y += 2)
    for (int x = x0; x < x1; x += 2, ++total) {
      const QColor c = image.pixelColor(x, y);
      if (std::abs(c.red() - background.red()) + std::abs(c.green() - background.green()) +
              std::abs(c.blue() - background.blue()) >
          40)
        ++covered;
    }
  return total ? static_cast<double>(covered) / total : 0.0;
}

gui::ViewerSettings defaults() {
  gui::ViewerSettings s;
  s.dataset = SKINNING_SOURCE_DATA_DIR "/default";
  s.views.front().deformer = MethodChoice{"rigid", {}};  // the example plugin: always built with the viewer
  return s;
}

}  // namespace

TEST(Viewer, RendersTheDefaultCharacter) {
  gui::MainWindow window(plugins(), defaults());
  window.resize(1000, 700);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  const QImage frame = window.renderAt(1.0, QSize(600, 400));
  ASSERT_FALSE(frame.isNull());
  EXPECT_EQ(frame.size(), QSize(600, 400));
  const double c = coverage(frame, 0, frame.width());
  EXPECT_GT(c, 0.03) << "the mesh should cover part of the view";
  EXPECT_LT(c, 0.9);
  // The animation moves the mesh: two times give different pictures.
  EXPECT_NE(window.renderAt(0.0), window.renderAt(window.duration() * 0.5));
}

// A glTF file opens like a folder, with its own weights, and its clips can be chosen.
TEST(Viewer, OpensAGltfFileAndChoosesItsClip) {
  const std::string file = SKINNING_SOURCE_DATA_DIR "/../../shared/data/gltf/RiggedSimple/RiggedSimple.gltf";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " not found";
  if (!plugins().registry().characterReaders.find("gltf")) GTEST_SKIP() << "the gltf plugin is not built";
  gui::ViewerSettings s = defaults();
  s.dataset = QString::fromStdString(file);
  s.views.front().solver = MethodChoice{"file", {}};
  s.views.front().deformer = MethodChoice{"lbs", {}};
  gui::MainWindow window(plugins(), s);
  window.resize(900, 600);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  auto* clip = window.findChild<QComboBox*>("clip");
  ASSERT_NE(clip, nullptr);
  ASSERT_EQ(clip->count(), 3);  // all, 0, 1
  EXPECT_TRUE(clip->isVisible());
  EXPECT_EQ(clip->currentData().toString(), "all");
  const QImage start = window.renderAt(0.0), middle = window.renderAt(1.0);
  EXPECT_GT(coverage(middle, 0, middle.width()), 0.01);
  EXPECT_NE(start, middle);
  clip->activated(2);  // clip 1 alone
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  EXPECT_EQ(window.findChild<QComboBox*>("clip")->currentData().toString(), "1");
}

TEST(Viewer, ComparesTwoDeformersSideBySide) {
  gui::ViewerSettings s = defaults();
  s.views.push_back(s.views.front());
  s.colorMode = "weights";
  gui::MainWindow window(plugins(), s);
  window.resize(1200, 600);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  const QImage both = window.renderAt(2.0);
  EXPECT_GT(coverage(both, 0, both.width() / 2), 0.02);
  EXPECT_GT(coverage(both, both.width() / 2, both.width()), 0.02);
}

TEST(Viewer, ReportsAnUnknownPluginInsteadOfCrashing) {
  gui::ViewerSettings s = defaults();
  s.views.front().deformer = MethodChoice{"no-such-deformer", {}};
  gui::MainWindow window(plugins(), s);
  window.show();
  EXPECT_FALSE(window.waitUntilReady());
  EXPECT_FALSE(window.lastError().isEmpty());
}

TEST(ParameterForm, BuildsOneFieldPerDeclaredParameterAndValidates) {
  gui::ParameterForm form;
  form.setSpecs({ParameterSpec::number("factor", 1.5, 1.0, 4.0, "help"),
                 ParameterSpec::integer("count", 3, 0, 8, "help"), ParameterSpec::flag("trim", true, "help"),
                 ParameterSpec::choice("mode", "a", {"a", "b"}, "help")});
  form.setValue("factor", "2.5");
  form.setValue("mode", "b");
  const auto values = form.assignments();
  ASSERT_EQ(values.size(), 4u);
  EXPECT_EQ(values[0], "factor=2.5");
  EXPECT_EQ(values[1], "count=3");
  EXPECT_EQ(values[2], "trim=true");
  EXPECT_EQ(values[3], "mode=b");
  EXPECT_THROW(form.setValue("factor", "9"), Error);  // out of range
  EXPECT_THROW(form.setValue("unknown", "1"), Error);
}

int occurrences(const QString& text, const QString& fragment) { return static_cast<int>(text.count(fragment)); }

template <class T>
T* widget(gui::MainWindow& window, const QString& name) {
  T* w = window.findChild<T*>(name);
  EXPECT_NE(w, nullptr) << "no widget named " << name.toStdString();
  return w;
}

// ---------------------------------------------------------------------------
// The comparison instrument: difference and quality maps, legends, posing,
// picking, time, experiment files.

namespace {

bool hasDeformers(std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (!plugins().registry().deformers.find(n)) return false;
  return true;
}

gui::ViewerSettings twoViews(const char* first, const char* second) {
  gui::ViewerSettings s = defaults();
  s.views.front().deformer = MethodChoice{first, {}};
  s.views.push_back(s.views.front());
  s.views.back().deformer = MethodChoice{second, {}};
  return s;
}

// Pixels whose color is within `tolerance` (sum of channel differences) of `color`.
int pixelsNear(const QImage& image, const QRect& area, const QColor& color, int tolerance = 30) {
  int count = 0;
  for (int y = std::max(0, area.top()); y <= std::min(image.height() - 1, area.bottom()); ++y)
    for (int x = std::max(0, area.left()); x <= std::min(image.width() - 1, area.right()); ++x) {
      const QColor c = image.pixelColor(x, y);
      if (std::abs(c.red() - color.red()) + std::abs(c.green() - color.green()) + std::abs(c.blue() - color.blue()) <=
          tolerance)
        ++count;
    }
  return count;
}

void show(gui::MainWindow& window) {
  window.resize(1300, 800);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
}

}  // namespace

// A view compared with itself is zero everywhere (every vertex the ramp's
// zero color); LBS against DQS at a 150 degree twist is not, and the readout
// gives the numbers.
TEST(ViewerComparison, DifferenceMapIsZeroAgainstItselfAndNotAgainstDqsAtATwist) {
  if (!hasDeformers({"lbs", "dqs"})) GTEST_SKIP() << "needs lbs and dqs";
  gui::ViewerSettings s = twoViews("lbs", "lbs");
  s.colorMode = "difference";
  s.poseSource = "rest";
  s.bone = 1;
  s.boneRotations.assign(4, BoneRotation{});
  s.boneRotations[1].twist = 150;
  {
    gui::MainWindow window(plugins(), s);
    show(window);
    window.renderAt(0.0);
    const gui::ViewColoring& same = window.coloring(1);
    EXPECT_EQ(same.max, 0.0);
    const Eigen::RowVector3d zero = gui::errorColor(0.0);
    for (Eigen::Index i = 0; i < same.colors.rows(); ++i) ASSERT_LT((same.colors.row(i) - zero).norm(), 1e-12) << i;
    EXPECT_TRUE(same.readout.contains("RMS 0 (0%)")) << same.readout.toStdString();
  }
  s.views.back().deformer = MethodChoice{"dqs", {}};
  gui::MainWindow window(plugins(), s);
  show(window);
  window.renderAt(0.0);
  const gui::ViewColoring& twisted = window.coloring(1);
  const double diagonal = boundingBoxDiagonal(Character::load(SKINNING_SOURCE_DATA_DIR "/default").mesh.V);
  EXPECT_GT(twisted.max, 0.01 * diagonal) << "DQS keeps the volume LBS loses at a 150 degree twist";
  EXPECT_GT(twisted.rms, 0.0);
  EXPECT_TRUE(twisted.readout.contains("of diagonal")) << twisted.readout.toStdString();
  EXPECT_EQ(window.view(1)->legend().hi, twisted.max) << "automatic range: 0 to the largest distance";
  // The same numbers with a fixed range: the legend keeps it, the colors saturate.
  s.fixedRange = true;
  s.rangeLo = 0;
  s.rangeHi = 0.5 * twisted.max;
  gui::MainWindow fixed(plugins(), s);
  show(fixed);
  fixed.renderAt(0.0);
  EXPECT_NEAR(fixed.view(1)->legend().hi, 0.5 * twisted.max, 1e-6) << "the range boxes keep 6 decimals";
  EXPECT_NEAR(fixed.coloring(1).max, twisted.max, 1e-12);
}

// Every color mode but shading has a legend, and it is drawn into the picture.
TEST(ViewerComparison, EveryColorModeHasALegendInTheScreenshot) {
  gui::ViewerSettings s = defaults();
  s.poseSource = "example";
  for (const QString& mode : gui::colorModeNames()) {
    SCOPED_TRACE(mode.toStdString());
    s.colorMode = mode;
    gui::MainWindow window(plugins(), s);
    show(window);
    const QImage with = window.renderAt(0.0, QSize(640, 400));
    EXPECT_EQ(with.size(), QSize(640, 400));
    const gui::Legend legend = window.view(0)->legend();
    if (mode == "shading") {
      EXPECT_TRUE(legend.empty());
      continue;
    }
    ASSERT_FALSE(legend.empty());
    EXPECT_FALSE(legend.title.isEmpty());
    window.view(0)->setLegend({});
    const QImage without = window.view(0)->render(QSize(640, 400));
    int changed = 0;
    for (int y = 0; y < 400; ++y)
      for (int x = 0; x < 640; ++x) changed += with.pixel(x, y) != without.pixel(x, y);
    EXPECT_GT(changed, 300) << "the legend is part of the image";
    if (!legend.colors.empty()) {
      // The bar's two ends are on the right-hand side of the picture.
      const QRect right(400, 0, 240, 400);
      EXPECT_GT(pixelsNear(with, right, legend.colors.front()), 10);
      EXPECT_GT(pixelsNear(with, right, legend.colors.back()), 10);
    }
  }
}

// The character's example poses are the ground truth: at example j, the
// reference-reproducing methods match it, and the map measures it.
TEST(ViewerComparison, GroundTruthAtAnExamplePose) {
  gui::ViewerSettings s = defaults();
  s.colorMode = "difference";
  s.reference = "truth";
  s.poseSource = "example";
  s.example = 2;
  gui::MainWindow window(plugins(), s);
  show(window);
  window.renderAt(0.0);
  EXPECT_TRUE(window.coloring(0).readout.contains("vs example eg2")) << window.coloring(0).readout.toStdString();
  EXPECT_GT(window.coloring(0).max, 0.0) << "rigid skinning does not reproduce the example";
}

TEST(ViewerComparison, QualityMapsReportAreaEdgesVolumeAndInfluences) {
  gui::ViewerSettings s = defaults();
  s.views.front().deformer = MethodChoice{hasDeformers({"lbs"}) ? "lbs" : "rigid", {}};
  s.poseSource = "example";
  for (const char* mode : {"area", "edges", "influences"}) {
    SCOPED_TRACE(mode);
    s.colorMode = mode;
    gui::MainWindow window(plugins(), s);
    show(window);
    window.renderAt(0.0);
    const gui::ViewColoring& c = window.coloring(0);
    EXPECT_FALSE(c.readout.isEmpty());
    if (std::string(mode) != "influences") {
      EXPECT_TRUE(c.readout.contains("volume ")) << c.readout.toStdString();
    }
    if (std::string(mode) == "area") {
      EXPECT_LT(window.view(0)->legend().lo, 0.0) << "signed, symmetric range";
    }
    if (std::string(mode) == "influences") {
      EXPECT_GE(window.view(0)->legend().hi, 2.0);
    }
  }
}

// Up to four views, each with its own methods, laid out 2 x 2; overlay draws
// view 2 in view 1.
TEST(ViewerComparison, FourViewsWithTheirOwnMethodsAndAnOverlay) {
  gui::ViewerSettings s = defaults();
  s.views.resize(4, s.views.front());
  s.views[1].handles = MethodChoice{"cylinder", {}};
  s.views[2].handles = MethodChoice{"geometric", {}};
  s.views[3].deformer = MethodChoice{hasDeformers({"dqs"}) ? "dqs" : "rigid", {}};
  s.colorMode = "handles";
  gui::MainWindow window(plugins(), s);
  show(window);
  EXPECT_EQ(window.viewCount(), 4);
  const QImage grid = window.renderAt(1.0, QSize(800, 600));
  EXPECT_EQ(grid.size(), QSize(800, 600));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(window.view(i)->caption().contains(QString("view %1").arg(i + 1)));
  EXPECT_TRUE(window.view(1)->caption().contains("cylinder handles"));
  EXPECT_NE(window.coloring(0).colors, window.coloring(1).colors) << "file vs cylinder handles";
  widget<QCheckBox>(window, "overlay")->setChecked(true);
  const QImage overlaid = window.renderAt(1.0, QSize(400, 300));
  EXPECT_EQ(overlaid.size(), QSize(400, 300));
  EXPECT_TRUE(window.view(0)->caption().contains("translucent"));
  EXPECT_FALSE(window.view(1)->isVisible());
}

// Changing only the deformer keeps the handles and weights (no new solve).
TEST(ViewerComparison, ADeformerChangeDoesNotSolveTheWeightsAgain) {
  if (!hasDeformers({"dqs"})) GTEST_SKIP();
  gui::MainWindow window(plugins(), defaults());
  show(window);
  auto* log = widget<QPlainTextEdit>(window, "log");
  const int solved = occurrences(log->toPlainText(), "weights harmonic:");
  widget<QComboBox>(window, "deformerCombo")->setCurrentText("dqs");
  ASSERT_TRUE(window.waitUntilReady());
  EXPECT_EQ(occurrences(log->toPlainText(), "weights harmonic:"), solved);
  EXPECT_EQ(occurrences(log->toPlainText(), "weights harmonic reused"), 1);
}

// The threads box sets the process-wide thread count; the picture does not change.
TEST(ViewerComparison, TheThreadsBoxChangesTheThreadCountAndNothingElse) {
  gui::MainWindow window(plugins(), defaults());
  show(window);
  auto* threads = widget<QSpinBox>(window, "threads");
  EXPECT_EQ(threads->value(), 0);  // all cores unless --threads said otherwise
  const QImage all = window.renderAt(1.0);
  threads->setValue(1);
  EXPECT_EQ(threadCount(), 1);
  EXPECT_NE(widget<QPlainTextEdit>(window, "log")->toPlainText().indexOf("threads: 1"), -1);
  const QImage one = window.renderAt(1.0);
  EXPECT_TRUE(one == all);
  threads->setValue(0);
  EXPECT_EQ(threadCount(), hardwareThreads());
}

// Posing the selected bone by its sliders changes the mesh; reset restores it.
// A click on a bone selects it; Ctrl+click on the mesh inspects a vertex.
TEST(ViewerComparison, PosePickAndInspect) {
  gui::ViewerSettings s = defaults();
  s.poseSource = "rest";
  gui::MainWindow window(plugins(), s);
  show(window);
  window.selectBone(2);
  EXPECT_EQ(widget<QSpinBox>(window, "bone")->value(), 2);
  const QImage rest = window.renderAt(0.0, QSize(500, 400));
  widget<QSlider>(window, "bend")->setValue(60);
  const QImage bent = window.renderAt(0.0, QSize(500, 400));
  EXPECT_NE(rest, bent);
  window.setBoneRotation(2, {});
  EXPECT_EQ(window.renderAt(0.0, QSize(500, 400)), rest);

  const Character c = Character::load(SKINNING_SOURCE_DATA_DIR "/default");
  gui::MeshView* view = window.view(0);
  for (int bone : {0, 3}) {
    const Eigen::Vector3d middle = 0.5 * (c.skeleton.heads().row(bone) + c.skeleton.tails().row(bone)).transpose();
    const QVector3D p = view->project(middle);
    EXPECT_EQ(window.pickBone(0, QPoint(int(p.x()), int(p.y()))), bone);
    EXPECT_EQ(window.selectedBone(), bone);
  }
  EXPECT_EQ(window.pickBone(0, QPoint(2, 2)), -1) << "nothing near the corner";
  // The vertex nearest the camera among those under the cursor.
  const QVector3D p = view->project(c.mesh.V.row(100).transpose());
  const int picked = window.pickVertex(0, QPoint(int(p.x()), int(p.y())));
  ASSERT_GE(picked, 0);
  EXPECT_LE(std::hypot(view->project(c.mesh.V.row(picked).transpose()).x() - p.x(),
                       view->project(c.mesh.V.row(picked).transpose()).y() - p.y()),
            8.5);
  EXPECT_TRUE(window.inspectorText().contains(QString("vertex %1").arg(picked)));
  EXPECT_TRUE(window.inspectorText().contains("weights")) << window.inspectorText().toStdString();
}

// The stress animation twists the selected bone to 180 degrees at mid-time and
// bends it to 150 at the end.
TEST(ViewerComparison, StressAnimationTwistsThenBends) {
  gui::ViewerSettings s = defaults();
  s.poseSource = "stress";
  s.bone = 1;
  gui::MainWindow window(plugins(), s);
  show(window);
  const double D = window.duration();
  const QImage start = window.renderAt(0.0, QSize(400, 300));
  {
    gui::ViewerSettings rest = s;
    rest.poseSource = "rest";
    gui::MainWindow atRest(plugins(), rest);
    show(atRest);
    const QImage restImage = atRest.renderAt(0.0, QSize(400, 300));
    EXPECT_EQ(restImage, start) << "the stress test starts at the rest pose";
  }
  EXPECT_NE(window.renderAt(0.5 * D, QSize(400, 300)), start);
  EXPECT_NE(window.renderAt(D, QSize(400, 300)), window.renderAt(0.5 * D, QSize(400, 300)));
}

// Playback follows the wall clock (time = elapsed x speed), and the slider
// and the time label follow the time, also after the duration changes.
TEST(ViewerComparison, PlaybackOnARealClockAndTheSliderInSync) {
  gui::MainWindow window(plugins(), defaults());
  show(window);
  const double D = window.duration();
  window.renderAt(0.0);
  window.advance(0.25);
  window.advance(0.25);
  EXPECT_NEAR(window.time(), 0.5, 1e-12);
  auto* slider = widget<QSlider>(window, "timeSlider");
  auto* label = widget<QLabel>(window, "timeLabel");
  EXPECT_EQ(slider->value(), std::lround(1000 * 0.5 / D));
  EXPECT_TRUE(label->text().startsWith("t = 0.500")) << label->text().toStdString();
  widget<QDoubleSpinBox>(window, "duration")->setValue(2 * D);
  EXPECT_NEAR(window.time(), 0.5, 1e-12);
  EXPECT_EQ(slider->value(), std::lround(1000 * 0.5 / (2 * D)));
  window.advance(4 * D);  // loops
  EXPECT_GE(window.time(), 0.0);
  EXPECT_LE(window.time(), 2 * D);
  // Real clock: playing for ~0.3 s of wall time advances ~0.3 s of animation.
  widget<QPushButton>(window, "play")->setChecked(true);
  const double before = window.time();
  QElapsedTimer wall;
  wall.start();
  while (wall.elapsed() < 300) QApplication::processEvents(QEventLoop::AllEvents, 10);
  widget<QPushButton>(window, "play")->setChecked(false);
  double advanced = window.time() - before;
  if (advanced < 0) advanced += 2 * D;
  EXPECT_NEAR(advanced, wall.elapsed() / 1000.0, 0.12);
}

// An experiment file reproduces the state and the picture.
TEST(ViewerComparison, ExperimentFilesRoundTripTheWholeState) {
  gui::ViewerSettings s = twoViews("rigid", hasDeformers({"dqs"}) ? "dqs" : "rigid");
  s.colorMode = "difference";
  s.bone = 2;
  s.boneRotations.assign(4, BoneRotation{});
  s.boneRotations[2] = BoneRotation{45, 20, 0};
  s.time = 0.7;
  s.render.wireframe = true;
  gui::MainWindow window(plugins(), s);
  show(window);
  window.findChild<gui::MeshView*>("viewA")->update();
  const QImage original = window.renderAt(0.7, QSize(600, 300));
  const ScratchFolder dir("viewer");
  const fs::path file = dir / "experiment.json";
  window.saveExperiment(QString::fromStdString(file.string()));
  const gui::ViewerSettings loaded = gui::readExperiment(QString::fromStdString(file.string()));
  EXPECT_EQ(loaded.views.size(), 2u);
  EXPECT_EQ(loaded.views[1].deformer.name, s.views[1].deformer.name);
  EXPECT_EQ(loaded.colorMode, "difference");
  EXPECT_EQ(loaded.bone, 2);
  ASSERT_GE(loaded.boneRotations.size(), 3u);
  EXPECT_EQ(loaded.boneRotations[2].twist, 45);
  EXPECT_EQ(loaded.boneRotations[2].bend, 20);
  EXPECT_TRUE(loaded.render.wireframe);
  ASSERT_TRUE(loaded.camera.has_value());
  gui::MainWindow again(plugins(), loaded);
  show(again);
  const QImage reproduced = again.renderAt(0.7, QSize(600, 300));
  EXPECT_EQ(reproduced, original);
  // Bad files name the file and the key.
  std::ofstream(file) << R"({"version": 1, "color": {"mode": 3}})";
  try {
    gui::readExperiment(QString::fromStdString(file.string()));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("color.mode"), std::string::npos) << e.what();
  }
  std::ofstream(file) << "{not json";
  EXPECT_THROW(gui::readExperiment(QString::fromStdString(file.string())), Error);
}

// ---------------------------------------------------------------------------
// Plugin faults, in the window.

// Saves the whole window (controls, views, log) when SKINNING_VIEWER_TEST_SNAPSHOTS
// names a folder, to look at the error states.
void snapshot(gui::MainWindow& window, const QString& name) {
  const char* dir = std::getenv("SKINNING_VIEWER_TEST_SNAPSHOTS");
  if (!dir) return;
  // QWidget::grab() leaves out what the views paint over OpenGL (the captions):
  // draw their framebuffers over it.
  QImage image = window.grab().toImage();
  QPainter painter(&image);
  for (auto* view : window.findChildren<gui::MeshView*>())
    if (view->isVisible()) painter.drawImage(view->mapTo(&window, QPoint(0, 0)), view->grabFramebuffer());
  painter.end();
  image.save(QString::fromLocal8Bit(dir) + "/" + name + ".png");
}

// Switches `kind` (handles | solver | deformer) to the faulty plugin with each
// fault that throws: the window reports it, still draws (the rest mesh with the
// error), and the good method sets up again.
void expectEveryThrownFaultIsReportedAndRecovered(const QString& kind, const QString& good,
                                                  const std::vector<std::string>& extra = {}) {
  gui::MainWindow window(plugins(), defaults());
  window.resize(1000, 700);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  auto* combo = widget<QComboBox>(window, kind + "Combo");
  auto* form = widget<gui::ParameterForm>(window, kind + "Form");
  auto* status = widget<QLabel>(window, "status");
  auto* log = widget<QPlainTextEdit>(window, "log");
  ASSERT_TRUE(combo && form && status && log);
  ASSERT_GE(combo->findText("faulty"), 0) << "the faulty plugin is not loaded (SKINNING_PLUGIN_PATH)";
  for (const char* fault : {"error", "custom", "int", "bad_alloc"}) {
    SCOPED_TRACE(std::string(kind.toStdString()) + " fault=" + fault);
    combo->setCurrentText("faulty");
    form->setValue("fault", fault);
    for (const auto& assignment : extra)
      form->setValue(assignment.substr(0, assignment.find('=')), assignment.substr(assignment.find('=') + 1));
    EXPECT_FALSE(window.waitUntilReady());
    EXPECT_TRUE(window.lastError().contains("faulty")) << window.lastError().toStdString();
    EXPECT_TRUE(status->text().contains("faulty")) << status->text().toStdString();
    EXPECT_TRUE(log->toPlainText().contains("error: " + window.lastError()));
    const QImage image = window.renderAt(0.5);
    EXPECT_GT(coverage(image, 0, image.width()), 0.02) << "the rest mesh is shown";
    EXPECT_TRUE(widget<gui::MeshView>(window, "viewA")->caption().contains("faulty"));
    if (std::string(fault) == "int") snapshot(window, "setup_error_" + kind);

    combo->setCurrentText(good);
    ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
    EXPECT_TRUE(window.lastError().isEmpty());
    EXPECT_EQ(status->text(), "ready");
    EXPECT_NE(window.renderAt(0.0), window.renderAt(window.duration() * 0.5)) << "animates again";
  }
}

TEST(ViewerFaults, HandleSelectorFaultsAreReportedAndTheWindowStaysUsable) {
  expectEveryThrownFaultIsReportedAndRecovered("handles", "file");
}

TEST(ViewerFaults, WeightSolverFaultsAreReportedAndTheWindowStaysUsable) {
  expectEveryThrownFaultIsReportedAndRecovered("solver", "harmonic");
}

TEST(ViewerFaults, DeformerBindFaultsAreReportedAndTheWindowStaysUsable) {
  expectEveryThrownFaultIsReportedAndRecovered("deformer", "rigid", {"stage=bind"});
}

// A deformer that binds but fails on every frame: reported once, its view shows
// the rest pose with the error, the other view keeps playing, and choosing
// another deformer brings the view back.
TEST(ViewerFaults, DeformerFailingOnFramesIsReportedOnceAndTheOtherViewKeepsPlaying) {
  for (const std::string fault : {"nan", "wrong-size", "error", "int"}) {
    SCOPED_TRACE("fault=" + fault);
    gui::ViewerSettings s = defaults();
    s.views.front().deformer = MethodChoice{"faulty", {"fault=" + fault, "stage=deform"}};
    s.views.push_back(s.views.front());
    s.views.back().deformer = MethodChoice{"rigid", {}};
    gui::MainWindow window(plugins(), s);
    window.resize(1200, 600);
    window.show();
    // Binding works; the first frame, drawn as soon as the set-up is done, fails.
    EXPECT_FALSE(window.waitUntilReady());
    auto* viewA = widget<gui::MeshView>(window, "viewA");
    auto* viewB = widget<gui::MeshView>(window, "viewB");
    auto* log = widget<QPlainTextEdit>(window, "log");
    auto* status = widget<QLabel>(window, "status");
    ASSERT_TRUE(viewA && viewB && log && status);
    std::vector<QImage> left, right;
    for (int i = 0; i < 6; ++i) {
      window.renderAt(window.duration() * i / 5.0);
      left.push_back(viewA->grabFramebuffer());
      right.push_back(viewB->grabFramebuffer());
    }
    EXPECT_TRUE(window.lastError().contains("faulty")) << window.lastError().toStdString();
    EXPECT_EQ(occurrences(log->toPlainText(), "error: "), 1) << log->toPlainText().toStdString();
    EXPECT_EQ(occurrences(log->toPlainText(), window.lastError()), 1);
    EXPECT_TRUE(status->text().contains(window.lastError()));
    EXPECT_TRUE(viewA->caption().contains("deformation failed"))
        << "a frame error, not a set-up error: " << viewA->caption().toStdString();
    EXPECT_TRUE(viewA->caption().contains(window.lastError()));
    EXPECT_GT(coverage(left[3], 0, left[3].width()), 0.02) << "the failing view shows the rest mesh";
    EXPECT_EQ(left[1], left[4]) << "the failing view is not deformed any more";
    EXPECT_NE(right[0], right[3]) << "the other view keeps playing";
    if (fault == "nan") snapshot(window, "deform_error_nan");

    widget<QComboBox>(window, "deformerCombo")->setCurrentText("rigid");
    ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
    window.renderAt(0.0);
    const QImage a0 = viewA->grabFramebuffer();
    window.renderAt(window.duration() * 0.5);
    EXPECT_NE(a0, viewA->grabFramebuffer()) << "rebuilt: the view deforms again";
    EXPECT_TRUE(window.lastError().isEmpty()) << window.lastError().toStdString();
    EXPECT_FALSE(viewA->caption().contains("failed"));
  }
}

// ---------------------------------------------------------------------------
// The skinning-viewer binary.

struct RunResult {
  int exitCode = -1;   // the exit status, or 128 + signal
  std::string output;  // stdout and stderr
};

struct RunOptions {
  bool withoutDisplay = false;   // DISPLAY, WAYLAND_DISPLAY and QT_QPA_PLATFORM removed
  long long fileSizeLimit = -1;  // RLIMIT_FSIZE in bytes (ulimit -f)
  bool unprivileged = false;     // run as nobody if we are root (so permissions apply)
};

RunResult runViewer(const std::vector<std::string>& arguments, const RunOptions& options = {}) {
  std::vector<std::string> args = {SKINNING_VIEWER_BINARY};
  args.insert(args.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> environment;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    const std::string name = entry.substr(0, entry.find('='));
    if (options.withoutDisplay && (name == "DISPLAY" || name == "WAYLAND_DISPLAY" || name == "QT_QPA_PLATFORM"))
      continue;
    environment.push_back(entry);
  }
  std::vector<char*> envp;
  for (auto& e : environment) envp.push_back(e.data());
  envp.push_back(nullptr);

  int out[2];
  if (pipe(out) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec (the test has Qt threads).
    dup2(out[1], 1);
    dup2(out[1], 2);
    close(out[0]);
    close(out[1]);
    if (options.fileSizeLimit >= 0) {
      const rlimit limit{static_cast<rlim_t>(options.fileSizeLimit), static_cast<rlim_t>(options.fileSizeLimit)};
      setrlimit(RLIMIT_FSIZE, &limit);
    }
    if (options.unprivileged && geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(126);
    alarm(60);  // a hang fails the test instead of blocking it
    execve(argv[0], argv.data(), envp.data());
    _exit(127);
  }
  close(out[1]);
  RunResult result;
  char buffer[4096];
  for (ssize_t n; (n = read(out[0], buffer, sizeof buffer)) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    result.output.append(buffer, static_cast<std::size_t>(n));
  }
  close(out[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

std::string describe(const std::vector<std::string>& arguments, const RunResult& r) {
  std::string line = "skinning-viewer";
  for (const auto& a : arguments) line += " " + a;
  return line + "\nexit " + std::to_string(r.exitCode) + ", output:\n" + r.output;
}

// Names of the files in a folder (to find left-over temporaries).
std::vector<std::string> fileNames(const ScratchFolder& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir.path())) names.push_back(entry.path().filename().string());
  return names;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

const std::string kDefault = SKINNING_SOURCE_DATA_DIR "/default";
// Methods that set up in no time (the faulty plugin's working variants), for runs
// that test writing rather than the methods.
const std::vector<std::string> kFast = {"--handles",  "faulty", "--handles-param", "fault=none",
                                        "--solver",   "faulty", "--solver-param",  "fault=none",
                                        "--deformer", "rigid",  "--size",          "640x400"};

// The frame delays (centiseconds) of a GIF file's bytes, read block by block
// (header, color tables, extensions, images) as the GIF89a specification lays
// them out; an empty list for what is not a GIF.
std::vector<int> gifFrameDelays(const std::string& bytes) {
  std::vector<int> delays;
  auto at = [&](std::size_t i) { return i < bytes.size() ? static_cast<unsigned char>(bytes[i]) : 0u; };
  if (bytes.compare(0, 3, "GIF") != 0 || bytes.size() < 13) return delays;
  std::size_t i = 13;
  if (at(10) & 0x80) i += 3u << ((at(10) & 7) + 1);  // global color table
  auto skipSubBlocks = [&] {
    while (i < bytes.size() && at(i) != 0) i += at(i) + 1;
    ++i;
  };
  while (i < bytes.size()) {
    const unsigned block = at(i++);
    if (block == 0x3b) break;  // trailer
    if (block == 0x21) {       // extension: label, sub-blocks
      const unsigned label = at(i++);
      if (label == 0xf9 && at(i) == 4) delays.push_back(static_cast<int>(at(i + 2) | (at(i + 3) << 8)));
      skipSubBlocks();
    } else if (block == 0x2c) {  // image: descriptor, local colors, LZW size, data
      const unsigned packed = at(i + 8);
      i += 9;
      if (packed & 0x80) i += 3u << ((packed & 7) + 1);
      ++i;
      skipSubBlocks();
    } else {
      return {};
    }
  }
  return delays;
}

std::vector<std::string> fast(std::vector<std::string> extra) {
  std::vector<std::string> args = {kDefault};
  args.insert(args.end(), kFast.begin(), kFast.end());
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST(ViewerCommandLine, HelpNeedsNoDisplay) {
  for (const char* help : {"--help", "-h"}) {
    const std::vector<std::string> args = {help};
    const RunResult r = runViewer(args, {.withoutDisplay = true});
    EXPECT_EQ(r.exitCode, 0) << describe(args, r);
    EXPECT_NE(r.output.find("usage: skinning-viewer"), std::string::npos) << describe(args, r);
  }
}

TEST(ViewerCommandLine, RejectsBadOptionsNamingTheOptionAndTheRange) {
  const ScratchFolder dir("viewer");
  const std::string gif = (dir / "skinning-viewer-never-written.gif").string();
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> expected;  // fragments of the message
  };
  const std::vector<Case> cases = {
      {{"--size", "30000x30000"}, {"--size 30000x30000", "[64, 8192]"}},
      {{"--size", "64x99999999999999999999"}, {"--size", "[64, 8192]"}},
      {{"--size", "axb"}, {"--size 'axb'", "WIDTHxHEIGHT"}},
      {{"--size", "800"}, {"--size '800'", "WIDTHxHEIGHT"}},
      {{"--size", "800x"}, {"--size '800x'", "WIDTHxHEIGHT"}},
      {{"--size", "-800x600"}, {"--size '-800x600'"}},
      {{"--size", "800x600x2"}, {"--size '800x600x2'"}},
      {{"--size", "8e2x600"}, {"--size '8e2x600'"}},
      {{"--bone", "99"}, {"--bone", "99", "[0, "}},
      {{"--bone", "-1"}, {"--bone", "[0, "}},
      {{"--bone", "2.5"}, {"--bone"}},
      {{"--color", "bogus"}, {"--color 'bogus'", "shading|handles|handle|weights|bones"}},
      {{"--duration", "-1"}, {"--duration -1", "[0.1, 600]"}},
      {{"--duration", "0"}, {"--duration 0", "[0.1, 600]"}},
      {{"--duration", "inf"}, {"--duration"}},
      {{"--duration", "nan"}, {"--duration"}},
      {{"--time", "-0.5"}, {"--time -0.5", "[0, "}},
      {{"--duration", "2", "--time", "2.5"}, {"--time 2.5", "[0, 2]"}},
      {{"--time", "1e9"}, {"--time", "[0, "}},
      {{"--pitch", "120"}, {"--pitch 120", "[-89, 89]"}},
      {{"--frames", "1", "--record", gif}, {"--frames", "[2, "}},
      {{"--no-such-option"}, {"unknown option --no-such-option"}},
      {{"--size"}, {"--size needs a value"}},
      {{kDefault, kDefault}, {"at most one"}},
      {{"/no/such/character"}, {"/no/such/character"}},
  };
  for (const Case& c : cases) {
    // Without a display: every option is checked before it is needed.
    const RunResult r = runViewer(c.args, {.withoutDisplay = true});
    EXPECT_EQ(r.exitCode, 1) << describe(c.args, r);
    EXPECT_NE(r.output.find("skinning-viewer: error: "), std::string::npos) << describe(c.args, r);
    for (const auto& fragment : c.expected)
      EXPECT_NE(r.output.find(fragment), std::string::npos) << "'" << fragment << "' missing: " << describe(c.args, r);
    EXPECT_EQ(r.output.find("stoi"), std::string::npos) << describe(c.args, r);
  }
  EXPECT_FALSE(fs::exists(gif));
}

TEST(ViewerCommandLine, ScreenshotIntoAMissingFolderFailsBeforeRendering) {
  const ScratchFolder dir("viewer");
  const std::string target = (dir / "missing/shot.png").string();
  const std::vector<std::string> args = {kDefault, "--screenshot", target};
  // No display: the path is refused before the window (and any rendering) exists.
  const RunResult r = runViewer(args, {.withoutDisplay = true});
  EXPECT_EQ(r.exitCode, 1) << describe(args, r);
  EXPECT_NE(r.output.find(target), std::string::npos) << describe(args, r);
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << describe(args, r);
  EXPECT_TRUE(fileNames(dir).empty());
}

TEST(ViewerCommandLine, ScreenshotIntoAReadOnlyFolderFailsBeforeRendering) {
  const ScratchFolder dir("viewer");
  const fs::path readOnly = dir / "read-only";
  fs::create_directory(readOnly);
  fs::permissions(readOnly, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  // The unprivileged user must be able to run the viewer at all: a checkout in a
  // private folder (mktemp -d makes 0700) is out of its reach.
  const RunResult probe = runViewer({"--help"}, {.withoutDisplay = true, .unprivileged = true});
  if (probe.exitCode == 127 || probe.exitCode == 126)
    GTEST_SKIP() << "the unprivileged user cannot run " << SKINNING_VIEWER_BINARY
                 << " (its folder is not readable by others)";
  for (const char* option : {"--screenshot", "--record"}) {
    const std::string target = (readOnly / (std::string(option) == "--record" ? "a.gif" : "a.png")).string();
    const std::vector<std::string> args = {kDefault, option, target};
    const RunResult r = runViewer(args, {.withoutDisplay = true, .unprivileged = true});
    EXPECT_EQ(r.exitCode, 1) << describe(args, r);
    EXPECT_NE(r.output.find("cannot write in folder " + readOnly.string()), std::string::npos) << describe(args, r);
    EXPECT_TRUE(fs::is_empty(readOnly));
  }
}

TEST(ViewerCommandLine, WritesCompleteScreenshotsAndRecordings) {
  const ScratchFolder dir("viewer");
  const std::vector<std::string> shot = fast({"--time", "1", "--screenshot", (dir / "shot.png").string()});
  RunResult r = runViewer(shot);
  ASSERT_EQ(r.exitCode, 0) << describe(shot, r);
  const std::string png = readFile(dir / "shot.png");
  EXPECT_EQ(png.substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_NE(png.find("IEND"), std::string::npos);
  QImage image;
  EXPECT_TRUE(image.loadFromData(reinterpret_cast<const uchar*>(png.data()), static_cast<int>(png.size()), "PNG"));
  EXPECT_GT(coverage(image, 0, image.width()), 0.02);

  // 7 frames over 1.5 s: 150 cs do not divide by 7, the delays still add up to 1.5 s.
  const std::vector<std::string> record =
      fast({"--frames", "7", "--duration", "1.5", "--record", (dir / "anim.gif").string()});
  r = runViewer(record);
  ASSERT_EQ(r.exitCode, 0) << describe(record, r);
  const std::string gif = readFile(dir / "anim.gif");
  EXPECT_EQ(gif.substr(0, 6), "GIF89a");
  EXPECT_EQ(gif.back(), '\x3b') << "the GIF trailer ends the file";
  const std::vector<int> delays = gifFrameDelays(gif);
  ASSERT_EQ(delays.size(), 7u);
  int total = 0;
  for (int d : delays) {
    total += d;
    EXPECT_TRUE(d == 21 || d == 22) << d << " cs: 150 / 7 = 21.4";
  }
  EXPECT_EQ(total, 150) << "one loop plays exactly the duration";
  EXPECT_EQ(fileNames(dir).size(), 2u) << "no temporary files left";
}

// --size is the picture's size; an experiment file gives the same picture as
// the flags that describe the same state; bad experiment files name the key.
TEST(ViewerCommandLine, ExperimentFilesAndExactSizes) {
  const ScratchFolder dir("viewer");
  const std::vector<std::string> flags = {kDefault,   "--deformer", "rigid",  "--compare", "rigid", "--color",
                                          "difference", "--bone",  "2",      "--twist",   "60",    "--pose",
                                          "rest",       "--size",  "640x360", "--screenshot", (dir / "flags.png").string()};
  RunResult r = runViewer(flags);
  ASSERT_EQ(r.exitCode, 0) << describe(flags, r);
  std::ofstream(dir / "experiment.json") << R"({"version": 1, "character": ")" << kDefault << R"(",
    "views": [{"handles": {"name": "file"}, "deformer": {"name": "rigid"}}, {"deformer": {"name": "rigid"}}],
    "color": {"mode": "difference", "bone": 2},
    "pose": {"source": "rest", "bones": [{"bone": 2, "twist": 60}]}})";
  const std::vector<std::string> experiment = {"--experiment", (dir / "experiment.json").string(), "--size", "640x360",
                                               "--screenshot", (dir / "experiment.png").string()};
  r = runViewer(experiment);
  ASSERT_EQ(r.exitCode, 0) << describe(experiment, r);
  QImage a, b;
  ASSERT_TRUE(a.load(QString::fromStdString((dir / "flags.png").string())));
  ASSERT_TRUE(b.load(QString::fromStdString((dir / "experiment.png").string())));
  EXPECT_EQ(a.size(), QSize(640, 360));
  EXPECT_EQ(a, b);

  std::ofstream(dir / "bad.json") << R"({"views": [{"deformer": {"name": 7}}]})";
  r = runViewer({"--experiment", (dir / "bad.json").string(), "--screenshot", (dir / "bad.png").string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("bad.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("views[0].deformer.name"), std::string::npos) << r.output;
  r = runViewer({"--experiment", (dir / "experiment.json").string(), "--deformer", "lbs", "--screenshot",
                 (dir / "x.png").string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("cannot be combined with --experiment"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad.png"));
  EXPECT_FALSE(fs::exists(dir / "x.png"));
}

// --record FILE.mp4 encodes with ffmpeg, all or nothing.
TEST(ViewerCommandLine, RecordsMp4WithFfmpeg) {
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0) GTEST_SKIP() << "ffmpeg is not installed";
  const ScratchFolder dir("viewer");
  const std::vector<std::string> record =
      fast({"--frames", "6", "--record", (dir / "anim.mp4").string()});
  const RunResult r = runViewer(record);
  ASSERT_EQ(r.exitCode, 0) << describe(record, r);
  const std::string mp4 = readFile(dir / "anim.mp4");
  ASSERT_GT(mp4.size(), 100u);
  EXPECT_EQ(mp4.substr(4, 4), "ftyp") << "an ISO media file";
  EXPECT_EQ(fileNames(dir).size(), 1u) << "no partial file left";
}

TEST(ViewerCommandLine, ScreenshotToAFullDeviceFails) {
  const std::vector<std::string> args = fast({"--screenshot", "/dev/full"});
  const RunResult r = runViewer(args);
  EXPECT_EQ(r.exitCode, 1) << describe(args, r);
  EXPECT_NE(r.output.find("skinning-viewer: error: /dev/full"), std::string::npos) << describe(args, r);
  EXPECT_EQ(r.output.find("wrote"), std::string::npos) << describe(args, r);
}

TEST(ViewerCommandLine, AFailedRecordLeavesThePreviousFileByteIdentical) {
  const ScratchFolder dir("viewer");
  const fs::path target = dir / "anim.gif";
  const std::string previous = "GIF89a: the previous recording, which must survive\n";
  std::ofstream(target, std::ios::binary) << previous;

  // The write fails: the file-size limit (ulimit -f) is far below the GIF's size.
  const std::vector<std::string> limited = fast({"--frames", "4", "--record", target.string()});
  RunResult r = runViewer(limited, {.fileSizeLimit = 4096});
  EXPECT_EQ(r.exitCode, 1) << describe(limited, r);
  EXPECT_NE(r.output.find("skinning-viewer: error: " + target.string()), std::string::npos) << describe(limited, r);
  EXPECT_EQ(readFile(target), previous);
  EXPECT_EQ(fileNames(dir), std::vector<std::string>{"anim.gif"}) << "no temporary files left";

  // The deformer fails on a frame: nothing is written.
  const std::vector<std::string> faulty = {kDefault,  "--deformer",   "faulty",       "--param", "fault=nan",
                                           "--param", "stage=deform", "--size",       "640x400", "--frames",
                                           "4",       "--record",     target.string()};
  r = runViewer(faulty);
  EXPECT_EQ(r.exitCode, 1) << describe(faulty, r);
  EXPECT_NE(r.output.find("deformer 'faulty'"), std::string::npos) << describe(faulty, r);
  EXPECT_EQ(readFile(target), previous);
  EXPECT_EQ(fileNames(dir), std::vector<std::string>{"anim.gif"});
}

TEST(ViewerCommandLine, PluginFaultsInHeadlessRunsExitWithTheMessage) {
  const ScratchFolder dir("viewer");
  const std::string shot = (dir / "x.png").string();
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {{kDefault, "--deformer", "faulty", "--param", "fault=nan", "--param", "stage=deform", "--screenshot", shot},
       {"deformer 'faulty'", "NaN"}},
      {fast({"--deformer", "faulty", "--param", "fault=wrong-size", "--param", "stage=deform", "--screenshot", shot}),
       {"deformer 'faulty'"}},
      {fast({"--deformer", "faulty", "--param", "fault=int", "--screenshot", shot}), {"setting up", "faulty"}},
      {{kDefault, "--handles", "faulty", "--handles-param", "fault=custom", "--screenshot", shot},
       {"setting up", "faulty"}},
  };
  for (const Case& c : cases) {
    const RunResult r = runViewer(c.args);
    EXPECT_EQ(r.exitCode, 1) << describe(c.args, r);
    EXPECT_NE(r.output.find("skinning-viewer: error: "), std::string::npos) << describe(c.args, r);
    for (const auto& fragment : c.expected)
      EXPECT_NE(r.output.find(fragment), std::string::npos) << "'" << fragment << "' missing: " << describe(c.args, r);
    EXPECT_FALSE(fs::exists(shot)) << describe(c.args, r);
  }
}

int main(int argc, char** argv) {
  // The faulty test plugin, for this process and the viewers it runs.
  std::string path = SKINNING_FAULTY_PLUGIN_DIR;
  if (const char* previous = std::getenv("SKINNING_PLUGIN_PATH"); previous && *previous)
    path += std::string(":") + previous;
  setenv("SKINNING_PLUGIN_PATH", path.c_str(), 1);
  QSurfaceFormat format;
  format.setVersion(3, 3);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  QSurfaceFormat::setDefaultFormat(format);
  QApplication app(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
